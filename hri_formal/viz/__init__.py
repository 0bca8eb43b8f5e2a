"""Figures (matplotlib): grid plans, missions and the AUV.

:mod:`~hri_formal.viz.grid`, :mod:`~hri_formal.viz.mission` and :mod:`~hri_formal.viz.auv`.
A leaf of the package: no library module imports it; the CLI does.
"""

"""The model checker: SMV text and the NuSMV backend.

:mod:`~hri_formal.checker.smv` renders the templates of ``smv_templates/``;
:mod:`~hri_formal.checker.nusmv` runs NuSMV (the only module that imports pynusmv).
"""

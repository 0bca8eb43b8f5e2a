"""The planning engines by name (kept free of imports, so the CLI can list them quickly).

- ``"auto"``: ``"shortest"`` when the specification fits its pattern, ``"optimal"``
  otherwise.
- ``"ltl"``: any LTL specification; the counterexample to ``LTLSPEC !spec``.
- ``"shortest"``: reach / avoid / final-goal specifications with the fewest moves.
- ``"optimal"``: any LTL specification; the lasso of least ``prefix + weight * loop``
  moves over the product of the system with the formula's automaton.

:mod:`hri_formal.planning.single` documents them in full and re-exports :data:`ENGINES`.
"""

__all__ = ["ENGINES"]

ENGINES = ("auto", "ltl", "shortest", "optimal")

"""Where a mission's time goes: wall time per phase, for the benchmark scripts.

:func:`timed_phases` wraps the functions of each phase (module attributes, restored on
exit) with a wall-clock accumulator. Phases nest: ``planning`` holds ``model``,
``nusmv`` and ``verify``, so its own share is printed as ``planning (rest)``.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import time
from collections.abc import Iterator

# phase -> (module, attribute) pairs; the mission loop calls them through its own module
PHASES: dict[str, tuple[tuple[str, str], ...]] = {
    "sense/share": (("hri_formal.mission.loop", "sense_and_share"),),
    "planning": (("hri_formal.mission.loop", "plan_round"),),
    "model": (
        ("hri_formal.planning.single", "build_model"),
        ("hri_formal.planning.single", "query_for"),
    ),
    "nusmv": (
        ("hri_formal.checker.nusmv", "shortest_path_to"),
        ("hri_formal.checker.nusmv", "grid_path"),
        ("hri_formal.checker.nusmv", "cheapest_lasso"),
        ("hri_formal.checker.nusmv", "check_ltl"),
    ),
    "verify": (
        ("hri_formal.planning.single", "verify_plan"),
        ("hri_formal.planning.single", "violations"),
    ),
    "protocol": (("hri_formal.mission.loop", "decide"),),
    "simulation": (("hri_formal.mission.loop", "move"),),
    "trust": (("hri_formal.mission.loop", "_update_trust"),),
}
NESTED = {"model": "planning", "nusmv": "planning", "verify": "planning"}


@contextlib.contextmanager
def timed_phases() -> Iterator[dict[str, float]]:
    """Yield a dict that fills with the wall seconds of each phase while the block runs."""
    totals = {p: 0.0 for p in PHASES}
    calls = {p: 0 for p in PHASES}
    saved = []
    for phase, targets in PHASES.items():
        for mod_name, attr in targets:
            mod = importlib.import_module(mod_name)
            if not hasattr(mod, attr):
                continue
            fn = getattr(mod, attr)

            @functools.wraps(fn)
            def wrapper(*a, __fn=fn, __phase=phase, **kw):
                t0 = time.perf_counter()
                try:
                    return __fn(*a, **kw)
                finally:
                    totals[__phase] += time.perf_counter() - t0
                    calls[__phase] += 1

            saved.append((mod, attr, fn))
            setattr(mod, attr, wrapper)
    try:
        yield totals
    finally:
        for mod, attr, fn in saved:
            setattr(mod, attr, fn)
        totals["nusmv calls"] = calls["nusmv"]


def phase_line(totals: dict[str, float]) -> str:
    """Return the phases as one line: ``sense/share 1.2  planning (rest) 0.3  model ...``."""
    nested = sum(totals[p] for p in NESTED)
    parts = []
    for p in PHASES:
        value = totals[p] - nested if p == "planning" else totals[p]
        name = "planning (rest)" if p == "planning" else p
        parts.append(f"{name} {value:.1f}")
    parts.append(f"({int(totals.get('nusmv calls', 0))} NuSMV jobs)")
    return "  ".join(parts)


__all__ = ["timed_phases", "phase_line", "PHASES"]

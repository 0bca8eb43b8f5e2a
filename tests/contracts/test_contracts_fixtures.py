"""Data-driven contract checks: files in data/ named *_<check>_success.yaml or *_failure.yaml."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hri_formal.contracts import Contract, compose, is_compatible, is_consistent, refines
from hri_formal.ltl import holds

DATA = Path(__file__).resolve().parent / "data"
CASES = sorted(DATA.glob("*.yaml"))


def _contract(d: dict[str, str]) -> Contract:
    return Contract(d["assumptions"], d["guarantees"])


def test_there_are_fixtures_of_both_outcomes() -> None:
    names = [p.stem for p in CASES]
    assert any(n.endswith("_success") for n in names) and any(n.endswith("_failure") for n in names)


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_fixture(path: Path) -> None:
    case = yaml.safe_load(path.read_text())
    expected = path.stem.endswith("_success")
    assert path.stem.endswith(("_success", "_failure"))
    c1 = _contract(case["c1"])
    if case["check"] == "refines":
        r = refines(c1, _contract(case["c2"]))
    elif case["check"] == "composition_refines":
        r = refines(compose(c1, _contract(case["c2"])), _contract(case["target"]))
    elif case["check"] == "compatible":
        r = is_compatible(c1)
    elif case["check"] == "consistent":
        r = is_consistent(c1)
    else:  # pragma: no cover
        raise AssertionError(f"unknown check {case['check']!r} in {path.name}")
    assert r.holds is expected
    if r.holds is False and r.counterexample is not None:
        failing = next(p for p in r.parts if p.holds is False)
        assert failing.counterexample == r.counterexample
    if case["check"] in ("compatible", "consistent") and expected:
        assert r.witness is not None
        assert holds(c1.assumptions, r.witness)

"""Decomposition of the team specification: Fig. 4.3 passes, wrong decompositions fail
on the right obligation with a counterexample."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hri_formal.contracts import Contract, ltl_backend
from hri_formal.contracts.decomposition import (
    decompose,
    localize,
    robot_prop,
    team_spec,
    verify_scenario,
)
from hri_formal.errors import CheckTimeout, ScenarioError, SpecError
from hri_formal.ltl import Implies, holds, parse
from hri_formal.scenario import load_scenario, scenario_from_dict

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def fig43():
    return load_scenario(SCENARIOS / "fig43.yaml")


def _by(v, kind, robot=None):
    return next(o for o in v.obligations if o.kind == kind and o.robot == robot)


def test_team_spec_of_fig43_is_eq_4_2(fig43) -> None:
    assert team_spec(fig43) == parse(
        "F (r1_region4 | r2_region4) & F (r1_region8 | r2_region8) & G !(r1_obstacle | r2_obstacle)"
    )


def test_contracts_of_fig43_are_the_thesis(fig43) -> None:
    dec = decompose(fig43)
    # <G !region5 of r2> R1 <F region4 & G !region5>, and the mirror for R2.
    assert dec.robots["r1"].contract == Contract("G !r2_obstacle", "F r1_region4 & G !r1_obstacle")
    assert dec.robots["r2"].contract == Contract("G !r1_obstacle", "F r2_region8 & G !r2_obstacle")
    assert str(dec.robots["r1"].local_spec) == "F region4 & G !obstacle"


def test_fig43_every_obligation_holds(fig43) -> None:
    v = verify_scenario(fig43, timeout=60)
    assert v.all_hold and v.status == "hold"
    kinds = [(o.kind, o.robot) for o in v.obligations]
    assert kinds == [
        ("implementation", "r1"),
        ("implementation", "r2"),
        ("environment", "r1"),
        ("environment", "r2"),
        ("composition", None),
        ("coverage", None),
    ]
    assert all(o.result.counterexample is None for o in v.obligations)
    assert all(o.result.seconds >= 0 for o in v.obligations)


def test_dropped_goal_fails_coverage_and_composition() -> None:
    v = verify_scenario(load_scenario(SCENARIOS / "fig43_dropped_goal.yaml"), timeout=60)
    assert v.status == "fail"
    assert {(o.kind, o.robot) for o in v.failed()} == {("coverage", None), ("composition", None)}
    assert "region8 is assigned to no robot" in _by(v, "coverage").detail
    comp = _by(v, "composition").result
    cex = comp.counterexample
    assert cex is not None
    dec = v.decomposition
    # The counterexample meets every robot's guarantee and violates the team specification.
    for rc in dec.robots.values():
        assert holds(rc.contract.guarantees, cex)
    assert not holds(dec.team_spec, cex)
    assert not any("r1_region8" in s or "r2_region8" in s for s in cex.states)


def test_robot_whose_only_path_crosses_region5_fails_its_implementation() -> None:
    v = verify_scenario(load_scenario(SCENARIOS / "fig43_blocked.yaml"), timeout=60)
    assert [(o.kind, o.robot) for o in v.failed()] == [("implementation", "r1")]
    o = _by(v, "implementation", "r1")
    assert "cannot be reached" in o.detail and "[1, 1]" in o.detail  # through region 5
    cex = o.result.counterexample
    assert cex is not None
    assert any(robot_prop("r1", "obstacle") in s for s in cex.states)
    c = v.decomposition.robots["r1"].contract
    assert not holds(Implies(c.assumptions, c.guarantees), cex)


def test_assumption_no_other_robot_guarantees_fails_the_environment(fig43) -> None:
    # r1 assumes r2 never enters region 8, but r2 guarantees to reach it.
    v = verify_scenario(fig43, timeout=60, assumptions={"r1": "G !r2_region8"})
    assert [(o.kind, o.robot) for o in v.failed()] == [("environment", "r1")]
    o = _by(v, "environment", "r1")
    cex = o.result.counterexample
    assert cex is not None
    dec = v.decomposition
    assert holds(dec.robots["r2"].contract.guarantees, cex)
    assert not holds(dec.robots["r1"].contract.assumptions, cex)
    # r1 still implements its contract: its plan does not depend on r2.
    assert _by(v, "implementation", "r1").holds is True


def test_assumptions_may_only_mention_other_robots(fig43) -> None:
    with pytest.raises(SpecError, match="r1_region4"):
        decompose(fig43, assumptions={"r1": "G !r1_region4"})
    with pytest.raises(SpecError, match="unknown robot"):
        decompose(fig43, assumptions={"r9": "true"})
    with pytest.raises(SpecError, match="r2_nowhere"):
        decompose(fig43, assumptions={"r1": "G !r2_nowhere"})


def test_default_assignment_is_used_without_one(fig43) -> None:
    raw = dict(fig43.raw)
    raw.pop("assignment")
    sc = scenario_from_dict(raw)
    v = verify_scenario(sc, timeout=60)
    assert v.all_hold
    assert {rid: [g.prop for g in gs] for rid, gs in v.decomposition.assignment.items()} == {
        "r1": ["region4"],
        "r2": ["region8"],
    }


def test_goal_given_to_two_robots_fails_coverage(fig43) -> None:
    goals = {g.prop: g for g in fig43.goals}
    v = verify_scenario(
        fig43,
        timeout=60,
        assignment={"r1": (goals["region4"], goals["region8"]), "r2": (goals["region8"],)},
    )
    assert [(o.kind, o.robot) for o in v.failed()] == [("coverage", None)]
    assert "region8 is assigned to 2 robots" in _by(v, "coverage").detail


def test_single_robot_scenario_with_extra_spec() -> None:
    sc = load_scenario(SCENARIOS / "demo.yaml")
    dec = decompose(sc)
    assert dec.robots["r1"].contract.assumptions == parse("true")
    assert localize(sc.spec, "r1") == parse("G !r1_x5y5")
    v = verify_scenario(sc, timeout=120)
    assert v.all_hold


def test_timeout_gives_unknown_not_hold(fig43, monkeypatch: pytest.MonkeyPatch) -> None:
    def slow(*args: object, **kwargs: object) -> list[object]:
        raise CheckTimeout("NuSMV did not finish within 1 s")

    for entry in ("check_ltl", "falsify", "check_ltl_race"):  # every check NuSMV makes
        monkeypatch.setattr(ltl_backend.nusmv, entry, slow)
    v = verify_scenario(fig43, timeout=1)
    assert v.status == "unknown" and not v.all_hold
    # Without NuSMV only what propositional logic proves (subsumption) can hold.
    checked = [o for o in v.obligations if o.kind != "coverage"]
    assert all(o.holds is None or o.result.method == "subsumption" for o in checked)
    assert any(o.holds is None for o in checked)


def test_scenario_files_say_what_they_test() -> None:
    for name in ("fig43_dropped_goal", "fig43_blocked"):
        text = (SCENARIOS / f"{name}.yaml").read_text()
        assert yaml.safe_load(text)["name"] == name
        assert text.startswith("# A wrong decomposition")


def test_ambiguous_robot_ids_are_rejected() -> None:
    # Robot ids r and r_x would make r_x_g (robot r at x_g, or robot r_x at g?) ambiguous:
    # the scenario loader refuses them, before any contract is built.
    with pytest.raises(ScenarioError, match="ambiguous") as info:
        scenario_from_dict(
            {
                "name": "amb",
                "workspace": {"cols": 3, "rows": 1, "regions": {"x_g": [[2, 0]]}},
                "robots": [
                    {"id": "r", "start": [0, 0], "goals": ["x_g"]},
                    {"id": "r_x", "start": [1, 0]},
                ],
            }
        )
    assert info.value.key == "robots[1].id"

from _support import SCENARIOS

from hri_formal.core.transition import grid_transition_system, local_subsystem
from hri_formal.core.workspace import Workspace
from hri_formal.ltl import holds, parse, reach_avoid_parts
from hri_formal.planning import plan
from hri_formal.planning.reference import optimal_moves
from hri_formal.planning.team import default_assignment, plan_scenario, robot_spec, robot_system
from hri_formal.scenario import load_scenario, scenario_from_dict


def scenario(**over):
    base = {
        "name": "t",
        "workspace": {"cols": 8, "rows": 8},
        "robots": [{"id": "a", "start": [0, 0]}, {"id": "b", "start": [7, 7]}],
        "goals": [[1, 1], [6, 6], [0, 2], [7, 5]],
    }
    base.update(over)
    return scenario_from_dict(base)


def test_default_assignment_balanced_and_nearest():
    sc = scenario()
    asg = default_assignment(sc)
    assert sorted(g.prop for g in asg["a"]) == ["x0y2", "x1y1"]
    assert sorted(g.prop for g in asg["b"]) == ["x6y6", "x7y5"]


def test_equal_shares_when_all_goals_are_near_one_robot():
    sc = scenario(goals=[[1, 1], [1, 0], [0, 1], [2, 2]])
    asg = default_assignment(sc)
    assert len(asg["a"]) == len(asg["b"]) == 2


def test_final_goals_spread_over_robots():
    sc = scenario(goals=[], final_goals=[[1, 1], [2, 1]])
    asg = default_assignment(sc)
    assert len(asg["a"]) == len(asg["b"]) == 1


def test_robot_spec_contents():
    sc = load_scenario(SCENARIOS / "demo.yaml")
    spec = robot_spec(sc, "r1", default_assignment(sc))
    assert spec == parse("F x9y9 & F x3y7 & F x6y2 & F G x9y0 & G !obstacle & G !x5y5")


def test_isr_team_plans_are_optimal_and_correct():
    sc = load_scenario(SCENARIOS / "isr.yaml")
    result = plan_scenario(sc)
    assert result.status == "planned"
    goals_seen = set()
    for rid, o in result.outcomes.items():
        ts = robot_system(sc, rid)
        assert holds(o.spec, o.plan.lasso(ts))
        assert o.plan.moves == optimal_moves(ts, reach_avoid_parts(o.spec))
        goals_seen |= {c for c in o.plan.path}
    for g in sc.goals:
        assert g.cells & goals_seen


def test_fig44_robot_goes_round_the_gap():
    sc = load_scenario(SCENARIOS / "fig44.yaml")
    assert (4, 1) in sc.workspace.obstacles and (4, 1) in sc.workspace.risky
    o = plan_scenario(sc).outcomes["r1"]
    assert o.plan.moves == 10  # the long way: the gap cell is an (over-approximated) obstacle
    assert (4, 1) not in o.plan.path


def test_plan_in_local_subsystem():
    ws = Workspace(30, 30, obstacle_cells=frozenset({(12, y) for y in range(5, 13)}))
    full = grid_transition_system(ws, (10, 10))
    sub = local_subsystem(full, [(14, 11)], margin=2)
    spec = parse("F x14y11 & G !obstacle")
    p = plan(sub, spec)
    assert all(sub.grid.contains(c) for c in p.path)
    assert p.moves == optimal_moves(sub, reach_avoid_parts(spec))
    assert holds(spec, p.lasso(full))


def test_region_goals_and_eight_connectivity():
    sc = scenario_from_dict(
        {
            "name": "r",
            "workspace": {
                "cols": 6,
                "rows": 6,
                "connectivity": 8,
                "regions": {"dock": {"polygon": [[4, 4], [6, 4], [6, 6], [4, 6]]}},
            },
            "robots": [{"id": "a", "start": [0, 0], "final_goals": ["dock"]}],
        }
    )
    o = plan_scenario(sc).outcomes["a"]
    assert o.plan.moves == 4  # diagonal moves to [4, 4]
    assert o.plan.path[-1] in sc.workspace.regions["dock"]

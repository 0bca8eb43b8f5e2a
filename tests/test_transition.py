import networkx as nx
import pytest

from hri_formal.core.transition import distances, grid_transition_system, local_subsystem
from hri_formal.core.workspace import Workspace


def test_grid_moves_4_connected():
    ts = grid_transition_system(Workspace(3, 2), (0, 0))
    assert set(ts.successors((0, 0))) == {(0, 0), (1, 0), (0, 1)}
    assert set(ts.successors((1, 1))) == {(1, 1), (0, 1), (2, 1), (1, 0)}
    # cells * (1 stay) + 2 * horizontal pairs + 2 * vertical pairs
    assert ts.graph.number_of_edges() == 6 + 2 * 4 + 2 * 3
    assert ts.is_full_grid()


def test_grid_moves_8_connected():
    ts = grid_transition_system(Workspace(3, 3), (1, 1), connectivity=8)
    assert len(ts.successors((1, 1))) == 9
    assert len(ts.successors((0, 0))) == 4
    assert ts.is_full_grid()


def test_obstacle_cells_are_states_with_labels():
    ws = Workspace(3, 3, obstacle_cells=frozenset({(1, 1)}))
    ts = grid_transition_system(ws, (0, 0))
    assert (1, 1) in ts.graph
    assert "obstacle" in ts.labels((1, 1))


def test_edited_graph_is_not_a_full_grid():
    ts = grid_transition_system(Workspace(3, 3), (0, 0))
    ts.graph.remove_edge((0, 0), (1, 0))
    assert not ts.is_full_grid()


def test_local_subsystem():
    ts = grid_transition_system(Workspace(20, 20), (5, 5))
    sub = local_subsystem(ts, [(8, 6)], margin=2)
    g = sub.grid
    assert (g.x_min, g.x_max, g.y_min, g.y_max) == (3, 10, 3, 8)
    assert sub.initial == (5, 5)
    assert sub.graph.number_of_nodes() == 8 * 6
    assert sub.is_full_grid()
    edge = local_subsystem(ts, [(19, 19)], margin=3)
    assert (edge.grid.x_max, edge.grid.y_max) == (19, 19)


def test_bad_arguments():
    ws = Workspace(3, 3)
    with pytest.raises(ValueError):
        grid_transition_system(ws, (3, 0))
    with pytest.raises(ValueError):
        grid_transition_system(ws, (0, 0), connectivity=6)
    ts = grid_transition_system(ws, (0, 0))
    with pytest.raises(ValueError):
        local_subsystem(ts, [(5, 5)])


def test_distances_match_networkx_and_stay_within():
    walls = {(1, 0), (1, 1), (1, 2), (1, 3), (3, 1), (3, 2), (3, 3), (3, 4)}
    ws = Workspace(6, 5, obstacle_cells=walls)
    ts = grid_transition_system(ws, (0, 0))
    free = ws.free_cells
    got = distances(ts, [(0, 0)], free)
    want = nx.single_source_shortest_path_length(ts.graph.subgraph(free), (0, 0))
    assert got == dict(want) and got[(5, 0)] == 13
    # several sources: the nearest counts; sources outside ``within`` are ignored
    two = distances(ts, [(0, 0), (5, 0), (1, 1)], free)
    assert two[(5, 0)] == 0 and two[(2, 0)] == min(want[(2, 0)], 3)
    assert (1, 1) not in two and all(c in free for c in two)
    assert distances(ts, [(1, 1)], free) == {}

import pytest

from hri_formal.transition import grid_transition_system, local_subsystem
from hri_formal.workspace import Workspace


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

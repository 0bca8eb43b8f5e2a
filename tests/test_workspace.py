import pytest
from shapely.geometry import Polygon, box

from hri_formal.core.workspace import Workspace, cell_prop, parse_cell_prop


def test_cell_props_round_trip():
    assert cell_prop((3, 4)) == "x3y4"
    assert parse_cell_prop("x3y4") == (3, 4)
    assert parse_cell_prop("x03y4") is None
    assert parse_cell_prop("goal_a") is None
    assert parse_cell_prop("xy") is None


def test_origin_is_bottom_left():
    ws = Workspace(4, 3, cell_size=2.0)
    assert ws.cell_box((0, 0)).bounds == (0.0, 0.0, 2.0, 2.0)
    assert ws.cell_box((3, 2)).bounds == (6.0, 4.0, 8.0, 6.0)
    assert ws.center((1, 2)) == (3.0, 5.0)
    assert ws.cell_at((7.9, 0.1)) == (3, 0)


def test_cell_obstacles_are_not_risky():
    ws = Workspace(3, 3, obstacle_cells=frozenset({(1, 1)}))
    assert ws.labels((1, 1)) == {"x1y1", "obstacle"}
    assert ws.labels((0, 0)) == {"x0y0"}
    assert ws.risky == frozenset()


def test_polygon_over_approximation_and_risky():
    # Covers the middle strip of cell (1, 1) (free space left on both sides: passable) and
    # crosses into cell (2, 1) only by touching its edge (no area: not an obstacle).
    ws = Workspace(4, 3, obstacle_polygons=(box(1.3, 1.0, 1.7, 2.0), box(1.7, 0.2, 2.0, 0.8)))
    assert (1, 1) in ws.obstacles and (1, 1) in ws.risky
    assert (2, 1) not in ws.obstacles
    # (1, 0): the polygon box(1.7, 0.2, 2.0, 0.8) leaves an L-shaped free part: passable.
    assert (1, 0) in ws.obstacles and (1, 0) in ws.risky


def test_covered_cell_is_not_risky():
    ws = Workspace(3, 3, obstacle_polygons=(box(0.5, 0.5, 2.5, 2.5),))
    assert (1, 1) in ws.obstacles and (1, 1) not in ws.risky
    # A corner cell touched on a quarter: free part touches two sides -> risky.
    assert (0, 0) in ws.risky


def test_free_part_touching_one_side_is_not_passable():
    # A U-shaped obstacle leaves a pocket open on the top side only.
    u = Polygon([(0, 0), (1, 0), (1, 1), (0.8, 1), (0.8, 0.2), (0.2, 0.2), (0.2, 1), (0, 1)])
    ws = Workspace(1, 1, obstacle_polygons=(u,))
    assert (0, 0) in ws.obstacles and (0, 0) not in ws.risky


def test_regions_and_reserved_names():
    ws = Workspace(3, 3, regions={"dock": frozenset({(0, 0), (1, 0)})})
    assert "dock" in ws.labels((1, 0))
    assert ws.label_cells("dock") == {(0, 0), (1, 0)}
    assert ws.label_cells("x2y2") == {(2, 2)}
    assert ws.label_cells("x9y9") == frozenset()
    assert ws.known_label("dock") and ws.known_label("obstacle") and not ws.known_label("x9y9")
    for bad in ("obstacle", "x1y1", "G", "1abc"):
        with pytest.raises(ValueError):
            Workspace(3, 3, regions={bad: frozenset()})


def test_off_grid_obstacle_rejected():
    with pytest.raises(ValueError, match="off the"):
        Workspace(3, 3, obstacle_cells=frozenset({(3, 0)}))

"""Moving AI scenario files made by the generator of the benchmark set's conventions."""

import hashlib
from pathlib import Path

import pytest

from hri_formal.scenario.movingai import (
    octile_distances,
    random_scen,
    read_map,
    read_scen,
    scenario_data,
)

DATA = Path(__file__).resolve().parent / "data" / "movingai"


def test_octile_lengths_match_the_published_scenario():
    m = read_map(DATA / "room-32-32-4.map")
    agents = read_scen(DATA / "room-32-32-4-random-1.scen", m.height)
    dists = octile_distances(m, [a.start for a in agents])
    assert len(agents) > 300
    for a, d in zip(agents, dists, strict=True):
        assert d[a.goal] == pytest.approx(a.optimal_length, abs=1e-7)


@pytest.mark.slow
def test_the_shipped_scenario_is_the_generator_output():
    m = read_map(DATA / "random-64-64-10.map")
    text = random_scen(m, 1000, seed=1)
    shipped = (DATA / "random-64-64-10-random-1.scen").read_bytes()
    assert text.encode() == shipped
    sums = dict(reversed(line.split()) for line in (DATA / "SHA256SUMS").read_text().splitlines())
    assert hashlib.sha256(shipped).hexdigest() == sums["random-64-64-10-random-1.scen"]


def test_generated_lines_follow_the_conventions(tmp_path):
    m = read_map(DATA / "random-32-32-10.map")
    text = random_scen(m, 40, seed=7)
    lines = text.splitlines()
    assert lines[0] == "version 1" and len(lines) == 41
    scen = tmp_path / "random-32-32-10-random-7.scen"
    scen.write_text(text)
    agents = read_scen(scen, m.height)
    starts = [a.start for a in agents]
    goals = [a.goal for a in agents]
    assert len(set(starts)) == len(set(goals)) == 40
    for line, a in zip(lines[1:], agents, strict=True):
        bucket, name, w, h = line.split("\t")[:4]
        assert (name, int(w), int(h)) == ("random-32-32-10.map", 32, 32)
        assert int(bucket) == int(a.optimal_length // 4)
        assert a.start not in m.blocked and a.goal not in m.blocked
    assert random_scen(m, 40, seed=7) == text  # seeded
    assert random_scen(m, 40, seed=8) != text
    data = scenario_data(DATA / "random-32-32-10.map", scen, 40)
    assert len(data["robots"]) == 40  # the importer takes it


def test_too_many_agents_is_an_error():
    m = read_map(DATA / "empty-8-8.map")
    with pytest.raises(ValueError, match="need 66 free cells"):
        random_scen(m, 33, seed=0)

"""Studies (hri sweep): reading and expanding study files, running on Dask, resuming."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.errors import ScenarioError
from hri_formal.study import load_study, run_study
from hri_formal.viz.study import summary_plots

ROOT = Path(__file__).resolve().parents[1]

TINY = {
    "name": "tiny",
    "workspace": {"cols": 4, "rows": 4, "obstacles": [[1, 1]]},
    "robots": [
        {"id": "r1", "start": [0, 0], "goals": [[3, 3]]},
        {"id": "r2", "start": [3, 0], "goals": [[0, 3]]},
    ],
    "obstacles_known": True,
    "max_steps": 600,
}


def write(tmp: Path, study: dict, base: dict | None = TINY) -> Path:
    if base is not None:
        (tmp / "base.yaml").write_text(yaml.safe_dump(base))
    path = tmp / "study.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    return path


def test_cases_are_the_product_of_the_varied_values(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        {
            "base": "base.yaml",
            "vary": {"seed": [0, 1, 2], "operator.consent_threshold": [0.5, 0.7]},
            "set": {"max_steps": 300},
        },
    )
    st = load_study(path)
    assert len(st.cases) == 6
    assert st.vary_keys == ("seed", "operator.consent_threshold")
    assert [c.params for c in st.cases[:2]] == [
        {"seed": 0, "operator.consent_threshold": 0.5},
        {"seed": 0, "operator.consent_threshold": 0.7},
    ]
    assert all(c.scenario["max_steps"] == 300 for c in st.cases)
    assert st.cases[1].scenario["operator"] == {"consent_threshold": 0.7}
    assert len({c.case_id for c in st.cases}) == 6
    # Stable ids across reads; an edited base scenario makes new cases.
    assert [c.case_id for c in load_study(path).cases] == [c.case_id for c in st.cases]
    write(tmp_path, yaml.safe_load(path.read_text()), {**TINY, "dt": 0.2})
    assert load_study(path).cases[0].case_id != st.cases[0].case_id


def test_agents_keep_the_first_robots(tmp_path: Path) -> None:
    st = load_study(write(tmp_path, {"base": "base.yaml", "vary": {"agents": [1, 2]}}))
    assert [len(c.scenario["robots"]) for c in st.cases] == [1, 2]
    with pytest.raises(ScenarioError, match="vary.agents"):
        load_study(write(tmp_path, {"base": "base.yaml", "vary": {"agents": [3]}}))


def test_moving_ai_maps_vary_as_bases(tmp_path: Path) -> None:
    data = ROOT / "tests" / "data" / "movingai"
    maps = sorted(data.glob("*.map"))
    assert maps, "the test data carries Moving AI instances"
    bases = []
    for m in maps[:2]:
        scen = sorted(data.glob(f"{m.stem}*.scen"))[0]
        bases.append({"map": str(m), "scen": str(scen)})
    st = load_study(write(tmp_path, {"base": bases[0], "vary": {"base": bases, "agents": [2, 3]}}))
    assert len(st.cases) == 2 * len(bases)
    assert [len(c.scenario["robots"]) for c in st.cases[:2]] == [2, 3]
    assert st.cases[0].params["base"] == f"{maps[0].stem}/{Path(bases[0]['scen']).stem}"


@pytest.mark.parametrize(
    ("study", "key", "words"),
    [
        ({"base": "base.yaml", "vary": {"seed": [0]}, "colour": 1}, "colour", "unknown key"),
        ({"base": "base.yaml", "vary": {"trust.Bx": [0.1]}}, "trust.Bx", "unknown key"),
        ({"base": "base.yaml", "vary": {"seed": []}}, "vary.seed", "at least one value"),
        ({"base": "base.yaml", "vary": {"seed": 3}}, "vary.seed", "list"),
        ({"base": "missing.yaml"}, "base", "cannot read"),
        (
            {"base": "base.yaml", "vary": {"robots.5.start": [[0, 0]]}},
            "vary.robots.5.start",
            "not an index",
        ),
        ({"base": "base.yaml", "vary": {"max_steps": [-1]}}, "max_steps", "case (max_steps=-1)"),
    ],
)
def test_bad_studies_name_file_and_key(tmp_path: Path, study: dict, key: str, words: str) -> None:
    path = write(tmp_path, study)
    with pytest.raises(ScenarioError) as err:
        load_study(path)
    text = str(err.value)
    assert str(path) in text and key in text and words in text


def test_cli_rejects_a_bad_study_without_writing(tmp_path: Path) -> None:
    path = write(tmp_path, {"base": "base.yaml", "vary": {"trust.Bx": [0.1]}})
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["sweep", str(path), "--out", str(out)])
    assert res.exit_code == 2
    assert "trust.Bx" in res.output and "unknown key" in res.output
    assert "Traceback" not in res.output
    assert not out.exists()


def test_auv_table22_study_matches_the_sweep_grid() -> None:
    from hri_formal.auv.scenario import load_scenario
    from hri_formal.auv.studies import sweep_cases

    st = load_study(ROOT / "studies" / "auv_table22.yaml")
    grid = sweep_cases(load_scenario(ROOT / "scenarios" / "auv_sweep.yaml", kind="sweep"))
    assert len(st.cases) == len(grid) == 27
    for case, (width, centre, strength) in zip(st.cases, grid, strict=True):
        cur = case.scenario["current"]
        assert (cur["width_m"], cur["center_x_m"], cur["velocity_mps"]) == (
            width,
            centre,
            [0.0, strength, 0.0],
        )


def test_study_runs_on_two_workers_and_resumes_after_an_interruption(tmp_path: Path) -> None:
    path = write(
        tmp_path, {"name": "tiny", "base": "base.yaml", "vary": {"seed": [0, 1], "agents": [1, 2]}}
    )
    st = load_study(path)
    out = tmp_path / "out"
    seen: list[str] = []

    def interrupt(case, row) -> None:
        seen.append(case.case_id)
        if len(seen) == 2:
            raise KeyboardInterrupt  # as a user's Ctrl-C, after two cases finished

    with pytest.raises(KeyboardInterrupt):
        run_study(st, out, workers=2, progress=False, on_case=interrupt)
    finished = {p.stem for p in (out / "cases").glob("*.json")}
    assert set(seen) <= finished and len(finished) >= 2
    stamps = {p.stem: p.stat().st_mtime_ns for p in (out / "cases").glob("*.json")}

    res = run_study(st, out, workers=2, progress=False)
    assert res.workers == 2
    assert set(res.skipped) == finished  # finished cases are not run again
    assert set(res.ran) == {c.case_id for c in st.cases} - finished
    for cid, stamp in stamps.items():
        assert (out / "cases" / f"{cid}.json").stat().st_mtime_ns == stamp

    with (out / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["case"]) for r in rows] == [0, 1, 2, 3]
    assert [(r["seed"], r["agents"]) for r in rows] == [
        ("0", "1"),
        ("0", "2"),
        ("1", "1"),
        ("1", "2"),
    ]
    assert all(r["status"] == "ok" and r["spec_satisfied"] == "True" for r in rows)
    assert [int(r["robots"]) for r in rows] == [1, 2, 1, 2]
    plots = summary_plots(st, res.rows, out)
    assert [p.name for p in plots] == ["summary_seed.png", "summary_agents.png"]

    # Nothing left to do: a third run runs nothing and starts no cluster.
    again = run_study(st, out, workers=2, progress=False)
    assert again.ran == () and again.workers == 0 and len(again.skipped) == 4
    row = json.loads((out / "cases" / f"{st.cases[3].case_id}.json").read_text())
    assert row["case"] == 3 and row["agents"] == 2


def test_auv_case_row_is_the_cross_current_metrics_flattened() -> None:
    from hri_formal.auv.scenario import parse_scenario
    from hri_formal.auv.studies import run_crosscurrent
    from hri_formal.study import run_case

    st = load_study(ROOT / "studies" / "auv_table22.yaml")
    data = {**st.cases[4].scenario, "mode": "auto", "max_time_s": 40.0}
    row = run_case("auv", data, 60.0)
    assert row["status"] == "ok", row["error"]
    direct = run_crosscurrent(parse_scenario(data, kind="crosscurrent")).metrics()
    assert row["mission_time_s"] == direct["mission_time_s"]
    assert [row[f"closest_approach_{i}_m"] for i in range(1, 9)] == direct["closest_approach_m"]
    assert [row[f"final_position_{i}_m"] for i in range(1, 4)] == direct["final_position_m"]


def test_mission_case_error_is_a_row_not_a_failed_study() -> None:
    from hri_formal.study import run_case

    # A time limit no model-checker call can meet: CheckTimeout, kept in the row.
    row = run_case("mission", TINY, 1e-4)
    assert row["status"] == "error"
    assert row["error"].startswith("CheckTimeout")
    assert "spec_satisfied" not in row


def test_parquet_table_when_pyarrow_is_installed(tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    from hri_formal.study import write_results

    st = load_study(write(tmp_path, {"base": "base.yaml", "vary": {"seed": [0, 1]}}))
    rows = (
        {"case": 0, "case_id": st.cases[0].case_id, "seed": 0, "status": "ok", "error": "",
         "wall_s": 1.5, "steps": 12, "spec_satisfied": True, "min_distance_m": None},
        {"case": 1, "case_id": st.cases[1].case_id, "seed": 1, "status": "error",
         "error": "CheckTimeout: late", "wall_s": 0.5},
    )
    files = write_results(st, rows, tmp_path)
    assert [f.name for f in files] == ["results.csv", "results.parquet"]
    table = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert [r["case"] for r in table] == [0.0, 1.0]
    assert table[0]["spec_satisfied"] is True and table[1]["steps"] is None
    assert table[1]["error"] == "CheckTimeout: late"

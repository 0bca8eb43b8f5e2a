"""A corpus of bad inputs over every command: each must fail cleanly.

For every case: the documented exit code, no traceback, the file and the key path (or the
line / column / byte offset) named, a message under 2 kB, and a pre-existing output left
byte-identical. The cases run in-process with typer's CliRunner (a few through a real
process at the end).
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from _support import ROOT, SCENARIOS
from typer.testing import CliRunner

from hri_formal.cli import app

runner = CliRunner()
NAN, INF = float("nan"), float("inf")

BASE = {
    "name": "corpus",
    "workspace": {
        "cols": 4,
        "rows": 4,
        "obstacles": [[2, 2]],
        "regions": {"dock": [[0, 3]]},
    },
    "robots": [{"id": "r1", "start": [0, 0]}, {"id": "r2", "start": [3, 0]}],
    "goals": [[3, 3], "dock"],
}


@dataclass
class Case:
    """One bad input: files to write, the command line, what the error must say."""

    id: str
    args: list[str]  # "{f}" is the scenario file, "{out}" the output, "{dir}" the folder
    files: dict[str, bytes] = field(default_factory=dict)
    needles: list[str] = field(default_factory=list)  # "{f}" etc. are substituted
    code: int = 2


def dump(data: object) -> bytes:
    return yaml.safe_dump(data, sort_keys=False).encode()


def changed(path: tuple, value: object) -> bytes:
    data = copy.deepcopy(BASE)
    node: object = data
    for k in path[:-1]:
        node = node[k]  # type: ignore[index]
    node[path[-1]] = value  # type: ignore[index]
    return dump(data)


_COMMANDS = (
    ["plan", "{f}", "--out", "{out}", "--no-figures", "-q"],
    ["smv", "{f}"],
    ["verify", "{f}", "--out", "{out}"],
    ["run", "{f}", "--out", "{out}", "--no-figures", "-q"],
)


def scenario_case(n: int, cid: str, data: bytes, *needles: str) -> Case:
    """A bad scenario file, run through plan, smv, verify or run in turn."""
    return Case(cid, list(_COMMANDS[n % 4]), {"s.yaml": data}, ["{f}", *needles])


# -- scenario values: (id, key path, value, expected key path / fragment) -----------------
VALUES = [
    ("cell_size_nan", ("workspace", "cell_size"), NAN, "workspace.cell_size"),
    ("cell_size_inf", ("workspace", "cell_size"), INF, "workspace.cell_size"),
    ("cell_size_minus_inf", ("workspace", "cell_size"), -INF, "workspace.cell_size"),
    ("trust_A_nan", ("trust",), {"A": NAN}, "trust.A"),
    ("trust_CO_inf", ("trust",), {"C_O": INF}, "trust.C_O"),
    ("trust_CH_minus_inf", ("trust",), {"C_H": -INF}, "trust.C_H"),
    ("tau_nan", ("operator",), {"tau": NAN}, "operator.tau"),
    ("tau_inf", ("operator",), {"tau": INF}, "operator.tau"),
    ("clearance_nan", ("operator",), {"clearance": NAN}, "operator.clearance"),
    ("min_separation_inf", ("protocol",), {"min_separation": INF}, "protocol.min_separation"),
    ("sensor_range_nan", ("robots", 0, "sensor_range"), NAN, "robots[0].sensor_range"),
    ("comm_range_inf", ("robots", 0, "comm_range"), INF, "robots[0].comm_range"),
    ("initial_trust_nan", ("robots", 0, "initial_trust"), NAN, "robots[0].initial_trust"),
    ("dt_nan", ("dt",), NAN, "dt"),
    ("dt_too_large", ("dt",), 100.0, "dt"),
    ("polygon_nan", ("workspace", "obstacles"), [{"polygon": [[0, 0], [1, NAN], [1, 1]]}],
     "workspace.obstacles[0].polygon[1][1]"),
    ("id_digits", ("robots", 0, "id"), "1", "robots[0].id"),
    ("id_non_ascii", ("robots", 0, "id"), "rö", "robots[0].id"),
    ("id_300_chars", ("robots", 0, "id"), "r" * 300, "robots[0].id"),
    ("id_next", ("robots", 0, "id"), "next", "robots[0].id"),
    ("id_x", ("robots", 0, "id"), "x", "robots[0].id"),
    ("id_hri_done", ("robots", 0, "id"), "hri_done", "robots[0].id"),
    ("id_space", ("robots", 0, "id"), "r 1", "robots[0].id"),
    ("id_newline", ("robots", 0, "id"), "r1\nMODULE evil", "robots[0].id"),
    ("id_empty", ("robots", 0, "id"), "", "robots[0].id"),
    ("id_case_duplicate", ("robots", 1, "id"), "R1", "robots[1].id"),
    ("id_ambiguous", ("robots", 1, "id"), "r1_dock", "robots[1].id"),
    ("id_not_a_string", ("robots", 0, "id"), 7, "robots[0].id"),
    ("region_x", ("workspace", "regions"), {"x": [[0, 1]]}, "workspace.regions.x"),
    ("region_next", ("workspace", "regions"), {"next": [[0, 1]]}, "workspace.regions.next"),
    ("region_init", ("workspace", "regions"), {"init": [[0, 1]]}, "workspace.regions.init"),
    ("region_hri_done", ("workspace", "regions"), {"hri_done": [[0, 1]]}, "regions.hri_done"),
    ("region_cell_label", ("workspace", "regions"), {"x3y4": [[0, 1]]}, "regions.x3y4"),
    ("region_state_value", ("workspace", "regions"), {"c1_2": [[0, 1]]}, "regions.c1_2"),
    ("region_MODULE", ("workspace", "regions"), {"MODULE": [[0, 1]]}, "regions.MODULE"),
    ("region_G", ("workspace", "regions"), {"G": [[0, 1]]}, "workspace.regions.G"),
    ("region_long", ("workspace", "regions"), {"a" * 300: [[0, 1]]}, "workspace.regions["),
    ("region_newline", ("workspace", "regions"), {"dock\nx": [[0, 1]]}, "workspace.regions["),
    ("region_digit", ("workspace", "regions"), {"1abc": [[0, 1]]}, "workspace.regions.1abc"),
    ("region_visited", ("workspace", "regions"), {"visited_1": [[0, 1]]}, "regions.visited_1"),
    ("region_obstacle", ("workspace", "regions"), {"obstacle": [[0, 1]]}, "regions.obstacle"),
    ("name_newline", ("name",), "demo\nMODULE evil", "name"),
    ("name_escape", ("name",), "demo\x1b[31m", "name"),
    ("name_huge", ("name",), "n" * 5000, "name"),
    ("spec_500_X", ("spec",), "X " * 500 + "x0y0", "column"),
    ("spec_300_not", ("spec",), "!" * 300 + "x0y0", "column"),
    ("spec_300_implies", ("spec",), " -> ".join(["x0y0"] * 300), "column"),
    ("spec_200_until", ("spec",), "x0y0 U " * 200 + "x0y0", "column"),
    ("spec_200_iff", ("spec",), " <-> ".join(["x0y0"] * 200), "column"),
    ("spec_300_open_parens", ("spec",), "(" * 300 + "x0y0", "column"),
    ("spec_unknown_prop", ("spec",), "F nowhere", "spec"),
    ("spec_unclosed", ("spec",), "F (x0y0", "column 8"),
    ("spec_huge_line", ("spec",), "x0y0 & " * 20000, "column"),
    ("spec_int", ("spec",), 12, "spec"),
    ("cols_string", ("workspace", "cols"), "six", "workspace.cols"),
    ("cols_zero", ("workspace", "cols"), 0, "workspace.cols"),
    ("cols_5000", ("workspace", "cols"), 5000, "workspace.cols"),
    ("cols_huge_list", ("workspace", "cols"), list(range(100000)), "workspace.cols"),
    ("unknown_key_huge_value", ("colour",), "z" * 100000, "colour"),
    ("no_robots", ("robots",), [], "robots"),
    ("start_off_grid", ("robots", 0, "start"), [9, 9], "robots[0].start"),
    ("start_in_obstacle", ("robots", 0, "start"), [2, 2], "robots[0].start"),
    ("start_shared", ("robots", 1, "start"), [0, 0], "robots[1].start"),
    ("goal_unknown_region", ("goals",), ["nowhere"], "goals[0]"),
    ("goal_in_obstacle", ("goals",), [[2, 2]], "goals[0]"),
    ("assignment_unknown_robot", ("assignment",), {"r9": [[3, 3]]}, "assignment.r9"),
    ("max_steps_zero", ("max_steps",), 0, "max_steps"),
    ("seed_float", ("seed",), 1.5, "seed"),
    ("connectivity_6", ("workspace", "connectivity"), 6, "workspace.connectivity"),
    ("polygon_two_points", ("workspace", "obstacles"), [{"polygon": [[0, 0], [1, 1]]}],
     "workspace.obstacles[0]"),
    ("description_list", ("description",), ["a"], "description"),
    ("many_bad_obstacles", ("workspace", "obstacles"), [[0.5, 1]] * 30000,
     "workspace.obstacles[0]"),
    ("one_row_bad_goal", ("goals",), [[0, 9]], "goals[0]"),
    ("trust_list", ("trust",), [1, 2], "trust"),
]

BOMB = b"a: &a [x, x, x, x, x, x, x, x, x, x]\n" + b"".join(
    f"{c}: &{c} [{', '.join([f'*{p}'] * 10)}]\n".encode()
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
) + b"name: *i\n"
GOOD = dump(BASE)

RAW = [
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ["byte offset 8"]),
    ("latin1", GOOD.replace(b"corpus", b"caf\xe9"), ["byte offset 9", "0xe9", "line 1"]),
    ("utf16", "name: x\n".encode("utf-16"), ["NUL byte at byte offset 3"]),
    ("yaml_bomb", BOMB, ["aliases expand"]),
    ("recursive_alias", b"name: &a [*a]\n", ["line 1"]),
    ("duplicate_top_key", GOOD + b"name: again\n", ["duplicate key 'name'", "lines 1 and"]),
    ("duplicate_nested_key", GOOD.replace(b"- id: r1\n", b"- id: r1\n  id: r3\n"),
     ["duplicate key 'id'"]),
    ("bad_indent", b"name: a\n  workspace: [\n", ["line"]),
    ("empty", b"", ["mapping"]),
    ("top_level_list", b"- 1\n- 2\n", ["mapping"]),
    ("tab_indent", b"name: a\nworkspace:\n\tcols: 3\n", ["line 3"]),
    ("nul_in_text", GOOD + b"# \x00\n", ["NUL byte"]),
]


def _cases() -> list[Case]:
    cases = [scenario_case(i, cid, changed(path, v), key) for i, (cid, path, v, key) in
             enumerate(VALUES)]
    cases += [scenario_case(i, cid, data, *n) for i, (cid, data, n) in enumerate(RAW)]
    cases += [
        Case("scenario_is_folder", ["plan", "{dir}", "--out", "{out}"], {}, ["{dir}", "folder"]),
        Case("scenario_missing", ["run", "{dir}/none.yaml", "--out", "{out}"], {},
             ["none.yaml", "No such file"]),
    ]
    good = {"s.yaml": GOOD}
    for cid, args, needle in [
        ("plan_timeout_inf", ["plan", "{f}", "--out", "{out}", "--timeout", "inf"], "'inf'"),
        ("plan_timeout_nan", ["plan", "{f}", "--out", "{out}", "--timeout", "nan"], "'nan'"),
        ("plan_timeout_negative", ["plan", "{f}", "--out", "{out}", "--timeout", "-1"], "'-1'"),
        ("plan_timeout_word", ["plan", "{f}", "--out", "{out}", "--timeout", "soon"], "'soon'"),
        ("plan_engine", ["plan", "{f}", "--out", "{out}", "--engine", "magic"], "'magic'"),
        ("verify_timeout_nan", ["verify", "{f}", "--out", "{out}", "--timeout", "nan"], "'nan'"),
        ("run_timeout_inf", ["run", "{f}", "--out", "{out}", "--timeout", "inf"], "'inf'"),
        ("run_seed_word", ["run", "{f}", "--out", "{out}", "--seed", "abc"], "'abc'"),
        ("smv_engine", ["smv", "{f}", "--engine", "fast"], "'fast'"),
        ("smv_unknown_robot", ["smv", "{f}", "--robot", "r9"], "r9"),
        ("smv_huge_robot", ["smv", "{f}", "--robot", "q" * 50000], "no robot 'qqq"),
        ("plan_huge_timeout", ["plan", "{f}", "--out", "{out}", "--timeout", "9" * 50000],
         "--timeout"),
        ("plan_huge_engine", ["plan", "{f}", "--out", "{out}", "--engine", "e" * 50000],
         "--engine"),
        ("plan_out_is_file", ["plan", "{f}", "--out", "{out}/plan.json"], "plan.json"),
        ("plan_out_under_file", ["plan", "{f}", "--out", "{out}/plan.json/sub"], "is a file"),
        ("run_out_is_file", ["run", "{f}", "--out", "{out}/plan.json", "-q"], "not a folder"),
        ("verify_out_is_file", ["verify", "{f}", "--out", "{out}/plan.json"], "not a folder"),
    ]:
        cases.append(Case(cid, args, dict(good), [needle]))
    replay = ["run", "{f}", "--out", "{out}", "--no-figures", "-q", "--replay", "{dir}/r.json"]
    for cid, data, needles in [
        ("replay_binary", b"\x00\x01", ["r.json", "byte offset 0"]),
        ("replay_latin1", b'{"answers": ["caf\xe9"]}', ["r.json", "byte offset 17"]),
        ("replay_nan", b'{"answers": [NaN]}', ["r.json", "NaN is not a JSON number"]),
        ("replay_bad_json", b'{"answers": [\n', ["r.json", "line 2"]),
        ("replay_not_a_log", b"[1, 2]", ["r.json", "operator_log"]),
        ("replay_missing", None, ["r.json", "No such file"]),
    ]:
        files = dict(good)
        if data is not None:
            files["r.json"] = data
        cases.append(Case(cid, list(replay), files, needles))
    return cases


def _movingai_cases() -> list[Case]:
    header = "type octile\nheight {h}\nwidth {w}\nmap\n"
    grid = header.format(h=4, w=4) + "....\n.@..\n....\n....\n"
    line = "0\tm.map\t4\t4\t{sx}\t{sy}\t{gx}\t{gy}\t3\n"

    def scen(*agents: tuple[int, int, int, int]) -> bytes:
        return ("version 1\n" + "".join(line.format(sx=a, sy=b, gx=c, gy=d)
                                        for a, b, c, d in agents)).encode()

    ok_scen = scen((0, 0, 3, 3), (3, 0, 0, 3))
    args = ["import-movingai", "{dir}/m.map", "{dir}/m.scen", "--out", "{out}/s.yaml", "-k"]
    rows = [
        ("map_0x0", header.format(h=0, w=0).encode(), ok_scen, "1", ["m.map", "0 x 0"]),
        ("map_2500_wide", (header.format(h=1, w=2500) + "." * 2500 + "\n").encode(), ok_scen,
         "1", ["m.map", "2500 x 1"]),
        ("map_binary", b"\x00\x01\x02", ok_scen, "1", ["m.map", "byte offset 0"]),
        ("map_non_ascii", (grid.replace("@", "\u00e9")).encode(), ok_scen, "1",
         ["m.map", "byte offset"]),
        ("map_no_header", b"map\n....\n", ok_scen, "1", ["m.map", "height"]),
        ("map_short_row", (header.format(h=2, w=4) + "....\n..\n").encode(), ok_scen, "1",
         ["m.map", "line 6"]),
        ("scen_shared_goal", grid.encode(), scen((0, 0, 3, 3), (3, 0, 3, 3)), "2",
         ["m.scen", "share the goal [3, 0]", "line 3"]),
        ("scen_shared_start", grid.encode(), scen((0, 0, 3, 3), (0, 0, 0, 3)), "2",
         ["m.scen", "share the start [0, 3]"]),
        ("scen_start_blocked", grid.encode(), scen((1, 1, 3, 3)), "1",
         ["m.scen", "line 2", "blocked"]),
        ("scen_off_map", grid.encode(), scen((7, 0, 3, 3)), "1", ["m.scen", "off the 4 x 4"]),
        ("scen_bad_number", grid.encode(), b"version 1\n0\tm\t4\t4\ta\t0\t1\t1\t3\n", "1",
         ["m.scen", "line 2", "bad number"]),
        ("scen_few_fields", grid.encode(), b"version 1\n0\tm\t4\n", "1", ["m.scen", "line 2"]),
        ("scen_too_few_agents", grid.encode(), ok_scen, "5", ["m.scen", "only 2 agents"]),
        ("scen_latin1", grid.encode(), ok_scen + b"# caf\xe9\n", "1",
         ["m.scen", "byte offset"]),
    ]
    cases = [Case(cid, [*args, k], {"m.map": m, "m.scen": s}, needles)
             for cid, m, s, k, needles in rows]
    good = {"m.map": grid.encode(), "m.scen": ok_scen}
    for cid, extra, needle in [
        ("comm_range_nan", ["--comm-range", "nan"], "'nan'"),
        ("comm_range_inf", ["--comm-range", "inf"], "'inf'"),
        ("comm_range_one", ["--comm-range", "1"], "'1'"),
        ("agents_zero", ["-k", "0"], "0"),
        ("agents_word", ["-k", "many"], "'many'"),
        ("improve_queries_negative", ["--improve-queries", "-1"], "'-1'"),
        ("improve_queries_word", ["--improve-queries", "lots"], "'lots'"),
    ]:
        cases.append(Case(cid, ["import-movingai", "{dir}/m.map", "{dir}/m.scen", "--out",
                                "{out}/s.yaml", *extra], dict(good), [needle]))
    cases.append(Case("out_is_folder", ["import-movingai", "{dir}/m.map", "{dir}/m.scen",
                                        "--out", "{out}"], dict(good), ["{out}", "folder"]))
    return cases


def _auv_cases() -> list[Case]:
    src = (SCENARIOS / "auv_crosscurrent.yaml").read_text()
    vehicle = (ROOT / "hri_formal" / "auv" / "remus100.yaml").read_text()
    base = yaml.safe_load(src)

    def scn(change: dict | None = None, **extra: object) -> bytes:
        data = copy.deepcopy(base)
        for k, v in (change or {}).items():
            node = data
            *head, last = k.split(".")
            for h in head:
                node = node[h]
            node[last] = v
        data.update(extra)
        return dump(data)

    args = ["auv", "crosscurrent", "{f}", "--out", "{out}"]
    rows = [
        ("cruise_rpm_zero", scn(vehicle_file="v.yaml"),
         vehicle.replace("cruise_rpm: 1500.0", "cruise_rpm: 0"), ["v.yaml", "cruise_rpm"]),
        ("vehicle_latin1", scn(vehicle_file="v.yaml"),
         vehicle.replace("Prestero", "Prest\udce9ro"), ["v.yaml", "byte offset"]),
        ("vehicle_nan", scn(vehicle_file="v.yaml"), vehicle.replace("3.86 ", ".nan "),
         ["v.yaml", "cruise_thrust"]),
        ("vehicle_missing_key", scn(vehicle_file="v.yaml"),
         vehicle.replace("cruise_rpm:", "cruise_speed:"), ["v.yaml", "cruise_rpm"]),
        ("vehicle_duplicate_key", scn(vehicle_file="v.yaml"),
         vehicle.replace("cruise_rpm: 1500.0", "cruise_rpm: 1500.0\n  cruise_rpm: 1.0"),
         ["v.yaml", "duplicate key 'cruise_rpm'"]),
        ("start_x_nan", scn({"start.x": NAN}), None, ["{f}", "start.x"]),
        ("start_u_inf", scn({"start.u": INF}), None, ["{f}", "start.u"]),
        ("max_time_inf", scn({"max_time_s": INF}), None, ["{f}", "max_time_s"]),
        ("max_time_nan", scn({"max_time_s": NAN}), None, ["{f}", "max_time_s"]),
        ("waypoint_nan", scn({"waypoints": [[0.0, NAN, 5.0]]}), None, ["{f}", "waypoints[0][1]"]),
        ("u0_negative", scn({"control.u0": -1.0}), None, ["{f}", "control.u0"]),
        ("current_nan", scn({"current.width_m": NAN}), None, ["{f}", "current.width_m"]),
        ("kind_unknown", scn(kind="swim"), None, ["{f}", "kind"]),
        ("kind_mismatch", scn(kind="figure8"), None, ["{f}", "kind"]),
        ("scenario_duplicate", scn() + b"radius_m: 3.0\n", None, ["{f}", "duplicate key"]),
        ("scenario_bomb", BOMB.replace(b"name: *i", b"kind: crosscurrent\nname: *i"), None,
         ["{f}", "aliases expand"]),
        ("scenario_binary", b"\x00\xff", None, ["{f}", "byte offset 0"]),
    ]
    cases = []
    for cid, s, v, needles in rows:
        files = {"s.yaml": s}
        if v is not None:
            files["v.yaml"] = v.encode("utf-8", "surrogateescape")
        cases.append(Case(cid, list(args), files, needles))
    cases.append(Case("auv_out_is_file", ["auv", "crosscurrent", "{f}", "--out",
                                          "{out}/plan.json"], {"s.yaml": scn()},
                      ["plan.json", "not a folder"]))
    cases.append(Case("auv_mode", ["auv", "crosscurrent", "{f}", "--out", "{out}", "--mode",
                                   "fly"], {"s.yaml": scn()}, ["'fly'"]))
    return cases


CASES = _cases() + _movingai_cases() + _auv_cases()


def test_corpus_is_large_and_covers_every_command():
    assert len(CASES) >= 100
    commands = {c.args[0] for c in CASES}
    assert commands >= {"plan", "smv", "verify", "run", "import-movingai", "auv"}


def _existing_output(out: Path) -> dict[str, bytes]:
    out.mkdir()
    files = {"plan.json": b'{"previous": true}\n', "r1.smv": b"-- previous\n",
             "metrics.json": b"{}\n", "s.yaml": b"name: previous\n"}
    for name, data in files.items():
        (out / name).write_bytes(data)
    return files


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_fails_cleanly(case, tmp_path):
    work = tmp_path / "in"
    work.mkdir()
    for name, data in case.files.items():
        (work / name).write_bytes(data)
    out = tmp_path / "out"
    _existing_output(out)
    before = _snapshot(out)
    subst = {"{f}": str(work / "s.yaml"), "{out}": str(out), "{dir}": str(work)}

    def fill(text: str) -> str:
        for k, v in subst.items():
            text = text.replace(k, v)
        return text

    res = runner.invoke(app, [fill(a) for a in case.args])
    err = res.stderr
    assert res.exit_code == case.code, (res.exit_code, err, res.exception)
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert "Traceback" not in res.output
    assert len(err.encode()) < 2000, len(err)
    flat = " ".join(err.split()).replace("│", " ")
    flat = " ".join(flat.split())
    for needle in case.needles:
        assert fill(needle) in flat, (needle, err)
    assert _snapshot(out) == before


@pytest.mark.parametrize("case", [c for c in CASES if c.id in {
    "yaml_bomb", "spec_500_X", "id_300_chars", "map_0x0"}], ids=lambda c: c.id)
def test_bad_input_in_a_real_process(case, tmp_path):
    work = tmp_path / "in"
    work.mkdir()
    for name, data in case.files.items():
        (work / name).write_bytes(data)
    out = tmp_path / "out"
    _existing_output(out)
    before = _snapshot(out)
    args = [a.replace("{f}", str(work / "s.yaml")).replace("{out}", str(out))
            .replace("{dir}", str(work)) for a in case.args]
    env = {**os.environ, "COLUMNS": "200"}
    done = subprocess.run([sys.executable, "-m", "hri_formal", *args], capture_output=True,
                          text=True, timeout=60, env=env)
    assert done.returncode == case.code, done.stderr
    assert "Traceback" not in done.stderr and len(done.stderr.encode()) < 2000
    assert _snapshot(out) == before

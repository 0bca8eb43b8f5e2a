"""Reading user files, writing outputs, the name rule, deep formulas, model comments."""

from __future__ import annotations

import errno
import json
import os
import threading

import pytest

from hri_formal import Workspace, grid_transition_system, holds, parse, plan
from hri_formal.checker.smv import comment_text, ltl_model
from hri_formal.core.files import (
    check_output_dir,
    dumps_json,
    read_text,
    staged_folder,
    write_atomic,
    write_json_atomic,
    write_text_atomic,
)
from hri_formal.core.messages import MESSAGE_CHARS, clip, excerpt
from hri_formal.core.names import MAX_NAME_LENGTH, name_problem
from hri_formal.core.yaml_input import MAX_EXPANDED_NODES, parse_yaml
from hri_formal.errors import OutputError, ScenarioError, SpecSyntaxError
from hri_formal.ltl.parser import MAX_DEPTH

# -- reading ---------------------------------------------------------------------------------


def test_read_text_names_the_first_bad_byte(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_bytes(b"name: ok\nx: caf\xc3(\n")
    with pytest.raises(ScenarioError) as info:
        read_text(f, "scenario")
    assert str(f) in str(info.value) and "byte offset 15 (line 2)" in str(info.value)
    f.write_bytes(b"ab\x00cd")
    with pytest.raises(ScenarioError, match="NUL byte at byte offset 2"):
        read_text(f)
    f.write_bytes("naïve".encode())
    assert read_text(f) == "naïve"
    with pytest.raises(ScenarioError, match="not ASCII text: byte 0xc3 at byte offset 2"):
        read_text(f, encoding="ascii")


def test_read_text_size_limit_and_bom(tmp_path):
    f = tmp_path / "big.yaml"
    f.write_bytes(b"\xef\xbb\xbfname: x\n" + b"#" * 100)
    assert read_text(f).startswith("name")
    with pytest.raises(ScenarioError, match="larger than"):
        read_text(f, max_bytes=50)


def test_yaml_duplicate_keys_name_both_lines():
    with pytest.raises(ScenarioError) as info:
        parse_yaml("a: 1\nb:\n  c: 2\n  d: 3\n  c: 4\n", "f.yaml")
    assert "duplicate key 'c' at lines 3 and 5" in str(info.value)
    assert parse_yaml("a: 1\nb: {a: 2}\n", "f.yaml") == {"a": 1, "b": {"a": 2}}


def test_yaml_bomb_refused_fast_with_a_short_message():
    text = "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True):
        text += f"{c}: &{c} [{', '.join([f'*{p}'] * 10)}]\n"
    with pytest.raises(ScenarioError) as info:
        parse_yaml(text, "bomb.yaml")
    assert "aliases expand" in str(info.value) and len(str(info.value)) < 300
    # Aliases that add little are fine.
    small = parse_yaml("a: &a [1, 2]\nb: *a\nc: *a\n", "ok.yaml")
    assert small["c"] == [1, 2]
    assert MAX_EXPANDED_NODES >= 100_000


def test_yaml_recursive_alias_refused():
    with pytest.raises(ScenarioError, match="refers to the node that contains it"):
        parse_yaml("a: &a [1, *a]\n", "r.yaml")


def test_excerpt_and_clip_are_short():
    assert excerpt(list(range(10**5))).endswith("(list of 100000 items)")
    assert len(excerpt("x" * 10**6)) < 120
    assert excerpt([1, 2]) == "[1, 2]"
    assert len(clip("y" * 10**5)) <= MESSAGE_CHARS


# -- writing ---------------------------------------------------------------------------------


def test_atomic_writer_replaces_a_symlink_and_never_follows_it(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").symlink_to(victim)
    write_json_atomic(out / "metrics.json", {"a": 1})
    assert victim.read_text() == "precious"
    assert not (out / "metrics.json").is_symlink()
    assert json.loads((out / "metrics.json").read_text()) == {"a": 1}
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]


def test_atomic_writer_temp_names_are_unpredictable_and_exclusive(tmp_path, monkeypatch):
    seen = []
    real_open = os.open

    def spy(path, flags, mode=0o777, **kw):
        seen.append((str(path), flags))
        return real_open(path, flags, mode, **kw)

    monkeypatch.setattr(os, "open", spy)
    write_text_atomic(tmp_path / "a.txt", "1")
    write_text_atomic(tmp_path / "a.txt", "2")
    (first, f1), (second, f2) = seen
    assert first != second and first.startswith(str(tmp_path))
    for flags in (f1, f2):
        assert flags & os.O_EXCL and flags & os.O_CREAT and flags & os.O_NOFOLLOW
    assert (tmp_path / "a.txt").read_text() == "2"


def test_a_failed_write_leaves_the_old_file_and_no_temp(tmp_path):
    target = tmp_path / "plan.json"
    target.write_text("old")

    def full_disk(fh):
        fh.write(b"partial")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OutputError, match="no space left on the device") as info:
        write_atomic(target, full_disk)
    assert str(target) in str(info.value)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_staged_folder_is_all_or_nothing(tmp_path):
    (tmp_path / "a.txt").write_text("old a")
    with pytest.raises(RuntimeError), staged_folder(tmp_path) as stage:
        (stage / "a.txt").write_text("new a")
        (stage / "b.txt").write_text("new b")
        raise RuntimeError("figure failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    assert (tmp_path / "a.txt").read_text() == "old a"
    victim = tmp_path / "victim"
    victim.write_text("precious")
    (tmp_path / "b.txt").symlink_to(victim)
    with staged_folder(tmp_path) as stage:
        assert stage.parent == tmp_path and oct(stage.stat().st_mode)[-3:] == "700"
        (stage / "a.txt").write_text("new a")
        (stage / "b.txt").write_text("new b")
    assert (tmp_path / "a.txt").read_text() == "new a"
    assert not (tmp_path / "b.txt").is_symlink() and victim.read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt", "victim"]


def test_staged_folder_turns_a_full_disk_into_output_error(tmp_path):
    (tmp_path / "run.json").write_text("old")
    with pytest.raises(OutputError, match="no space left"), staged_folder(tmp_path) as stage:
        (stage / "run.json").write_text("new")
        raise OSError(errno.ENOSPC, "No space left on device")
    assert [p.name for p in tmp_path.iterdir()] == ["run.json"]
    assert (tmp_path / "run.json").read_text() == "old"


def test_output_is_a_folder(tmp_path):
    (tmp_path / "plan.json").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        write_text_atomic(tmp_path / "plan.json", "x")
    (tmp_path / "file").write_text("x")
    with pytest.raises(ScenarioError, match="not a folder"):
        check_output_dir(tmp_path / "file")
    with pytest.raises(ScenarioError, match="is a file"):
        check_output_dir(tmp_path / "file" / "sub")
    assert not (tmp_path / "new").exists()
    check_output_dir(tmp_path / "new" / "deeper")
    assert not (tmp_path / "new").exists()  # checked, not created


def test_json_writer_refuses_nan_naming_the_key():
    assert dumps_json({"a": [1.5, 2]}) == '{\n  "a": [1.5, 2]\n}'
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(ValueError, match=r"robots\.r1\.trust\[1\]"):
            dumps_json({"robots": {"r1": {"trust": [0.5, bad]}}})


def test_concurrent_writers_leave_one_whole_file(tmp_path):
    target = tmp_path / "run.json"
    payloads = [{"writer": i, "data": list(range(2000))} for i in range(8)]

    def write(p):
        for _ in range(10):
            write_json_atomic(target, p)

    threads = [threading.Thread(target=write, args=(p,)) for p in payloads]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert json.loads(target.read_text()) in payloads
    assert [p.name for p in tmp_path.iterdir()] == ["run.json"]


# -- names -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["x", "y", "t", "state", "next", "init", "MODULE", "case", "A", "G", "true",
             "hri_done", "hri_x", "visited_1", "x3y4", "c1_2", "s7", "s_a", "obstacle",
             "risky", "1", "1a", "_a", "rö", "a b", "a\nb", "a-b", "", "a" * 41],
)
def test_names_that_the_rule_refuses(name):
    assert name_problem(name) is not None


@pytest.mark.parametrize("name", ["r1", "dock", "goal_a", "R2D2", "region8", "a" * 40])
def test_names_that_the_rule_accepts_are_valid_everywhere(name, tmp_path):
    assert name_problem(name) is None
    assert len(name) <= MAX_NAME_LENGTH
    (tmp_path / f"{name}.smv").write_text("")  # a file name
    # a region of a model that NuSMV checks, and a team proposition r1_<name>
    ws = Workspace(3, 1, regions={name: frozenset({(2, 0)})})
    ts = grid_transition_system(ws, initial=(0, 0))
    p = plan(ts, parse(f"F {name}"), engine="ltl", timeout=60)
    assert holds(p.spec, p.lasso(ts))
    parse(f"F r1_{name}")


# -- deep formulas ---------------------------------------------------------------------------


def test_depth_limit_is_a_syntax_error_with_its_position():
    with pytest.raises(SpecSyntaxError) as info:
        parse("X " * (MAX_DEPTH + 1) + "a")
    assert f"more than {MAX_DEPTH} deep" in str(info.value)
    assert info.value.line == 1 and info.value.column >= 1
    assert len(str(info.value)) < 600
    with pytest.raises(SpecSyntaxError) as info:  # refused at the 101st, not read further
        parse("!" * 10**6 + "a")
    assert info.value.column == MAX_DEPTH + 1
    with pytest.raises(SpecSyntaxError, match="deep"):  # a left-associative chain
        parse(" <-> ".join(["a"] * (MAX_DEPTH + 2)))
    parse("(" * 5000 + "a" + ")" * 5000)  # parentheses alone nest nothing
    assert len(parse(" & ".join(["a"] * 20000)).args) == 20000


@pytest.mark.parametrize(
    "text",
    [
        "X " * MAX_DEPTH + "x2y0",
        "F " * (MAX_DEPTH - 1) + "x2y0",
        "!" * (MAX_DEPTH - 1) + "x2y0",
        " | ".join(["x0y0"] * 5) + " U " * 0 + " & F x2y0",
        "(" * 50 + " -> ".join(["x0y0"] * (MAX_DEPTH - 1)) + " | F x2y0" + ")" * 50,
    ],
)
def test_formulas_at_the_depth_limit_print_evaluate_and_plan(text):
    f = parse(text)
    assert parse(str(f)) == f
    ws = Workspace(3, 1)
    ts = grid_transition_system(ws, initial=(0, 0))
    model = ltl_model(ts, f)
    assert "LTLSPEC" in model.text
    p = plan(ts, f, engine="ltl", timeout=60)
    assert holds(f, p.lasso(ts))


def test_syntax_error_message_shows_a_window_of_a_long_line():
    text = "a & " * 5000 + ")"
    with pytest.raises(SpecSyntaxError) as info:
        parse(text)
    msg = str(info.value)
    assert len(msg) < 400
    src, caret = msg.splitlines()[1:3]
    assert src[caret.index("^")] == ")"


# -- model comments --------------------------------------------------------------------------


def test_no_user_text_can_leave_a_model_comment():
    ws = Workspace(2, 1)
    ts = grid_transition_system(ws, initial=(0, 0))
    model = ltl_model(ts, parse("F x1y0"), title="demo\nMODULE evil\r\nVAR z : boolean;")
    for line in model.text.splitlines():
        assert not line.startswith(("MODULE evil", "VAR z"))
    assert [ln for ln in model.text.splitlines() if ln.startswith("MODULE")] == ["MODULE main"]
    assert comment_text("a\u2028b\x1b") == "a\\u2028b\\x1b"
    assert len(comment_text("c" * 10**5)) <= 300


def test_exit_codes_of_the_new_failures():
    from hri_formal.errors import CommandTimeout, exit_code

    assert exit_code(OutputError("no space", "a")) == 5
    assert exit_code(OSError(errno.ENOSPC, "No space left on device")) == 5
    assert exit_code(OSError(errno.EACCES, "Permission denied")) == 4
    assert exit_code(CommandTimeout("late")) == 3
    assert exit_code(KeyboardInterrupt()) == 130
    assert exit_code(ScenarioError("bad")) == 2

"""Faults: kill -9 of the caller, time-outs, Ctrl-C, a full disk, concurrent writers.

The long NuSMV job is a 48-bit counter whose target is reached after 2^48 steps: it runs
until something stops it, using little memory.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _support import ROOT, SCENARIOS
from typer.testing import CliRunner

from hri_formal.checker import nusmv
from hri_formal.cli import app
from hri_formal.errors import CheckTimeout

COUNTER = """MODULE main
VAR
  c : unsigned word[48];
ASSIGN
  init(c) := 0ud48_0;
  next(c) := c + 0ud48_1;
DEFINE
  hri_done := c = 0ud48_281474976710655;
"""

SLOW_PLAN = """name: slow
workspace: {cols: 200, rows: 200}
robots: [{id: r1, start: [0, 0]}]
goals: [[199, 199], [0, 199], [199, 0], [100, 100]]
spec: "G F x0y0 & G F x199y199"
"""

runner = CliRunner()
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid:
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has finished


def _worker_and_job(parent: int, wait: float) -> tuple[int, int]:
    """Wait until ``parent`` has a NuSMV worker running a job; return both pids."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        for w in _children(parent):
            try:
                cmd = Path(f"/proc/{w}/cmdline").read_bytes()
            except OSError:
                continue
            if b"_worker_entry" in cmd:
                jobs = [j for j in _children(w) if _alive(j)]
                if jobs:
                    return w, jobs[0]
        time.sleep(0.05)
    pytest.fail(f"no NuSMV job of process {parent} within {wait} s")


def _gone_within(pids: list[int], seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.05)
    return False


def _driver(tmp_path: Path, timeout: str) -> subprocess.Popen[bytes]:
    model = tmp_path / "counter.smv"
    model.write_text(COUNTER)
    code = (
        "from hri_formal.checker import nusmv; "
        f"nusmv.shortest_path_to(open({str(model)!r}).read(), 'hri_done', timeout={timeout})"
    )
    return subprocess.Popen([sys.executable, "-c", code], env=ENV, start_new_session=True)


def test_kill_9_of_the_caller_leaves_no_process(tmp_path):
    # No time limit from the caller: the job would run for an hour (JOB_TIME_LIMIT).
    proc = _driver(tmp_path, "None")
    try:
        worker, job = _worker_and_job(proc.pid, 60)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        assert _gone_within([worker, job], 5), "the NuSMV worker or its job outlived its caller"
    finally:
        proc.kill()


def test_kill_9_of_hri_plan_leaves_no_process(tmp_path):
    scenario = tmp_path / "slow.yaml"
    scenario.write_text(SLOW_PLAN)
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text("previous")
    proc = subprocess.Popen(
        [sys.executable, "-m", "hri_formal", "plan", str(scenario), "--out", str(out),
         "--engine", "ltl", "--no-figures", "-q", "--timeout", "300"],
        env=ENV, start_new_session=True, stderr=subprocess.DEVNULL,
    )
    try:
        worker, job = _worker_and_job(proc.pid, 90)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        assert _gone_within([worker, job], 5)
        assert (out / "plan.json").read_text() == "previous"
    finally:
        proc.kill()


def test_the_worker_enforces_a_job_limit_when_the_caller_does_not(tmp_path):
    w = nusmv._Worker()
    try:
        w._start()
        assert w._send is not None and w._conn is not None
        t0 = time.monotonic()
        w._send.send({"kind": "reach", "model": COUNTER, "target": "hri_done", "reorder": False,
                      "timeout": 1.0})
        assert w._conn.poll(20), "the worker did not stop the job on its own"
        result = w._conn.recv()
        assert not result["ok"] and result["timeout"] == 1.0
        assert time.monotonic() - t0 < 1.0 + nusmv._GRACE + 5
    finally:
        w.shutdown()


def test_timeout_of_a_long_check_is_exit_3_and_stops_the_job(tmp_path):
    t0 = time.monotonic()
    with pytest.raises(CheckTimeout, match="within 2 s"):
        nusmv.shortest_path_to(COUNTER, "hri_done", timeout=2)
    assert time.monotonic() - t0 < 8
    assert nusmv._WORKER._proc is None  # killed and replaced on the next check
    # The next check works.
    res = nusmv.check_ltl("MODULE main\nVAR b : boolean;\nLTLSPEC G b\n", timeout=60)
    assert not res[0].holds


def test_timeout_covers_model_generation(tmp_path):
    scenario = tmp_path / "huge.yaml"
    scenario.write_text(
        "name: huge\nworkspace: {cols: 2000, rows: 2000, obstacles: [[5, 5]]}\n"
        "robots: [{id: r1, start: [0, 0]}]\ngoals: [[1999, 1999]]\n"
    )
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text("previous")
    t0 = time.monotonic()
    res = runner.invoke(app, ["plan", str(scenario), "--out", str(out), "--timeout", "2",
                              "--no-figures", "-q"])
    assert res.exit_code == 3, res.output
    assert time.monotonic() - t0 < 10
    assert "did not finish within 2 s" in res.stderr and "Traceback" not in res.output
    assert (out / "plan.json").read_text() == "previous"
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]


def test_ctrl_c_of_hri_plan(tmp_path):
    scenario = tmp_path / "slow.yaml"
    scenario.write_text(SLOW_PLAN)
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text("previous")
    proc = subprocess.Popen(
        [sys.executable, "-m", "hri_formal", "plan", str(scenario), "--out", str(out),
         "--engine", "ltl", "--no-figures", "-q"],
        env=ENV, start_new_session=True, stderr=subprocess.PIPE, text=True,
    )
    try:
        worker, job = _worker_and_job(proc.pid, 90)
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends to the foreground group
        _, err = proc.communicate(timeout=20)
        assert proc.returncode == 130, err
        assert "interrupted" in err and "Traceback" not in err
        assert _gone_within([worker, job], 5)
        assert (out / "plan.json").read_text() == "previous"
    finally:
        proc.kill()


def test_kill_9_of_hri_run_keeps_the_previous_run(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text('{"previous": true}')
    proc = subprocess.Popen(
        [sys.executable, "-m", "hri_formal", "run", str(SCENARIOS / "isr.yaml"), "--out",
         str(out), "-q"],
        env=ENV, start_new_session=True, stderr=subprocess.DEVNULL,
    )
    try:
        worker, job = _worker_and_job(proc.pid, 90)
        time.sleep(0.5)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        assert _gone_within([worker, *_children(worker)], 5)
        assert (out / "run.json").read_text() == '{"previous": true}'
    finally:
        proc.kill()


@pytest.fixture
def tiny_disk(tmp_path):
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("a full disk needs a tiny tmpfs, which only root can mount")
    mnt = tmp_path / "disk"
    mnt.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)],
                          capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


def test_full_disk_is_exit_5_and_keeps_existing_files(tiny_disk):
    out = tiny_disk / "out"
    out.mkdir()
    old = {"plan.json": b'{"previous": true}\n', "r1.smv": b"-- previous\n"}
    for name, data in old.items():
        (out / name).write_bytes(data)
    filler = tiny_disk / "filler"
    with open(filler, "wb", buffering=0) as fh:  # leave a few kB free: the figure cannot fit
        try:
            while True:
                fh.write(b"\1" * 4096)
        except OSError:
            pass
    os.truncate(filler, os.path.getsize(filler) - 8192)
    res = runner.invoke(app, ["plan", str(SCENARIOS / "fig43.yaml"), "--out", str(out), "-q"])
    assert res.exit_code == 5, res.output
    assert "no space left on the device" in res.stderr and "Traceback" not in res.output
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old


def test_concurrent_hri_plan_into_one_folder(tmp_path):
    out = tmp_path / "out"
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "hri_formal", "plan", str(SCENARIOS / sc), "--out", str(out),
             "-q"],
            env=ENV, stderr=subprocess.PIPE, text=True,
        )
        for sc in ("fig43.yaml", "fig44.yaml", "fig43.yaml")
    ]
    for p in procs:
        _, err = p.communicate(timeout=240)
        assert p.returncode == 0, err
    doc = json.loads((out / "plan.json").read_text())
    assert doc["scenario"] in ("fig43", "fig44") and doc["status"] == "planned"
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temp left
    assert (out / "plan.png").read_bytes().startswith(b"\x89PNG")

"""The operator console end to end in a real browser (Playwright driving Debian's Chromium).

The set-up (tools/setup.sh) installs both, so these tests run everywhere the suite runs.
Screenshots of three moments go to ``out/test-artifacts/console/`` (or $HRI_TEST_ARTIFACTS).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _console import scenario_copy, served
from _support import ROOT, SCENARIOS
from playwright.sync_api import Page, sync_playwright
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.mission.session import read_session

GAP = SCENARIOS / "gap_fault.yaml"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARTIFACTS = Path(os.environ.get("HRI_TEST_ARTIFACTS", ROOT / "out" / "test-artifacts" / "console"))


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), "Chromium is missing: run tools/setup.sh"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


def shot(page: Page, name: str) -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / name
    page.screenshot(path=str(path))
    return path


def click_at(page: Page, x: float, y: float) -> None:
    """Click the map at (x, y) metres."""
    p = page.evaluate("([x, y]) => hri.toClient(x, y)", [x, y])
    page.mouse.click(p["x"], p["y"])


def start_console(out: Path, *args: str) -> tuple[subprocess.Popen[str], str]:
    hri = [sys.executable, "-m", "hri_formal"]
    proc = subprocess.Popen(
        [*hri, "console", str(GAP), "--out", str(out), "--port", "0", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    match = re.search(r"console: open (http://\S+)", line)
    assert match, (line, proc.stderr.read() if proc.poll() is not None else "")
    return proc, match.group(1)


def test_console_end_to_end(browser, tmp_path):
    out = tmp_path / "out"
    proc, url = start_console(out, "--speed", "4", "--exit-when-done")
    try:
        page = browser.new_page(viewport={"width": 1280, "height": 820})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(url)
        page.wait_for_selector("body[data-role=operator]")
        page.wait_for_selector("#world")
        assert page.input_value("#speed") == "4"  # the --speed given, though not a preset

        # a second browser gets a read-only view
        other = browser.new_context()
        viewer = other.new_page()
        viewer.goto(url)
        viewer.wait_for_selector("body[data-role=viewer]")
        assert viewer.is_visible("#readonly-banner")
        assert viewer.is_disabled("#btn-start") and viewer.is_disabled("#trust-r1")
        other.close()

        # step by step, as a careful person might (so the machine's load changes nothing):
        # the first decision step asks for consent; the mission waits, paused, meanwhile
        page.click("#btn-step")
        page.wait_for_selector('#request-card[data-kind="consent"]:not([hidden])')
        page.wait_for_selector("#mission-state:text-is('paused')")
        text = page.inner_text("#request-text")
        assert "r1" in text and "trust 0.90" in text and "[4,1]" in text
        shot(page, "1-consent-request.png")
        page.click("#btn-accept")
        page.click("#btn-step")  # one decision step: the consent is applied, a path asked
        page.wait_for_selector('#request-card[data-kind="path"]:not([hidden])')
        start = page.evaluate("hri.request.details.start")

        # a path straight through the wall is refused, with the reason shown
        click_at(page, 2.5, 2.5)
        click_at(page, 4.5, 4.5)
        page.click("#btn-submit")
        page.wait_for_selector("#request-error:has-text('known obstacle')")
        page.click("#btn-clear")
        # the path through the gap: along the bottom row, then straight up to the goal
        if abs(start[0] - 4.5) > 0.05:
            click_at(page, 4.5, start[1])
        click_at(page, 4.5, 4.5)
        assert page.locator(".drawn-cell").count() >= 5  # cells highlighted as drawn
        shot(page, "2-drawn-path.png")
        page.click("#btn-submit")
        page.wait_for_selector("#request-card", state="hidden")
        page.click("#btn-pause")  # "Resume"
        page.wait_for_selector('#events li[data-type="human_plan_start"]', timeout=60_000)
        page.wait_for_selector('#events li[data-type="human_plan_release"]', timeout=60_000)
        page.wait_for_selector('#events li[data-type="fault"]', timeout=60_000)
        page.locator("#trust-r1").fill("0.35")
        page.wait_for_selector(".trust-row[data-robot=r1] .reported:text-is('0.35')")
        shot(page, "3-after-fault.png")
        page.select_option("#speed", "10")
        page.wait_for_selector("#done-message:not([hidden])", timeout=60_000)
        assert "all goals reached" in page.inner_text("#done-message")
        assert not errors, errors
        page.close()
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()

    # the person's actions are in the session log ...
    session = read_session(out / "session.jsonl")
    kinds = [r["request"]["kind"] for r in session.of_type("request")]
    assert kinds[:2] == ["consent", "path"]
    answers = [r["answer"] for r in session.of_type("answer")]
    assert [a["accept"] for a in answers[:2]] == [True, True]
    drawn = answers[1]["path"]
    assert drawn[0] == pytest.approx(start, abs=1e-6)
    assert drawn[-1] == pytest.approx([4.5, 4.5], abs=0.02)
    refused = session.of_type("refused")
    assert len(refused) == 1 and "known obstacle" in refused[0]["reason"]
    reports = session.of_type("trust_report")
    assert [(r["robot"], r["trust"]) for r in reports] == [("r1", 0.35)]
    actions = [r["action"] for r in session.of_type("control")]
    assert actions == ["step", "step", "resume", "speed"]
    events = [r["event"]["type"] for r in session.of_type("event")]
    assert "human_plan_release" in events and "fault" in events
    end = session.of_type("end")[-1]
    assert end["done_reason"] == "all goals reached"
    for rec in session.records:
        assert rec["wall"].endswith("Z") and rec["time"] == pytest.approx(rec["step"] * 0.1)

    # ... and in run.json, with the figures
    run = json.loads((out / "run.json").read_text())
    logged = [e for e in run["operator_log"] if e["answer"] is not None]
    assert logged[1]["answer"]["path"] == drawn
    assert {"human_plan_start", "human_plan_release", "fault"} <= {e["type"] for e in run["events"]}
    for name in ("paths.png", "trust.png", "snapshots.png", "run.gif"):
        assert (out / name).stat().st_size > 1000, name

    # --replay reproduces run.json without a person
    res = CliRunner().invoke(app, ["run", str(GAP), "--replay", str(out / "session.jsonl"),
                                   "--out", str(tmp_path / "replay"), "--no-figures", "--quiet"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "replay" / "run.json").read_bytes() == (out / "run.json").read_bytes()


def test_unanswered_request_times_out_in_the_page(browser, tmp_path):
    scenario = scenario_copy(GAP, tmp_path, operator={"response_budget": 40})
    with served(scenario, tmp_path / "out", speed=4) as s:
        page = browser.new_page()
        page.goto(s.url)
        page.wait_for_selector("body[data-role=operator]")
        page.click("#btn-start")
        page.wait_for_selector('#request-card[data-kind="consent"]:not([hidden])')
        countdown = page.inner_text("#request-countdown")
        assert countdown.endswith(" s") and float(countdown[:-2]) <= 40 * 0.1 / 4 + 1e-9
        t0 = time.monotonic()
        page.wait_for_selector("#request-card", state="hidden", timeout=20_000)
        assert time.monotonic() - t0 < 15
        page.close()
        assert s.runner.wait_done(60)
    session = read_session(s.out / "session.jsonl")
    assert [r["request"] for r in session.of_type("expired")] == [0]
    assert not session.of_type("answer")
    run = json.loads((s.out / "run.json").read_text())
    assert run["operator_log"][0]["answer"] is None
    assert "human_plan_start" not in {e["type"] for e in run["events"]}


def test_arbitration_in_the_page(browser, tmp_path):
    scenario = scenario_copy(SCENARIOS / "deadlock.yaml", tmp_path,
                             operator={"response_budget": 3000})  # however loaded the machine
    with served(scenario, tmp_path / "out", speed=10) as s:
        page = browser.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(s.url)
        page.wait_for_selector("body[data-role=operator]")
        page.click("#btn-start")
        page.wait_for_selector('#request-card[data-kind="arbitrate"]:not([hidden])')
        page.click("#btn-pause")  # time to think, however loaded the machine
        assert "r1" in page.inner_text("#request-text") and "joint plan" in page.inner_text(
            "#request-text")
        assert page.locator(".joint-plan").count() == 2  # the supervisor's plan, dotted
        page.click('.arb-robot[data-robot="r1"]')
        click_at(page, 3.5, 0.5)
        page.click("#btn-arb-wait")
        assert page.locator(".drawn-arb").count() == 1
        page.click("#btn-arb-clear")
        assert page.locator(".drawn-arb").count() == 0
        assert page.is_enabled("#btn-arb-accept")
        page.click("#btn-arb-accept")
        page.wait_for_selector("#request-card", state="hidden")
        page.click("#btn-pause")  # "Resume"
        page.wait_for_selector("#done-message:not([hidden])", timeout=60_000)
        assert not errors, errors
        page.close()
    run = json.loads((s.out / "run.json").read_text())
    assert [e["outcome"] for e in run["events"] if e["type"] == "supervisor"] == ["planned"]

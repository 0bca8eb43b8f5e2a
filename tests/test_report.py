"""``hri report``: one self-contained report.html, checked in a real browser (Chromium).

The browser test needs Chromium (``apt-get install chromium``) and the Python package
``playwright`` (the dev extra); ``tools/setup.sh`` installs both, so it runs in CI. It fails
(it is not skipped) when either is missing.
"""

import base64
import functools
import http.server
import re
import shutil
import threading

import pytest
from _support import SCENARIOS, validate_outputs
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.viz.report import report_html

runner = CliRunner()


def hri(*args):
    res = runner.invoke(app, [str(a) for a in args])
    return res


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """A folder of three outputs: a plan, a failing verification and a mission run."""
    root = tmp_path_factory.mktemp("outputs")
    assert hri("plan", SCENARIOS / "fig44.yaml", "-o", root / "plan", "-q").exit_code == 0
    res = hri("verify", SCENARIOS / "fig43_dropped_goal.yaml", "-o", root / "verify", "-q")
    assert res.exit_code == 1
    res = hri("run", SCENARIOS / "gap_fault.yaml", "-o", root / "run", "-q", "--report")
    assert res.exit_code == 0, res.output
    assert (root / "run" / "report.html").is_file()
    assert hri("report", root, "-q").exit_code == 0
    assert validate_outputs(root) == 3
    return root


def test_report_is_self_contained(outputs):
    html = (outputs / "report.html").read_text()
    # no resource is fetched: every src is a data URI and nothing links outside the page
    srcs = re.findall(r'src="([^"]*)"', html)
    assert srcs and all(s.startswith("data:image/") for s in srcs)
    assert not re.search(r'(href|src)="(https?:)?//', html)
    assert "<link" not in html
    # the figures of every folder are embedded, byte for byte
    for name in ("plan/plan.png", "run/paths.png", "run/trust.png", "run/snapshots.png"):
        data = base64.b64encode((outputs / name).read_bytes()).decode()
        assert f"data:image/png;base64,{data}" in html, name
    assert base64.b64encode((outputs / "run" / "run.gif").read_bytes()).decode() in html


def test_report_content(outputs):
    html = (outputs / "report.html").read_text()
    # the SMV model, highlighted by pygments (keywords in spans)
    assert 'class="highlight"' in html and '<span class="kd">MODULE</span>' in html
    # the failing composition obligation with its counterexample laid out step by step
    assert "the guarantees imply the team specification" in html
    assert '<table class="trace">' in html and "(loop)" in html
    # the independent check of the plan
    assert "the path satisfies the specification" in html
    # the mission's event timeline
    for kind in ("human_plan_start", "fault", "reassignment"):
        assert f'data-type="{kind}"' in html


def test_report_of_a_folder_without_outputs_is_an_input_error(tmp_path):
    res = hri("report", tmp_path)
    assert res.exit_code == 2 and "no plan.json" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "report.html").exists()


def test_report_explains_a_failed_run(outputs, tmp_path):
    import json

    doc = json.loads((outputs / "run" / "run.json").read_text())
    doc["result"] = {**doc["result"], "spec_satisfied": False, "missing_goals": [[4, 4]]}
    (tmp_path / "run.json").write_text(json.dumps(doc))
    html = report_html(tmp_path)
    assert "What failed" in html and "no robot reached the team goal [4, 4]" in html
    assert "What failed" not in (outputs / "report.html").read_text()


def _browser():
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("Chromium is not installed (tools/setup.sh installs it: apt-get chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("playwright is not installed (the dev extra: pip install -e '.[dev]')")
    return chromium, sync_playwright


def test_report_in_a_real_browser(outputs, tmp_path):
    chromium, sync_playwright = _browser()
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(outputs))

    class Quiet(handler.func):  # no request log on stderr
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(outputs))
    )
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    requests = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1300, "height": 1000})
            errors = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto(f"http://127.0.0.1:{server.server_address[1]}/report.html")
            page.wait_for_load_state("load")
            assert errors == []
            # only the page itself was fetched (the favicon is the browser's own request)
            assert [u for u in requests if not u.endswith("/favicon.ico")] == [
                f"http://127.0.0.1:{server.server_address[1]}/report.html"
            ]
            images = page.evaluate(
                "Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])"
            )
            names = {alt for alt, _, _ in images}
            assert {"plan.png", "paths.png", "trust.png", "snapshots.png", "run.gif"} <= names
            assert all(done and width > 0 for _, done, width in images), images
            rows = page.locator("table.timeline tbody tr")
            total = rows.count()
            texts = page.locator("table.timeline tbody tr").all_inner_texts()
            faults = sum(1 for t in texts if "\tfault\t" in t)
            assert total > 5 and faults == 1
            visible = "Array.from(document.querySelectorAll('table.timeline tbody tr'))" \
                ".filter(r => r.style.display !== 'none').map(r => r.dataset.type)"
            page.select_option(".timeline-type", "fault")
            assert page.evaluate(visible) == ["fault"]
            assert page.locator(".timeline-count").inner_text() == f"1 of {total} events"
            page.select_option(".timeline-type", "")
            page.fill(".timeline-filter", "human_plan")
            shown = page.evaluate(visible)
            assert shown and set(shown) == {"human_plan_start", "human_plan_release"}
            page.fill(".timeline-filter", "")
            assert len(page.evaluate(visible)) == total
            page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
            browser.close()
    finally:
        server.shutdown()
        thread.join(timeout=5)
    assert (tmp_path / "report.png").stat().st_size > 10_000

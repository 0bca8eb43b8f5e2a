"""Draw the small figures of docs/ that the README shows (one per figure kind).

    .venv/bin/python tools/docs_figures.py            # the mission figures and the AUV's
    .venv/bin/python tools/docs_figures.py --auv      # only the AUV figures
    .venv/bin/python tools/docs_figures.py --mission  # only the mission figures

Plans and runs the thesis's ISR scenario (section 4.5) and the patrol example into a
temporary folder with ``hri``, writes its report, and saves reduced copies (palette PNGs of
at most 900 pixels wide) as docs/plan.png, docs/paths.png, docs/snapshots.png,
docs/trust.png, docs/run-frame.png (one frame of run.gif) and docs/report.png (the report
in Chromium, when it and playwright are installed).

The AUV figures come from ``hri auv crosscurrent --mode all`` (docs/auv-comparison.png,
docs/auv-mode-preference.png), ``hri auv obstacles`` (docs/auv-stages.png,
docs/auv-sensor-mode.png) and ``hri auv calibrate`` with its default grid
(docs/auv-calibration.png; 36 switched Riccati sets, about 10 minutes on 2 cores the first
time, seconds once they are in the Riccati-set cache).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
HRI = Path(sys.executable).with_name("hri")


def small(src: Path | Image.Image, dest: Path, width: int = 900) -> None:
    """Save ``src`` as a palette PNG at most ``width`` pixels wide."""
    image = (Image.open(src) if isinstance(src, Path) else src).convert("RGB")
    if image.width > width:
        image = image.resize((width, round(image.height * width / image.width)), Image.LANCZOS)
    image.quantize(colors=256, method=Image.Quantize.MAXCOVERAGE).save(dest, optimize=True)
    print(f"wrote {dest.relative_to(ROOT)} ({dest.stat().st_size // 1024} KiB)")


def screenshot(report: Path, dest: Path) -> None:
    chromium = shutil.which("chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        chromium = None
    if chromium is None:
        print("docs/report.png: skipped (no chromium or playwright)")
        return
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto(report.as_uri())
        page.select_option(".timeline-type", "human_plan_start")
        page.locator("table.timeline").scroll_into_view_if_needed()
        shot = report.with_name("shot.png")
        page.screenshot(path=str(shot))
        browser.close()
    small(shot, dest)


def auv(out: Path) -> None:
    """Run the AUV studies into ``out`` and save reduced copies of their figures."""
    scn = ROOT / "scenarios"
    cc = [str(HRI), "auv", "crosscurrent", str(scn / "auv_crosscurrent.yaml"), "--mode", "all"]
    subprocess.run([*cc, "-o", str(out / "cc"), "-q"], check=True)
    subprocess.run([str(HRI), "auv", "obstacles", str(scn / "auv_obstacles.yaml"), "-o",
                    str(out / "obstacles"), "-q"], check=True)
    subprocess.run([str(HRI), "auv", "calibrate", str(scn / "auv_crosscurrent.yaml"), "-o",
                    str(out / "calibrate"), "-q"], check=True)
    small(out / "cc" / "comparison.png", DOCS / "auv-comparison.png", 700)
    small(out / "cc" / "collaborative" / "mode_preference.png", DOCS / "auv-mode-preference.png",
          600)
    small(out / "obstacles" / "stages.png", DOCS / "auv-stages.png", 800)
    small(out / "obstacles" / "sensor_mode.png", DOCS / "auv-sensor-mode.png", 700)
    small(out / "calibrate" / "calibration.png", DOCS / "auv-calibration.png", 900)


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    only = ap.add_mutually_exclusive_group()
    only.add_argument("--auv", action="store_true", help="only the AUV figures")
    only.add_argument("--mission", action="store_true", help="only the mission figures")
    args = ap.parse_args()
    DOCS.mkdir(exist_ok=True)
    if not args.mission:
        with tempfile.TemporaryDirectory() as tmp:
            auv(Path(tmp))
    if args.auv:
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        run = [str(HRI), "run", str(ROOT / "scenarios" / "isr.yaml"), "-o", str(out / "run"), "-q"]
        subprocess.run([str(HRI), "plan", str(ROOT / "scenarios" / "isr.yaml"), "-o",
                        str(out / "plan"), "-q"], check=True)
        subprocess.run([*run, "--report"], check=True)
        small(out / "plan" / "plan.png", DOCS / "plan.png", 700)
        for name in ("paths", "snapshots", "trust"):
            small(out / "run" / f"{name}.png", DOCS / f"{name}.png")
        gif = Image.open(out / "run" / "run.gif")
        gif.seek(gif.n_frames * 2 // 3)
        small(gif.copy(), DOCS / "run-frame.png", 600)
        screenshot(out / "run" / "report.html", DOCS / "report.png")


if __name__ == "__main__":
    main()

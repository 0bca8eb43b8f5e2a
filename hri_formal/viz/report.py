"""``report.html``: one self-contained page of an output folder (``hri report``).

For the output folder of ``plan``, ``verify``, ``run`` or ``auv ...`` (or a folder of
several), :func:`write_report` writes ``report.html`` with the scenario summary, the plan
with an independent check of every robot's path against its specification (the LTL
evaluator on the recorded lasso), the assume-guarantee obligations with their
counterexamples laid out step by step, the mission result with what failed, the
assignments, the event timeline as a filterable table, the figures (embedded as data URIs,
with a workload plot drawn from the record) and the NuSMV models highlighted by pygments.
The page needs no network access: styles, script and images are all inside it.

Everything comes from the files in the folder; nothing is planned or simulated again.
"""

from __future__ import annotations

import base64
import io
import json
import mimetypes
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hri_formal.errors import ScenarioError

__all__ = ["report_html", "write_report"]

_CAPTIONS = {
    "plan": "each robot's plan: path to the loop, the loop, goals and obstacles",
    "paths": "paths travelled (thesis Fig. 4.7)",
    "snapshots": "key moments: planned (a-d) and travelled (e-h) paths (thesis Fig. 4.6)",
    "trust": "trust in each robot, human plans, faults, re-assignments (thesis Fig. 4.8)",
    "run": "the whole run",
    "workload": "the operator's utilization (workload) over the run",
}
_FIGURE_SUFFIXES = (".png", ".svg", ".gif")


def _data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _figures(folder: Path) -> list[dict[str, str]]:
    out = []
    for path in sorted(folder.iterdir()):
        if path.suffix.lower() in _FIGURE_SUFFIXES and not path.name.startswith("."):
            mime = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
            caption = _CAPTIONS.get(path.stem, "figure")
            out.append(
                {"name": path.name, "uri": _data_uri(path.read_bytes(), mime), "caption": caption}
            )
    return out


def _workload_figure(doc: Mapping[str, Any]) -> dict[str, str] | None:
    series = doc.get("utilization") or []
    if not series:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 2.6))
    try:
        ax.plot([s for s, _ in series], [g for _, g in series], color="0.2")
        ax.set_xlabel("simulation step")
        ax.set_ylabel("utilization")
        ax.set_ylim(0, 1.05)
        ax.set_title("operator workload")
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=90)
    finally:
        plt.close(fig)
    return {
        "name": "workload (from run.json)",
        "uri": _data_uri(buf.getvalue(), "image/png"),
        "caption": _CAPTIONS["workload"],
    }


def _text(value: Any) -> str:
    return json.dumps(value) if not isinstance(value, str) else value


def _scenario_summary(data: Mapping[str, Any]) -> dict[str, str]:
    ws = data.get("workspace", {})
    robots = ", ".join(
        f"{r.get('id')} at {r.get('start')}" + (f" (task {r['spec']})" if r.get("spec") else "")
        for r in data.get("robots", [])
        if isinstance(r, dict)
    )
    return {
        "name": str(data.get("name", "")),
        "description": str(data.get("description", "")),
        "grid": f"{ws.get('cols')} x {ws.get('rows')} cells of {ws.get('cell_size', 1.0)} m, "
        f"{len(ws.get('obstacles', []))} obstacles, {len(ws.get('regions', {}))} regions",
        "robots": robots,
        "goals": _text(data.get("goals", [])),
        "final_goals": _text(data.get("final_goals", [])),
        "spec": str(data.get("spec", "true")),
    }


def _plan_section(doc: Mapping[str, Any]) -> dict[str, Any]:
    from hri_formal.ltl.evaluator import Lasso, holds
    from hri_formal.ltl.parser import parse
    from hri_formal.planning.report import moves_text
    from hri_formal.planning.team import robot_system
    from hri_formal.scenario.load import scenario_from_dict

    sc = None
    if "scenario_data" in doc:
        sc = scenario_from_dict(doc["scenario_data"], "plan.json: scenario_data")
    robots = []
    for rid, entry in doc.get("robots", {}).items():
        row = {
            "id": rid,
            "status": entry.get("status"),
            "engine": entry.get("engine", "-"),
            "moves": moves_text(entry) if "prefix_moves" in entry else entry.get("moves", "-"),
            "seconds": entry.get("seconds", "-"),
            "spec": entry.get("spec", ""),
            "check": entry.get("reason", "no plan"),
            "check_class": "bad",
        }
        if "path" in entry and sc is not None:
            ts = robot_system(sc, rid)
            cells = [tuple(c) for c in entry["path"]]
            lasso = Lasso(tuple(ts.labels(c) for c in cells), entry["loop_start"])
            ok = holds(parse(entry["spec"]), lasso)
            row["check"] = (
                "the path satisfies the specification"
                if ok
                else "the path does NOT satisfy the specification"
            )
            row["check_class"] = "ok" if ok else "bad"
        robots.append(row)
    return {"status": doc.get("status"), "robots": robots}


def _trace(cex: Mapping[str, Any] | None) -> dict[str, Any] | None:
    if not cex or not cex.get("steps"):
        return None
    steps = cex["steps"]
    props = sorted({p for s in steps for p in s})
    return {
        "loop_start": cex.get("loop_start", 0),
        "steps": list(range(len(steps))),
        "rows": [{"prop": p, "bits": [bool(s.get(p)) for s in steps]} for p in props],
    }


def _verify_section(doc: Mapping[str, Any]) -> dict[str, Any]:
    css = {"holds": "ok", "fails": "bad"}
    obligations = [
        {
            **o,
            "css": css.get(o.get("verdict"), "unknown"),
            "trace": _trace(o.get("counterexample")),
        }
        for o in doc.get("obligations", [])
    ]
    return {
        "status": doc.get("status"),
        "team_spec": doc.get("team_spec", ""),
        "obligations": obligations,
    }


def _run_section(doc: Mapping[str, Any]) -> dict[str, Any]:
    result = doc.get("result", {})
    rows = []
    for key in ("spec_satisfied", "all_goals_reached", "collisions", "obstacle_contacts"):
        value = result.get(key)
        good = value is True or value == 0
        rows.append((key.replace("_", " "), value, "ok" if good else "bad"))
    for rid, conjuncts in result.get("tasks", {}).items():  # robots' own tasks, per conjunct
        for c in conjuncts:
            css = {"satisfied": "ok", "violated": "bad"}.get(c["verdict"], "")
            text = f"{c['verdict']} ({c['judged']}: {c['detail']})"
            rows.append((f"{rid}: {c['conjunct']}", text, css))
    rows.append(("minimum distance between robots (m)", result.get("min_distance_m"), ""))
    rows.append(("simulation steps", doc.get("steps"), ""))
    rows.append(("seed", doc.get("seed"), ""))
    failures: list[str] = []
    if not result.get("spec_satisfied", True) and "scenario_data" in doc:
        from hri_formal.mission.explain import failure_sentences
        from hri_formal.scenario.load import scenario_from_dict

        sc = scenario_from_dict(doc["scenario_data"], "run.json: scenario_data")
        failures = failure_sentences(doc, sc)
    from hri_formal.mission.explain import event_sentence

    events = []
    for e in doc.get("events", []):
        details = {k: v for k, v in e.items() if k not in ("step", "decision", "robot", "type")}
        events.append(
            {
                "step": e.get("step"),
                "decision": e.get("decision"),
                "robot": e.get("robot") or "-",
                "type": e.get("type"),
                "text": event_sentence(e),
                "details": json.dumps(details),
            }
        )
    assignments = [
        {
            "step": a.get("step"),
            "reason": a.get("reason"),
            "goals": json.dumps(a.get("goals")),
            "verified": a.get("verified"),
            "obligations": a.get("obligations"),
        }
        for a in doc.get("assignments", [])
    ]
    return {
        "result": rows,
        "failures": failures,
        "events": events,
        "event_types": sorted({e["type"] for e in events}),
        "assignments": assignments,
    }


def _models(folder: Path) -> list[dict[str, str]]:
    from markupsafe import Markup
    from pygments import highlight
    from pygments.formatters import HtmlFormatter
    from pygments.lexers import NuSMVLexer

    formatter = HtmlFormatter(cssclass="highlight")
    return [
        {"name": p.name, "html": Markup(highlight(p.read_text("utf-8"), NuSMVLexer(), formatter))}
        for p in sorted(folder.glob("*.smv"))
    ]


def _load(path: Path) -> dict[str, Any]:
    from hri_formal.viz.record import load_json

    return load_json(path)


def _section(folder: Path, root: Path) -> dict[str, Any]:
    rel = "." if folder == root else folder.relative_to(root).as_posix()
    section: dict[str, Any] = {
        "folder": rel,
        "anchor": "out-" + "".join(ch if ch.isalnum() else "-" for ch in rel),
        "scenario": None,
        "plan": None,
        "verify": None,
        "run": None,
        "metrics": None,
        "figures": [],
        "models": _models(folder),
    }
    scenario_data = None
    if (folder / "plan.json").is_file():
        doc = _load(folder / "plan.json")
        section["plan"] = _plan_section(doc)
        scenario_data = doc.get("scenario_data")
    if (folder / "verify.json").is_file():
        doc = _load(folder / "verify.json")
        section["verify"] = _verify_section(doc)
        scenario_data = scenario_data or doc.get("scenario_data")
    if (folder / "run.json").is_file():
        doc = _load(folder / "run.json")
        section["run"] = _run_section(doc)
        scenario_data = scenario_data or doc.get("scenario_data")
        workload = _workload_figure(doc)
        if workload:
            section["figures"].append(workload)
    if (folder / "metrics.json").is_file():
        doc = _load(folder / "metrics.json")
        section["metrics"] = [(k, json.dumps(v)) for k, v in doc.items()]
    if scenario_data:
        section["scenario"] = _scenario_summary(scenario_data)
    kinds = [k for k in ("plan", "verify", "run", "metrics") if section[k]]
    name = section["scenario"]["name"] if section["scenario"] else folder.name
    where = "" if rel == "." else f" (folder {rel})"
    section["heading"] = f"{name}: {', '.join(kinds)}{where}"
    section["figures"] = _figures(folder) + section["figures"]
    return section


def _folders(root: Path) -> list[Path]:
    names = ("plan.json", "run.json", "verify.json", "metrics.json")
    if not root.is_dir():
        raise ScenarioError("not a folder", str(root))
    found = [d for d in [root, *sorted(root.iterdir())] if d.is_dir()]
    return [d for d in found if any((d / n).is_file() for n in names)]


def report_html(root: Path) -> str:
    """Return the report page of the output folder ``root`` (see the module documentation).

    Raises
    ------
    ScenarioError
        When ``root`` is not a folder, holds no output (``plan.json``, ``verify.json``,
        ``run.json`` or ``metrics.json``, here or in a sub-folder), or one of them is not
        valid JSON.
    """
    from jinja2 import Environment, PackageLoader, select_autoescape
    from markupsafe import Markup
    from pygments.formatters import HtmlFormatter

    from hri_formal import __version__

    folders = _folders(root)
    if not folders:
        raise ScenarioError(
            "no plan.json, verify.json, run.json or metrics.json here or in its sub-folders",
            str(root),
        )
    env = Environment(
        loader=PackageLoader("hri_formal.viz", "templates"),
        autoescape=select_autoescape(["html", "j2"]),
    )
    sections = [_section(f, root) for f in folders]
    title = ", ".join(s["scenario"]["name"] for s in sections if s["scenario"]) or root.name
    return env.get_template("report.html.j2").render(
        title=title,
        root=str(root),
        version=__version__,
        sections=sections,
        pygments_css=Markup(HtmlFormatter(cssclass="highlight").get_style_defs(".highlight")),
    )


def write_report(root: Path) -> Path:
    """Write ``root/report.html`` (see :func:`report_html`); return its path."""
    path = root / "report.html"
    text = report_html(root)
    tmp = path.with_name(".report.html.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path

"""Draw an output folder's figures again from its JSON files alone (``hri figures``)."""

from __future__ import annotations

from pathlib import Path

from hri_formal.errors import ScenarioError

__all__ = ["output_folders", "redraw"]

OUTPUTS = ("plan.json", "run.json", "verify.json")


def output_folders(root: Path) -> list[Path]:
    """Return ``root`` and its sub-folders holding ``plan.json``, ``run.json`` or ``verify.json``.

    Raises
    ------
    ScenarioError
        When ``root`` is not a folder.
    """
    if not root.is_dir():
        raise ScenarioError("not a folder", str(root))
    found = [d for d in [root, *sorted(root.iterdir())] if d.is_dir()]
    return [d for d in found if any((d / name).is_file() for name in OUTPUTS)]


def redraw(root: Path, fmt: str = "png", animation: bool = True) -> list[Path]:
    """Draw again the figures of every output folder in ``root`` (see :func:`output_folders`).

    ``plan.json`` gives ``plan.FMT``; ``run.json`` gives ``paths``, ``trust`` and
    ``snapshots`` (``.FMT``) and ``run.gif``. Returns the files written.
    """
    from hri_formal.viz.grid import plan_figure_file
    from hri_formal.viz.mission import save_figures
    from hri_formal.viz.record import RunRecord, load_json

    written: list[Path] = []
    for folder in output_folders(root):
        if (folder / "plan.json").is_file():
            doc = load_json(folder / "plan.json")
            if "scenario_data" not in doc:
                raise ScenarioError(
                    "missing key: write the plan again with this version of hri",
                    str(folder / "plan.json"),
                    "scenario_data",
                )
            written.append(plan_figure_file(doc, folder, fmt))
        if (folder / "run.json").is_file():
            record = RunRecord.load(folder / "run.json")
            written += save_figures(record, folder, fmt=fmt, animation=animation)
    return written

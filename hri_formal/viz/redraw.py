"""Draw an output folder's figures again from its JSON files alone (``hri figures``)."""

from __future__ import annotations

from pathlib import Path

from hri_formal.errors import ScenarioError

__all__ = ["output_folders", "redraw"]

OUTPUTS = ("plan.json", "run.json", "verify.json")
#: The AUV records (:data:`hri_formal.viz.auv.AUV_OUTPUTS`, named here so that finding the
#: folders does not import matplotlib).
AUV_RECORDS = ("timeseries.json", "comparison.json", "calibration.json", "epsilon_study.json")


def output_folders(root: Path) -> list[Path]:
    """Return ``root`` and its sub-folders holding ``plan.json``, ``run.json`` or ``verify.json``.

    Also the folders holding an AUV record (:data:`AUV_RECORDS`), down to the
    sub-sub-folders (``hri auv crosscurrent --mode all`` writes ``OUT/MODE/``).

    Raises
    ------
    ScenarioError
        When ``root`` is not a folder.
    """
    if not root.is_dir():
        raise ScenarioError("not a folder", str(root))
    children = [d for d in sorted(root.iterdir()) if d.is_dir()]
    grandchildren = [g for d in children for g in sorted(d.iterdir()) if g.is_dir()]
    found = []
    for d in [root, *children, *grandchildren]:
        names = OUTPUTS + AUV_RECORDS if d is root or d in children else AUV_RECORDS
        if any((d / name).is_file() for name in names):
            found.append(d)
    return found


def redraw(root: Path, fmt: str = "png", animation: bool = True) -> list[Path]:
    """Draw again the figures of every output folder in ``root`` (see :func:`output_folders`).

    ``plan.json`` gives ``plan.FMT``; ``run.json`` gives ``paths``, ``trust`` and
    ``snapshots`` (``.FMT``) and ``run.gif``; the AUV records give their figures
    (:func:`hri_formal.viz.auv.redraw_auv`). Returns the files written.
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
        if any((folder / name).is_file() for name in AUV_RECORDS):
            from hri_formal.viz.auv import redraw_auv

            written += redraw_auv(folder, fmt)
    return written

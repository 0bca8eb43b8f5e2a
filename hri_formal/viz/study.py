"""Summary plots of a study: headline metrics against each varied key.

One figure per ``vary`` key with more than one value, ``summary_<key>.png``: for each
headline metric, its mean over the cases with that value (the other keys varying), with
the standard deviation as error bars and the number of cases in the title. Rows that
ended in an error are left out (their count is in the figure's title). A study that
varies nothing gets ``summary.png``, one bar per case.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

__all__ = ["HEADLINES", "summary_plots"]

#: Metrics plotted for each kind of study (those present in the rows).
HEADLINES = {
    "mission": ("spec_satisfied", "steps", "replans", "final_trust_mean", "mission_wall_s"),
    "auv": ("operator_share", "max_utilization", "mission_time_s", "waypoints_reached"),
}


def _number(v: Any) -> float | None:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, int | float) and math.isfinite(v):
        return float(v)
    return None


def _safe(key: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", key)


def summary_plots(study: Any, rows: tuple[dict[str, Any], ...], out: Path) -> list[Path]:
    """Write the summary figures of a study's rows into ``out``; return their paths.

    Parameters
    ----------
    study : Study
    rows : tuple of dict
        The results, one per case.
    out : Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("status") == "ok"]
    failed = len(rows) - len(ok)
    metrics = [
        m for m in HEADLINES.get(study.kind, ()) if any(_number(r.get(m)) is not None for r in ok)
    ]
    if not metrics:
        return []
    files = []
    keys = [k for k in study.vary_keys if len({repr(r.get(k)) for r in rows}) > 1]
    note = f" ({failed} failed case(s) left out)" if failed else ""
    for key in keys or [None]:
        fig, axes = plt.subplots(1, len(metrics), figsize=(3.4 * len(metrics), 3.2), squeeze=False)
        if key is None:
            labels = [str(r.get("case")) for r in ok]
            groups = [[r] for r in ok]
            xlabel = "case"
        else:
            values: list[Any] = []
            for r in rows:
                if r.get(key) not in values:
                    values.append(r.get(key))
            labels = [str(v) for v in values]
            groups = [[r for r in ok if r.get(key) == v] for v in values]
            xlabel = key
        for ax, metric in zip(axes[0], metrics, strict=True):
            means, stds = [], []
            for g in groups:
                vals = [x for x in (_number(r.get(metric)) for r in g) if x is not None]
                mean = sum(vals) / len(vals) if vals else math.nan
                var = sum((x - mean) ** 2 for x in vals) / len(vals) if vals else math.nan
                means.append(mean)
                stds.append(math.sqrt(var))
            pos = list(range(len(labels)))
            ax.bar(pos, means, yerr=stds, capsize=3, color="#4c72b0")
            ax.set_xticks(pos, labels, rotation=45 if len(labels) > 4 else 0, fontsize=8)
            ax.set_xlabel(xlabel)
            ax.set_title(metric, fontsize=9)
        fig.suptitle(f"{study.name}: {len(ok)} case(s){note}", fontsize=10)
        fig.tight_layout()
        path = out / (f"summary_{_safe(key)}.png" if key is not None else "summary.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files

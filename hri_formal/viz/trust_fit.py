"""The figure of a trust fit: reported trust against the fitted model, per robot.

A leaf module, like :mod:`hri_formal.viz.mission`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from hri_formal.mission.trust_fit import TrustFit  # noqa: E402

__all__ = ["trust_fit_figure", "plot_trust_fit"]


def trust_fit_figure(fit: TrustFit) -> Figure:
    """Return a figure with one panel per robot and a panel of reported against fitted.

    Per robot: the reports (dots) and the fitted model (line), one colour per session, over
    mission steps; the last panel plots every report against its fitted value (the
    diagonal is a perfect fit).
    """
    robots = list(fit.per_robot)
    sessions = list(dict.fromkeys(s.session for s in fit.series))
    colors = plt.get_cmap("tab10")
    n = len(robots) + 1
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    flat = list(axes.ravel())
    for ax, rid in zip(flat, robots, strict=False):
        for s in fit.series:
            if s.robot != rid:
                continue
            c = colors(sessions.index(s.session) % 10)
            fitted = fit.fitted[(s.session, s.robot)]
            steps = np.concatenate([[0], s.steps])
            ax.step(steps, fitted, where="post", color=c, lw=1.4, label=f"{s.session} fitted")
            ax.plot(
                s.report_steps,
                s.reports,
                "o",
                ms=3.5,
                color=c,
                alpha=0.8,
                label=f"{s.session} reported",
            )
        q = fit.per_robot[rid]
        r2 = "n/a" if q.r2 is None else f"{q.r2:.3f}"
        ax.set_title(f"{rid}: RMSE {q.rmse:.3f}, R² {r2}", fontsize=10)
        ax.set_xlabel("simulation step")
        ax.set_ylabel("trust")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        if len(sessions) <= 4:
            ax.legend(fontsize=7, loc="best")
    ax = flat[len(robots)]
    for s in fit.series:
        c = colors(sessions.index(s.session) % 10)
        ax.plot(
            s.reports,
            fit.fitted[(s.session, s.robot)][s.report_index],
            "o",
            ms=3.5,
            color=c,
            alpha=0.8,
        )
    ax.plot([0, 1], [0, 1], color="0.5", lw=0.8, ls="--")
    r2 = "n/a" if fit.overall.r2 is None else f"{fit.overall.r2:.3f}"
    ax.set_title(f"all: RMSE {fit.overall.rmse:.3f}, R² {r2}", fontsize=10)
    ax.set_xlabel("reported trust")
    ax.set_ylabel("fitted trust")
    ax.set_xlim(-0.03, 1.03)
    ax.set_ylim(-0.03, 1.03)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    for extra in flat[n:]:
        extra.set_visible(False)
    fig.suptitle(
        f"Trust model fitted to {fit.overall.reports} reports "
        f"({len(sessions)} session{'s' if len(sessions) != 1 else ''})"
    )
    fig.tight_layout()
    return fig


def plot_trust_fit(fit: TrustFit, path: Path) -> Path:
    """Save :func:`trust_fit_figure` as a PNG at ``path`` and return the path."""
    fig = trust_fit_figure(fit)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

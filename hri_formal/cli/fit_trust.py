"""``hri fit-trust`` (fit the trust model to reported trust) and ``hri simulate-session``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import (
    Progress,
    QuietOpt,
    ScenarioArg,
    TimeoutOpt,
    check_out_dir,
    fail,
    finite_float,
    prepare_out_dir,
    reported_errors,
    whole_number,
)
from hri_formal.cli.common import write_text_atomic as _write
from hri_formal.core.files import staged_folder
from hri_formal.errors import HriFormalError

__all__ = ["fit_trust", "simulate_session"]


def fit_trust(
    sessions: Annotated[
        list[Path], typer.Argument(help="Session logs (JSON Lines).", show_default=False)
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="The trust block to write (YAML).")
    ] = Path("trust.yaml"),
    free: Annotated[
        str,
        typer.Option(
            "--free",
            help="Comma-separated coefficients to fit (from A, B1, B2, C1, C2, D1, D2, C_O, "
            "C_G, C_H); the others are held at the first session's values.",
        ),
    ] = "A,B1,B2,C1,C2,D1,D2",
    fit_initial: Annotated[
        bool,
        typer.Option(
            "--fit-initial/--scenario-initial",
            help="Also fit each robot's initial trust per session (default: the scenario's).",
        ),
    ] = False,
    figure: Annotated[
        bool, typer.Option("--figures/--no-figures", help="Save trust_fit.png beside OUT.")
    ] = True,
    quiet: QuietOpt = False,
) -> None:
    """Fit the coefficients of eqs. 4.3-4.7 to the trust reports of session logs.

    Writes OUT (a scenario `trust:` block and a `fit:` block with RMSE and R^2 overall, per
    robot and per session, standard errors and warnings) and trust_fit.png beside it.
    Prints a warning for every coefficient the data cannot identify. Exit 2 for a bad
    session log or option.
    """
    from hri_formal.mission.session import read_session
    from hri_formal.mission.trust_fit import COEFFICIENTS, fit_report, fit_sessions

    progress = Progress(quiet)
    names = [n.strip() for n in free.split(",") if n.strip()]
    unknown = [n for n in names if n not in COEFFICIENTS]
    if unknown or not names:
        raise fail(
            f"--free: unknown coefficient(s) {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(COEFFICIENTS)}"
        )
    with reported_errors():
        check_out_dir(out.parent if str(out.parent) else Path("."))
        logs = [read_session(p) for p in sessions]
        try:
            fit = fit_sessions(logs, free=names, fit_initial=fit_initial)
        except HriFormalError:
            raise
        except ValueError as exc:  # too few reports for the unknowns
            raise fail(str(exc)) from None
        report = fit_report(fit)
        out_dir = prepare_out_dir(out.parent if str(out.parent) else Path("."))
        header = (
            "# Trust coefficients (thesis eqs. 4.3, 4.4, 4.7) fitted by `hri fit-trust` to "
            f"{fit.overall.reports} trust reports\n# of {', '.join(report['fit']['sessions'])}."
            " The `trust:` block goes into a scenario as it is.\n"
        )
        import yaml

        # staged, then moved into place together: a failure leaves earlier files intact
        with staged_folder(out_dir) as stage:
            _write(stage / out.name, header + yaml.safe_dump(report, sort_keys=False, width=100))
            if figure:
                from hri_formal.viz.trust_fit import plot_trust_fit

                plot_trust_fit(fit, stage / "trust_fit.png")
    coef = report["trust"]
    typer.echo("  ".join(f"{n}={coef[n]:.4g}" for n in fit.free))
    for rid, q in fit.per_robot.items():
        r2 = "n/a" if q.r2 is None else f"{q.r2:.3f}"
        typer.echo(f"{rid}: {q.reports} reports, RMSE {q.rmse:.4f}, R^2 {r2}")
    r2 = "n/a" if fit.overall.r2 is None else f"{fit.overall.r2:.3f}"
    typer.echo(f"overall: {fit.overall.reports} reports, RMSE {fit.overall.rmse:.4f}, R^2 {r2}")
    for w in fit.warnings:
        typer.echo(f"warning: {w}", err=True)
    progress(f"wrote {out}" + (f" and {out_dir / 'trust_fit.png'}" if figure else ""))


def simulate_session(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="The session log to write.")],
    noise: Annotated[
        float, typer.Option("--noise", parser=finite_float(0.0), help="Std. dev. of the reports.")
    ] = 0.02,
    report_every: Annotated[
        int,
        typer.Option(
            "--report-every", parser=whole_number(1), help="Report after every N-th decision step."
        ),
    ] = 1,
    seed: Annotated[
        int, typer.Option("--seed", parser=whole_number(), help="Seeds the report noise.")
    ] = 0,
    timeout: TimeoutOpt = 60.0,
    quiet: QuietOpt = False,
) -> None:
    """Write the session log of a simulated participant (no person, no browser).

    Runs the mission with the simulated operator; the participant reports every robot's
    trust as the model computes it with the scenario's trust block, plus Gaussian noise.
    hri fit-trust on such logs gives the scenario's coefficients back: a check of an
    experiment's pipeline before people take part.
    """
    from hri_formal.mission.simulated_session import simulate_session as simulate
    from hri_formal.scenario.load import load_scenario

    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out.parent if str(out.parent) else Path("."))
        sc = load_scenario(scenario)
        prepare_out_dir(out.parent if str(out.parent) else Path("."))
        if out.exists():
            raise fail(f"{out}: a session log is never overwritten; choose another --out")
        log = simulate(
            sc,
            out,
            seed=seed,
            noise=noise,
            report_every=report_every,
            timeout=timeout,
            scenario_file=scenario,
        )
    progress(f"{sc.name}: {log.steps} steps; wrote {out}")

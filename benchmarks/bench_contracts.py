"""Benchmark of the contract checks: LTL implication chains of growing size.

Families, for n propositions p1..pn:

- valid:   G(p1 -> F p2) & ... & G(p(n-1) -> F pn)  ->  G(p1 -> F pn)
- invalid: the same premise without its middle link  ->  G(p1 -> F pn)

Each implication is checked for validity by hri-formal (NuSMV in-process through pynusmv,
in persistent workers: the portfolio of a quick falsification by SAT-based bounded model
checking with a growing bound, on a resident model of free variables, then the complete
BDD checks racing each other, NuSMV's LTL algorithm and the emptiness of the initial fair
states of the formula's symbolic tableau; the column "by" says which engine decided)
and, when the ``chase_cps`` package
is installed, by chase-cps (one NuSMV subprocess per query, bounded model checking first,
then BDDs with ``-dynamic -coi``), on the same formulas. chase-cps is never a dependency:
install it into the environment for the comparison (``.venv/bin/pip install chase-cps``).
Without it, the figures the issue quoted for chase-cps are printed beside ours, labelled as
quoted (they are from another run, not measured here). Seconds are wall time per check
(median of ``--repeat`` runs; the first call that starts the worker is excluded and
reported); the machine's load average is printed, since both tools share its cores with
whatever else runs, and so is the processor time (user + system) of each check, which the
load changes much less: ours is the caller's plus the NuSMV job processes', chase-cps's is
the caller's plus its NuSMV subprocesses'. Every verdict is compared with the expected one:
a check reported as holding that does not, by either tool, is printed as UNSOUND and makes
the exit code 1.

Run::

    .venv/bin/python benchmarks/bench_contracts.py [--sizes 4 8 16 32 64 128] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import sys
import time
from pathlib import Path

from _progress import track

from hri_formal.checker import nusmv
from hri_formal.contracts.ltl_backend import is_valid
from hri_formal.ltl import Finally, Formula, Globally, Implies, Prop, conj


def chain(n: int, valid: bool) -> tuple[Formula, Formula]:
    """Return (premise, conclusion) of the chain family of size n."""
    links = [Globally(Implies(Prop(f"p{i}"), Finally(Prop(f"p{i + 1}")))) for i in range(1, n)]
    if not valid:
        del links[len(links) // 2]
    return conj(links), Globally(Implies(Prop("p1"), Finally(Prop(f"p{n}"))))


#: Issue 14's targets: chase-cps's wall time over ours, at least (valid, invalid chains).
TARGET_VALID = 5.0
TARGET_INVALID = 1.0
#: chase-cps figures quoted by the issue (seconds per check; not measured here).
QUOTED_CHASE = {(32, False): 0.02, (128, False): 0.05}


def _cpu_children() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _ours(
    premise: Formula, conclusion: Formula, timeout: float
) -> tuple[float, bool | None, str, float]:
    nusmv.job_cpu_seconds(reset=True)
    c0 = time.process_time()
    t0 = time.perf_counter()
    r = is_valid(Implies(premise, conclusion), timeout=timeout)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0 + nusmv.job_cpu_seconds()
    return wall, r.holds, r.method, cpu


def _chase_setup() -> object | None:
    try:
        import chase_cps
    except ImportError:
        return None
    if "CHASE_NUSMV" not in os.environ:
        local = Path(sys.executable).parent / "NuSMV"
        exe = str(local) if local.exists() else shutil.which("NuSMV")
        if exe is None:
            return None
        os.environ["CHASE_NUSMV"] = exe
    return chase_cps


def _chase(
    chase: object, premise: Formula, conclusion: Formula, n: int, timeout: float
) -> tuple[float, bool | None]:
    variables = {f"p{i}": "bool" for i in range(1, n + 1)}
    c0 = time.process_time() + _cpu_children()
    t0 = time.perf_counter()
    r = chase.implies(str(premise), str(conclusion), variables, backend="nusmv", timeout=timeout)  # type: ignore[attr-defined]
    seconds = time.perf_counter() - t0
    cpu = time.process_time() + _cpu_children() - c0
    verdict = {"valid": True, "invalid": False}.get(r.status)
    return seconds, verdict, cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 16, 32, 64, 128])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=300.0, help="per check, seconds")
    ap.add_argument("--no-chase", action="store_true", help="skip chase-cps even if installed")
    args = ap.parse_args()

    t0 = time.perf_counter()
    # Valid but neither subsumed nor refuted: both the pool and the race's worker start.
    is_valid(Implies(Globally(Prop("a")), Finally(Prop("a"))))
    print(f"hri-formal worker start-up (excluded): {time.perf_counter() - t0:.2f} s")
    chase = None if args.no_chase else _chase_setup()
    if chase is None:
        print("chase-cps: not run (not installed, or no NuSMV executable)")
    else:
        print(f"chase-cps {chase.__version__} with NuSMV at {os.environ['CHASE_NUSMV']}")  # type: ignore[attr-defined]

    print(f"load average (1, 5, 15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    verdict_text = {True: "valid", False: "invalid", None: "unknown"}
    header = (
        f"{'n':>3}  {'family':<8}  {'hri-formal s':>12}  {'cpu s':>8}  {'verdict':<8}  {'by':<3}"
    )
    if chase is not None:
        header += (
            f"  {'chase-cps s':>11}  {'cpu s':>8}  {'verdict':<8}  {'ratio':>7}  {'cpu ratio':>9}"
        )
    else:
        header += f"  {'chase-cps s (quoted)':>20}  {'ratio':>7}"
    print(header)
    print("-" * len(header))
    unsound = 0
    missed: list[str] = []  # the rows below issue 14's targets (with chase-cps measured)
    for n in track(args.sizes, "chain lengths"):
        for valid in (True, False):
            premise, conclusion = chain(n, valid)
            ours = [_ours(premise, conclusion, args.timeout) for _ in range(args.repeat)]
            ours_s = statistics.median(s for s, _, _, _ in ours)
            ours_c = statistics.median(c for _, _, _, c in ours)
            ours_v, method = ours[0][1], ours[0][2]
            family = "valid" if valid else "invalid"
            line = (
                f"{n:>3}  {family:<8}  {ours_s:>12.4f}  {ours_c:>8.3f}  "
                f"{verdict_text[ours_v]:<8}  {method:<3}"
            )
            bad = [v for _, v, _, _ in ours if v is not None and v != valid]
            if any(v is True for v in bad):
                unsound += 1
                line += "  UNSOUND(hri-formal)"
            elif bad:
                line += "  WRONG(hri-formal)"
            if chase is not None:
                theirs = [
                    _chase(chase, premise, conclusion, n, args.timeout) for _ in range(args.repeat)
                ]
                th_s = statistics.median(s for s, _, _ in theirs)
                th_c = statistics.median(c for _, _, c in theirs)
                th_v = theirs[0][1]
                ratio = th_s / ours_s if ours_s > 0 else float("inf")
                cpu_ratio = th_c / ours_c if ours_c > 0 else float("inf")
                line += (
                    f"  {th_s:>11.4f}  {th_c:>8.3f}  {verdict_text[th_v]:<8}  {ratio:>6.1f}x"
                    f"  {cpu_ratio:>8.1f}x"
                )
                if ratio < (TARGET_VALID if valid else TARGET_INVALID):
                    missed.append(f"n={n} {family} {ratio:.1f}x")
                if any(v is True and not valid for _, v, _ in theirs):
                    unsound += 1
                    line += "  UNSOUND(chase-cps)"
            elif (n, valid) in QUOTED_CHASE:
                q = QUOTED_CHASE[(n, valid)]
                line += f"  {q:>20.4f}  {q / ours_s:>6.1f}x"
            print(line, flush=True)
    print(f"load average (1, 5, 15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    if chase is not None:
        goal = (
            f"target (wall time ratio >= {TARGET_VALID:g}x on valid chains, "
            f">= {TARGET_INVALID:g}x on invalid ones, at every n)"
        )
        print(f"{goal}: {'met' if not missed else 'NOT met: ' + ', '.join(missed)}")
    if unsound:
        print(f"{unsound} check(s) reported as holding that do not")
        return 1
    print("no check reported as holding that does not")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The NuSMV backend: the only module of hri-formal that imports pynusmv.

NuSMV keeps global state, is not thread safe and may crash (a segmentation fault kills the
process that hosts it). So every check runs in a worker process that this module starts,
reuses and, on a crash or a time-out, kills and replaces. The caller never hosts NuSMV and
always gets an answer or a clear exception: :class:`~hri_formal.errors.CheckTimeout` or
:class:`~hri_formal.errors.ModelCheckerError`.

Inside the worker, each job runs in a process forked for it (so no NuSMV state carries
over between jobs, and a crash takes down only that job), on a thread with a large stack
(NuSMV recurses deeply on big models), with dynamic BDD variable reordering on unless the
job asks otherwise.

Faults: the worker dies with its caller. It asks the kernel for SIGKILL when the caller
goes (``prctl(PR_SET_PDEATHSIG)`` on Linux, when the worker was started from the main
thread), and it also watches the pipe from the caller while a job runs: when the caller is
gone (even after ``kill -9``), the worker kills the job and exits. Each job process gets the
same parent-death signal from the worker. Every job has a time limit, even when the caller
gives none (:data:`JOB_TIME_LIMIT`); the worker enforces it itself (and a CPU-time limit
backs it up), so a job never outlives its limit by more than a few seconds whatever
happens to the caller.

The kinds of job:

- :func:`check_ltl`: every ``LTLSPEC`` of a model; a violated one comes with its
  counterexample as a lasso (states, loop start). Optionally a quick falsification first:
  SAT-based bounded model checking with a small, growing bound (``bmc_bound``) within a time
  budget; a counterexample it finds is a real one (it is a path of the model), but finding
  none proves nothing, so a specification it cannot falsify goes on to the complete BDD
  check, the only source of ``holds=True``.
- :func:`falsify`: the same quick falsification for formulas over free propositions, on a
  resident worker that keeps a model of free variables loaded and set up for bounded
  model checking (a job only parses its formulas and solves).
- :func:`shortest_path_to`: breadth-first BDD reachability from the initial states to the
  states where a ``DEFINE`` holds; the path returned is a shortest one (what an
  ``INVARSPEC`` check computes).
- :func:`cheapest_lasso`: breadth-first BDD search for the lasso of least cost (prefix
  moves and loop moves weighted) whose loop passes through the states where a ``DEFINE``
  holds: the optimal plan in a product with a Büchi automaton.
"""

from __future__ import annotations

import atexit
import contextlib
import itertools
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

from hri_formal.errors import CheckTimeout, ModelCheckerError

__all__ = [
    "LtlResult",
    "PathResult",
    "bmc_lassos",
    "LassoResult",
    "check_ltl",
    "fair_emptiness",
    "check_ltl_race",
    "falsify",
    "pool_name",
    "pool_size",
    "cheapest_lasso",
    "shortest_path_to",
    "GridQuery",
    "grid_path",
    "grid_paths",
    "shutdown",
    "peak_memory_mb",
    "job_cpu_seconds",
    "DEFAULT_TIMEOUT",
    "JOB_TIME_LIMIT",
]

#: Default time limit of one check, in seconds.
DEFAULT_TIMEOUT = 300.0
#: Time limit of a job whose caller gives none (``timeout=None``), in seconds.
JOB_TIME_LIMIT = 3600.0
#: Seconds the worker waits past a job's limit before it kills the job itself.
_GRACE = 3.0
_STACK_BYTES = 1 << 30


@dataclass(frozen=True)
class LtlResult:
    """The verdict on one ``LTLSPEC``.

    Attributes
    ----------
    spec : str
        The specification as NuSMV printed it.
    holds : bool or None
        True when every path of the model satisfies it; None when left undecided (a
        bounded search alone, ``check_ltl(..., bdd=False)``, that found no counterexample).
    states : tuple of dict, optional
        When violated: the counterexample's states (variable name to value text), prefix
        then loop, without the repeated closing state.
    loop_start : int, optional
        Index in ``states`` where the loop begins.
    seconds : float
        Time NuSMV spent on this check.
    method : {"bdd", "bmc"}
        ``"bdd"``: the verdict of the complete BDD-based check (a proof when it holds).
        ``"bmc"``: a counterexample found by bounded model checking (``holds`` is then
        False). Its ``states`` are the ``bound + 1`` states of the bounded path and
        ``loop_start`` is None: when ``states[l]`` equals the last state the path may
        close its loop there, and without such a loop every infinite continuation of the
        states violates the specification. :func:`bmc_lassos` lists the candidates.
    bound : int, optional
        For ``"bmc"``: the bound at which the counterexample was found.
    bmc_seconds : float
        Time spent in bounded model checking on this specification (0 without it).
    """

    spec: str
    holds: bool | None
    states: tuple[dict[str, str], ...] | None
    loop_start: int | None
    seconds: float
    method: str = "bdd"
    bound: int | None = None
    bmc_seconds: float = 0.0


@dataclass(frozen=True)
class PathResult:
    """A shortest path of a model to a target, if one exists.

    Attributes
    ----------
    found : bool
        False when no reachable state satisfies the target.
    states : tuple of dict
        The path's states from an initial state to a target state (empty if not found).
    seconds : float
        Time spent in NuSMV (model building and search).
    reachable_layers : int
        Number of breadth-first layers explored.
    phases : dict of str to float
        Where the job's time went, seconds: ``"read"`` (parsing, flattening, encoding and
        building the BDD model), ``"search"`` (the breadth-first layers) and ``"trace"``
        (picking the path back through the layers and reading its states).
    """

    found: bool
    states: tuple[dict[str, str], ...]
    seconds: float
    reachable_layers: int
    phases: Mapping[str, float] = field(default_factory=dict)


# ------------------------------------------------------------------------------------------
# Worker side (runs in the child process; the only place pynusmv is imported)
# ------------------------------------------------------------------------------------------


def _load(model: str, reorder: bool) -> Any:
    from pynusmv import dd, glob

    glob.load_from_string(model)
    glob.compute_model()
    if reorder:
        dd.enable_dynamic_reordering()
    return glob


def _job_ltl(
    model: str, reorder: bool, bmc_bound: int = 0, bmc_budget: float = 0.0, bdd: bool = True
) -> list[dict[str, Any]]:
    from pynusmv import dd, glob, prop

    glob.load_from_string(model)
    glob.flatten_hierarchy()
    glob.encode_variables()
    falsified: dict[int, dict[str, Any]] = {}
    if bmc_bound > 0:
        falsified = _falsify_all(bmc_bound, bmc_budget)
    out = []
    built = False
    specs = [p for p in glob.prop_database() if p.type == prop.propTypes["LTL"]]
    for i, p in enumerate(specs):
        found = falsified.get(i)
        if found is not None and found["states"] is not None:
            out.append({"spec": str(p.expr), **found})
            continue
        if not bdd:  # bounded search only: undecided
            bmc_seconds = found["bmc_seconds"] if found is not None else 0.0
            out.append(
                {
                    "spec": str(p.expr),
                    "holds": None,
                    "states": None,
                    "loop_start": None,
                    "seconds": bmc_seconds,
                    "method": "bmc",
                    "bound": None,
                    "bmc_seconds": bmc_seconds,
                }
            )
            continue
        if not built:  # the BDD model, only when some specification needs it
            glob.compute_model()
            if reorder:
                dd.enable_dynamic_reordering()
            built = True
        bmc_seconds = found["bmc_seconds"] if found is not None else 0.0
        t0 = time.perf_counter()
        holds, states, loop = _explain_ltl(p.expr)
        out.append(
            {
                "spec": str(p.expr),
                "holds": holds,
                "states": states,
                "loop_start": loop,
                "seconds": time.perf_counter() - t0 + bmc_seconds,
                "method": "bdd",
                "bound": None,
                "bmc_seconds": bmc_seconds,
            }
        )
    return out


def _fair_one(model: str, reorder: bool) -> dict[str, Any]:
    t0 = time.perf_counter()
    fsm = _load(model, reorder).prop_database().master.bddFsm
    empty = (fsm.init & fsm.fair_states).is_false()
    return {"empty": bool(empty), "seconds": time.perf_counter() - t0}


def _job_fair(models: list[str], reorder: bool) -> list[dict[str, Any]]:
    """Decide, per model, whether no fair path starts in an initial state (worker side).

    Every model but the last is read in a forked process (cheaper than resetting NuSMV).
    """
    out = []
    for i, model in enumerate(models):
        if i == len(models) - 1:
            out.append(_fair_one(model, reorder))
            continue
        res = _in_fork(lambda m=model: _fair_one(m, reorder))
        if res is None:
            raise RuntimeError(f"NuSMV crashed on tableau model {i + 1} of {len(models)}")
        out.append(res)
    return out


def _own_cpu() -> float:
    """Return this process's processor seconds so far (user + system)."""
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _fork(fn: Any) -> tuple[int, Connection]:
    """Start ``fn()`` in a forked process; return its pid and the pipe its value comes on."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        _die_with_parent()
        try:
            Connection(w, readable=False).send((fn(), _own_cpu()))
        finally:
            os._exit(0)
    os.close(w)
    return pid, Connection(r, writable=False)


#: Forked parts of the running job to reap after it has answered (worker side).
_REAP_LATER: list[int] = []
#: Processor seconds of the job's forked parts reaped after it answered (worker side).
_LATE_CPU: list[float] = [0.0]


def _collect(pid: int, conn: Connection, reap: bool = True) -> Any:
    """Return the value a forked process sends (None when it died), and reap it.

    With ``reap=False`` the process is reaped only after the job has answered (a process
    that has sent its value may still take milliseconds to exit); the processor time it
    reports with its value is counted as the job's.
    """
    try:
        value, cpu = conn.recv()
    except EOFError:
        value, cpu = None, 0.0
    conn.close()
    if reap:
        os.waitpid(pid, 0)
    else:
        _REAP_LATER.append(pid)
        _LATE_CPU[0] += cpu
    return value


def _in_fork(fn: Any) -> Any:
    """Return ``fn()`` computed in a forked process; None when that process dies (worker side)."""
    return _collect(*_fork(fn))


def _side_ltl(model: str, reorder: bool) -> list[dict[str, Any]]:
    """Run the LTL side of a race: NuSMV's own LTL algorithm on ``model`` (worker side)."""
    from pynusmv.exception import NuSMVBddPickingError
    from pynusmv.init import deinit_nusmv, init_nusmv

    try:
        return _job_ltl(model, reorder)
    except NuSMVBddPickingError:  # as in _run_job: again without reordering
        if not reorder:
            raise
        deinit_nusmv()
        init_nusmv()
        return _job_ltl(model, False)


def _side_fair(tableaux: list[str]) -> list[dict[str, Any]]:
    """Run the tableau side of a race: is each tableau's set of fair states empty (worker side)."""
    return _job_fair(tableaux, False)


_SIDE_TASKS: dict[str, Any] = {"ltl": _side_ltl, "fair": _side_fair}
#: The processes forked in advance for the two sides of a race (worker side, see
#: :func:`_side_process`): name to (pid, task pipe, answer pipe).
_SIDES: dict[str, tuple[int, Connection, Connection]] = {}


def _side_process() -> tuple[int, Connection, Connection]:
    """Fork a process that waits for one side of a race (worker side).

    Forked by a standby job process before its job arrives, when the worker's last job
    was a race (a fork costs milliseconds, and so do the copy-on-write faults the side
    would take in NuSMV's tables: :func:`_prefault` runs here too, while it waits). It
    receives ``(name, *args)``, runs ``_SIDE_TASKS[name](*args)`` on a thread with a large
    stack and sends back ``(value, processor seconds)``, as a process of :func:`_fork`.
    Returns its pid, the pipe the task goes to and the pipe its answer comes on.
    """
    task_r, task_w = os.pipe()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(task_w)
        os.close(r)
        _die_with_parent()
        try:
            _prefault()
            try:
                task = Connection(task_r, writable=False).recv()
            except EOFError:  # not needed: the job was not a race
                os._exit(0)
            box: dict[str, Any] = {}
            t = threading.Thread(target=lambda: box.update(value=_SIDE_TASKS[task[0]](*task[1:])))
            t.start()
            t.join()
            Connection(w, readable=False).send((box["value"], _own_cpu()))
        finally:
            os._exit(0)
    os.close(task_r)
    os.close(w)
    return pid, Connection(task_w, readable=False), Connection(r, writable=False)


def _release_sides() -> None:
    """Let the sides forked in advance exit unused (worker side; reaped after the job)."""
    for pid, task, answer in _SIDES.values():
        task.close()
        answer.close()
        _REAP_LATER.append(pid)
    _SIDES.clear()


def _cpu_of(pid: int) -> float:
    """Return the processor seconds a live process has used so far (0 when unknown)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return 0.0


def _job_race(model: str, tableaux: list[str], reorder: bool) -> dict[str, Any]:
    """NuSMV's LTL algorithm on ``model`` against the tableaux, in two processes (worker side).

    Returns ``{"ltl": ..., "fair": ...}``, each the payload of its side or None when that
    side was stopped or died. Stops as soon as one side settles every specification:
    NuSMV's LTL check always does (a verdict and any counterexample); the tableaux do
    when every one of them is empty (every specification holds). The two sides run in the
    processes forked for them in advance when there are some, else in new forks.
    """
    import select

    tasks: dict[str, tuple[Any, ...]] = {"ltl": ("ltl", model, reorder), "fair": ("fair", tableaux)}
    running: dict[str, tuple[int, Connection]] = {}
    for name, task in tasks.items():
        if name in _SIDES:
            pid, to_side, answer = _SIDES.pop(name)
            try:
                to_side.send(task)
                to_side.close()
                running[name] = (pid, answer)
                continue
            except OSError:  # the side died: fork a new one
                to_side.close()
                answer.close()
                _REAP_LATER.append(pid)
        running[name] = _fork(lambda t=task: _SIDE_TASKS[t[0]](*t[1:]))
    got: dict[str, Any] = {}
    while running:
        ready, _, _ = select.select([c.fileno() for _, c in running.values()], [], [])
        for name, (pid, conn) in list(running.items()):
            if conn.fileno() in ready:
                got[name] = _collect(pid, conn, reap=False)  # None: that side died
                del running[name]
        if got.get("ltl") is not None:
            break
        fair = got.get("fair")
        if fair is not None and all(r["empty"] for r in fair):
            break
    for pid, conn in running.values():  # the side still running is stopped (reaped later)
        _LATE_CPU[0] += _cpu_of(pid)
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
        _REAP_LATER.append(pid)
        conn.close()
    return {"ltl": got.get("ltl"), "fair": got.get("fair")}


def _falsify_all(max_bound: int, budget: float) -> dict[int, dict[str, Any]]:
    """Bounded model checking of every LTLSPEC of the loaded, encoded model (worker side).

    For each specification, the bounds 0, 1, 2, ... up to ``max_bound`` are tried in turn
    (one SAT problem per bound, all loop-backs, NuSMV's bounded LTL semantics) until one
    is satisfiable or ``budget`` seconds have gone on that specification. Returns, per
    specification index, its counterexample (``states`` not None) or only the time spent.
    """
    from pynusmv import glob
    from pynusmv.bmc import glob as bmc_glob

    glob.build_boolean_model()
    bmc_glob.bmc_setup()
    try:
        return _falsify_each(bmc_glob.master_be_fsm(), max_bound, budget)
    finally:
        bmc_glob.bmc_exit()


def _falsify_each(fsm: Any, max_bound: int, budget: float) -> dict[int, dict[str, Any]]:
    from pynusmv import glob, prop

    specs = [p.expr for p in glob.prop_database() if p.type == prop.propTypes["LTL"]]
    return _falsify_nodes(fsm, specs, max_bound, budget)


def _falsify_nodes(
    fsm: Any,
    specs: Sequence[Any],
    max_bound: int,
    budget: float,
    keep: frozenset[str] = frozenset(),
) -> dict[int, dict[str, Any]]:
    """Bounded model checking of each specification node on ``fsm`` (worker side).

    ``keep``: when not empty, the only variables a counterexample's states report.
    """
    from pynusmv.be.expression import Be
    from pynusmv.bmc import utils as bmc_utils
    from pynusmv.sat import Polarity, SatSolverFactory, SatSolverResult
    from pynusmv_lower_interface.nusmv.bmc import bmc as nsbmc
    from pynusmv_lower_interface.nusmv.parser import parser as nsparser

    constants = (nsparser.TRUEEXP, nsparser.FALSEEXP)
    out: dict[int, dict[str, Any]] = {}
    for i, expr in enumerate(specs):
        t0 = time.perf_counter()
        found: dict[str, Any] = {"states": None}
        # NuSMV 2.5.4's bounded semantics aborts the process on a specification that
        # simplifies to a constant (e.g. "a & FALSE"); those with a constant anywhere are
        # left to the BDD check.
        skip = _mentions(expr._ptr, constants)
        # The negated specification in negation normal form, once for every bound (what
        # pynusmv's generate_ltl_problem computes anew at each call).
        wff: Any = None if skip else bmc_utils.make_negated_nnf_boolean_wff(expr)
        for k in range(0 if skip else max_bound + 1):
            if time.perf_counter() - t0 > budget:
                break
            problem = Be(
                nsbmc.Bmc_Gen_LtlProblem(fsm._ptr, wff._ptr, k, bmc_utils.all_loopbacks()),
                fsm.encoding.manager,
            )
            cnf = problem.inline(True).to_cnf()
            solver = SatSolverFactory.create(incremental=False, proof=False)
            solver += cnf
            solver.polarity(cnf, Polarity.POSITIVE)
            if solver.solve() != SatSolverResult.SATISFIABLE:
                continue
            trace = bmc_utils.generate_counter_example(fsm, problem, solver, k)
            states = [{str(sym): str(val) for sym, val in step} for step in trace]
            if keep:
                states = [{v: x for v, x in st.items() if v in keep} for st in states]
            found = {
                "holds": False,
                "states": states,
                "loop_start": None,
                "method": "bmc",
                "bound": k,
            }
            break
        seconds = time.perf_counter() - t0
        found["bmc_seconds"] = seconds
        found["seconds"] = seconds
        out[i] = found
    return out


_OPERATORS = (
    "CONTEXT AND OR NOT IMPLIES IFF XOR XNOR EQUAL NOTEQUAL OP_NEXT OP_GLOBAL OP_FUTURE "
    "UNTIL RELEASES OP_PREC OP_NOTPRECNOT OP_HISTORICAL OP_ONCE SINCE TRIGGERED"
).split()


_INNER: set[int] = set()  # the node types of _OPERATORS (worker side, filled once)


def _mentions(root: Any, types: tuple[int, ...]) -> bool:
    """Return whether a NuSMV expression tree has a node of one of ``types``.

    Only the logical and temporal operators are descended into (the children of a leaf
    such as an ``ATOM`` are not nodes).
    """
    from pynusmv_lower_interface.nusmv.node import node as nsnode
    from pynusmv_lower_interface.nusmv.parser import parser as nsparser

    if not _INNER:
        _INNER.update(getattr(nsparser, name) for name in _OPERATORS)
    inner = _INNER
    car, cdr = nsnode.car, nsnode.cdr
    stack = [root]
    while stack:
        n = stack.pop()
        if n is None:
            continue
        if n.type in types:
            return True
        if n.type in inner:
            stack.append(car(n))
            stack.append(cdr(n))
    return False


def _explain_ltl(spec: Any) -> tuple[bool, list[dict[str, str]] | None, int | None]:
    """Check an LTL spec and extract the counterexample with its true loop point.

    pynusmv's ``check_explain_ltl_spec`` drops the tableau variables before it returns the
    path, so the loop-back state cannot be told apart from an earlier state with the same
    robot variables. Here the loop point is found on the full product states first.
    """
    from pynusmv import glob
    from pynusmv.dd import BDD, BDDList, Cube, DDManager
    from pynusmv.fsm import BddFsm
    from pynusmv.prop import propTypes
    from pynusmv_lower_interface.nusmv.compile import compile as nscompile
    from pynusmv_lower_interface.nusmv.compile.symb_table import symb_table as nssymb_table
    from pynusmv_lower_interface.nusmv.dd import dd as nsdd
    from pynusmv_lower_interface.nusmv.enc.bdd import bdd as nsencbdd
    from pynusmv_lower_interface.nusmv.fsm.bdd import bdd as nsfsmbdd
    from pynusmv_lower_interface.nusmv.ltl import ltl as nsltl
    from pynusmv_lower_interface.nusmv.mc import mc as nsmc
    from pynusmv_lower_interface.nusmv.node import node as nsnode
    from pynusmv_lower_interface.nusmv.opt import opt as nsopt
    from pynusmv_lower_interface.nusmv.prop import prop as nsprop

    prop_ = nsprop.Prop_create_partial(spec._ptr, propTypes["LTL"])
    algo = nsopt.OptsHandler_get_enum_option_value(
        nsopt.OptsHandler_get_instance(), "oreg_justice_emptiness_bdd_algorithm"
    )
    no_compassion = (
        nscompile.FlatHierarchy_get_compassion(glob.global_compile_flathierarchy()) is None
    )
    saved = None
    if no_compassion and algo == nsfsmbdd.BDD_OREG_JUSTICE_EMPTINESS_BDD_ALGORITHM_EL_FWD:
        saved = nsfsmbdd.Bdd_elfwd_check_set_and_save_options(nsfsmbdd.BDD_ELFWD_OPT_ALL)
    struct = nsltl.Ltl_StructCheckLtlSpec_create(prop_)
    try:
        nsltl.Ltl_StructCheckLtlSpec_build(struct)
        nsltl.Ltl_StructCheckLtlSpec_check(struct)
        holds = nsprop.Prop_get_status(prop_) == nsprop.Prop_True
        if holds:
            return True, None, None
        fsm = BddFsm(struct.fsm)
        manager = DDManager(nsencbdd.BddEnc_get_dd_manager(struct.bdd_enc))
        first = BDD(nsencbdd.BddEnc_pick_one_state(struct.bdd_enc, struct.s0), dd_manager=manager)
        compassion = not nsfsmbdd.FairnessList_is_empty(
            nsfsmbdd.compassionList2fairnessList(nsfsmbdd.BddFsm_get_compassion(fsm._ptr))
        )
        if compassion:
            raw = nsltl.witness(fsm._ptr, struct.bdd_enc, first._ptr)
        else:
            start = nsnode.cons(nsnode.bdd2node(nsdd.bdd_dup(first._ptr)), None)
            raw = nsnode.reverse(
                nsmc.explain(fsm._ptr, struct.bdd_enc, start, struct.spec_formula, None)
            )
        seq = BDDList(raw, ddmanager=manager).to_tuple() if raw is not None else (first,)
        full_states = list(seq[0::2])
        tableau = Cube(
            nsencbdd.BddEnc_get_layer_vars_cube(
                struct.bdd_enc, struct.tableau_layer, nssymb_table.VFT_ALL
            ),
            dd_manager=manager,
        )
        visible = [_state_values(fsm, fsm.pick_one_state(s.forsome(tableau))) for s in full_states]
        # The path closes its loop where the last product state occurred before. Several
        # earlier positions may hold that state; the earliest gives the longest cycle, which
        # contains every shorter candidate cycle and so meets every fairness condition.
        last = full_states[-1]
        loop = next((i for i, s in enumerate(full_states[:-1]) if s.equal(last)), None)
        if loop is None:
            if len(full_states) == 1:  # a single state that loops on itself
                return False, visible, 0
            # Fall back to the visible states (the caller re-checks every plan).
            loop = next((i for i, v in enumerate(visible[:-1]) if v == visible[-1]), None)
        if loop is None:
            raise RuntimeError("NuSMV returned a counterexample without a loop")
        return False, visible[:-1], loop
    finally:
        nsltl.Ltl_StructCheckLtlSpec_destroy(struct)
        if saved is not None:
            nsfsmbdd.Bdd_elfwd_restore_options(nsfsmbdd.BDD_ELFWD_OPT_ALL, saved)
        nsprop.Prop_destroy(prop_)


def _state_values(fsm: Any, state: Any) -> dict[str, str]:
    """Return the values of the state variables (not the DEFINEs) of one state.

    pynusmv's ``State.get_str_values`` also evaluates every DEFINE, which dominates the
    cost of reading long traces of models with large label definitions.
    """
    from pynusmv_lower_interface.nusmv.compile.symb_table import symb_table as nssymb_table
    from pynusmv_lower_interface.nusmv.enc.bdd import bdd as nsbddenc
    from pynusmv_lower_interface.nusmv.node import node as nsnode

    table = fsm.bddEnc.symbTable._ptr
    layers = nssymb_table.SymbTable_get_class_layer_names(table, None)
    symbols = nssymb_table.SymbTable_get_layers_sf_vars(table, layers)
    assignments = nsbddenc.BddEnc_assign_symbols(fsm.bddEnc._ptr, state._ptr, symbols, 0, None)
    values = {}
    cursor = assignments
    while cursor:
        pair = nsnode.car(cursor)
        values[nsnode.sprint_node(nsnode.car(pair))] = nsnode.sprint_node(nsnode.cdr(pair))
        cursor = nsnode.cdr(cursor)
    return values


def _interleave(groups: list[list[str]]) -> None:
    """Interleave the BDD bits of each group of variables, most significant bits first.

    Called between encoding the variables and building the model (worker side). By
    default NuSMV puts all bits of one variable before the next variable's; for the
    column and row of a grid cell the interleaved order gives smaller BDDs of sets of
    cells and faster images.
    """
    from pynusmv import glob
    from pynusmv_lower_interface.nusmv.enc.bdd import bdd as nsbddenc

    enc = glob.bdd_encoding()._ptr
    with tempfile.TemporaryDirectory() as tmp:
        current = os.path.join(tmp, "current.ord")
        nsbddenc.BddEnc_write_var_ordering(enc, current, nsbddenc.DUMP_BITS)
        with open(current) as fh:
            bits = [line.strip() for line in fh if line.strip()]
        order = list(bits)
        for group in groups:
            by_var = [[b for b in bits if b.rsplit(".", 1)[0] == v] for v in group]
            if not all(by_var):
                continue  # a variable NuSMV dropped or did not split into bits
            mixed = [b for layer in itertools.zip_longest(*by_var) for b in layer if b]
            first = min(order.index(b) for b in mixed)
            order = [b for b in order if b not in set(mixed)]
            order[first:first] = mixed
        if order == bits:
            return
        wanted = os.path.join(tmp, "wanted.ord")
        with open(wanted, "w") as fh:
            fh.write("\n".join(order) + "\n")
        nsbddenc.BddEnc_force_order_from_filename(enc, wanted)


def _load_reach(model: str, reorder: bool, interleave: list[list[str]]) -> Any:
    """Read a model for reachability: interleaved grid bits, IWLS95 partitioning."""
    from pynusmv import dd, glob
    from pynusmv_lower_interface.nusmv.opt import opt as nsopt

    glob.load_from_string(model)
    glob.flatten_hierarchy()
    glob.encode_variables()
    if interleave:
        _interleave(interleave)
    # IWLS95 conjunctive partitioning with early quantification: about a quarter faster
    # images than the default threshold clustering on grid models.
    nsopt.OptsHandler_set_option_value(
        nsopt.OptsHandler_get_instance(), "partition_method", "Iwls95CP"
    )
    glob.compute_model()
    if reorder:
        dd.enable_dynamic_reordering()
    return glob


def _job_reach(
    model: str, target: str, reorder: bool, interleave: list[list[str]] | None = None
) -> dict[str, Any]:
    from pynusmv import mc

    t0 = time.perf_counter()
    glob = _load_reach(model, reorder, interleave or [])
    fsm = glob.prop_database().master.bddFsm
    goal = mc.eval_simple_expression(fsm, target)
    t1 = time.perf_counter()
    frontier = fsm.init & fsm.state_constraints
    reached = frontier
    layers = [frontier]
    while True:
        if frontier.intersected(goal):
            hit = frontier & goal
            break
        # The image is already within the invariants (NuSMV constrains it).
        frontier = fsm.post(frontier) - reached
        if frontier.is_false():
            phases = {"read": t1 - t0, "search": time.perf_counter() - t1, "trace": 0.0}
            return {"found": False, "states": [], "layers": len(layers), "phases": phases}
        reached = reached | frontier
        layers.append(frontier)
    t2 = time.perf_counter()
    state = fsm.pick_one_state(hit)
    path = [state]
    for layer in reversed(layers[:-1]):
        state = fsm.pick_one_state(fsm.pre(state) & layer)
        path.append(state)
    path.reverse()
    states = [_state_values(fsm, s) for s in path]
    phases = {"read": t1 - t0, "search": t2 - t1, "trace": time.perf_counter() - t2}
    return {"found": True, "states": states, "layers": len(layers), "phases": phases}


#: The model a resident worker keeps loaded (worker side): its key, the fsm, a BDD per cell.
_RESIDENT: dict[str, Any] = {}


def _drop_resident() -> None:
    """Forget the resident model, if any, and start NuSMV afresh (resident worker side)."""
    from pynusmv.init import deinit_nusmv, init_nusmv

    if _RESIDENT:
        _RESIDENT.clear()
        deinit_nusmv()
        init_nusmv()


def _load_resident(model: str, key: Any, bounds: list[int]) -> None:
    """Load the bare grid model of a resident worker and its cell table (worker side).

    Runs in the worker itself, so every job forked afterwards inherits the loaded model,
    the BDD of each cell and the BDD of the whole domain; loading again only when the key
    changes.
    """
    from pynusmv import mc

    _drop_resident()
    glob = _load_reach(model, False, [["x", "y"]])
    fsm = glob.prop_database().master.bddFsm
    x_min, x_max, y_min, y_max = bounds
    xs = {x: mc.eval_simple_expression(fsm, f"x = {x}") for x in range(x_min, x_max + 1)}
    ys = {y: mc.eval_simple_expression(fsm, f"y = {y}") for y in range(y_min, y_max + 1)}
    cells = {(x, y): bx & by for x, bx in xs.items() for y, by in ys.items()}
    domain = fsm.init & ~fsm.init  # false
    for b in xs.values():
        domain = domain | b
    every_y = domain & ~domain
    for b in ys.values():
        every_y = every_y | b
    # The image of each single cell (its moves), for the frontier's cells that have a
    # forbidden move: cheaper than one image of the frontier without each of them.
    succ = {c: fsm.post(b) for c, b in cells.items()}
    _RESIDENT.update(
        key=key,
        fsm=fsm,
        cells=cells,
        succ=succ,
        # NuSMV's pointers of the same BDDs (alive as long as those), for the jobs' search
        # (:class:`_RawBdds`), built once here rather than in every job.
        cell_ptrs={c: b._ptr for c, b in cells.items()},
        succ_ptrs={c: b._ptr for c, b in succ.items()},
        domain=domain & every_y,
        bounds=bounds,
        allowed={},
    )


def pool_name(i: int) -> str:
    """Return the name of variable ``i`` of a free-variable pool (see :func:`falsify`)."""
    return f"v{i}"


def pool_size(n: int) -> int:
    """Return the pool that holds ``n`` free variables: the least power of two >= max(n, 8).

    Pools come in few sizes, so that the resident model is seldom loaded again.
    """
    size = 8
    while size < n:
        size *= 2
    return size


def _pool_model(n_vars: int) -> str:
    names = "".join(f"    {pool_name(i)} : boolean;\n" for i in range(n_vars))
    return f"-- hri-formal: {n_vars} free boolean variables\nMODULE main\nVAR\n{names}"


def _load_pool(n_vars: int) -> None:
    """Load a model of ``n_vars`` free boolean variables, ready for bounded model checking.

    Runs in a resident worker itself (like :func:`_load_resident`): the model is parsed,
    encoded and its bounded-model-checking structures built once, and every job forked
    afterwards starts from them.
    """
    from pynusmv import glob
    from pynusmv.bmc import glob as bmc_glob

    _drop_resident()
    glob.load_from_string(_pool_model(n_vars))
    glob.flatten_hierarchy()
    glob.encode_variables()
    glob.build_boolean_model()
    bmc_glob.bmc_setup()
    _RESIDENT.update(key=("pool", n_vars), be_fsm=bmc_glob.master_be_fsm())


def _job_pool(job: dict[str, Any]) -> list[dict[str, Any]]:
    """Bounded model checking of LTL formulas over the resident pool of variables."""
    from pynusmv import node, parser

    nodes = [node.Node.from_ptr(parser.parse_ltl_spec(text)) for text in job["specs"]]
    keep = frozenset(pool_name(i) for i in range(int(job["keep"])))
    found = _falsify_nodes(_RESIDENT["be_fsm"], nodes, job["bmc_bound"], job["bmc_budget"], keep)
    out = []
    for i, text in enumerate(job["specs"]):
        r = found[i]
        if r["states"] is None:
            r = {**r, "holds": None, "loop_start": None, "method": "bmc", "bound": None}
        out.append({"spec": text, **r})
    return out


def _prepare_allowed(forbidden: Sequence[Any]) -> None:
    """Build (and keep) the BDD of the cells not in ``forbidden`` (resident worker side).

    Robots on one map mostly share their forbidden cells (the obstacles): the worker
    builds the set once and every job forked afterwards inherits it.
    """
    cache: dict[Any, Any] = _RESIDENT["allowed"]
    key = tuple((c[0], c[1]) for c in forbidden)
    if key in cache:
        return
    domain = _RESIDENT["domain"]
    if len(cache) >= 8:
        cache.pop(next(iter(cache)))
    cache[key] = domain & ~_union(_RESIDENT["cells"], key, domain & ~domain)


def _resident_ready(job: dict[str, Any]) -> bool:
    """Whether the resident worker has the model (and allowed cells) of a grid or pool job."""
    if job["kind"] == "pool":
        return bool(_RESIDENT.get("key") == ("pool", job["n_vars"]))
    if _RESIDENT.get("key") != job["key"]:
        return False
    key = tuple((c[0], c[1]) for c in job["query"]["forbidden"])
    return key in _RESIDENT["allowed"]


def _union(cells: Mapping[tuple[int, int], Any], items: Sequence[Any], empty: Any) -> Any:
    out = empty
    for c in items:
        out = out | cells[(c[0], c[1])]
    return out


class _RawBdds:
    """BDD operations on NuSMV's own pointers, without pynusmv's wrapper objects.

    A grid job makes thousands of small BDD operations; pynusmv wraps each result in an
    object it registers for clean-up, which took about half of a job's time. Here the
    results are bare pointers that are never freed: a job runs in a forked process that
    exits right after it answers (its leaked references die with it), so this is for jobs
    only, never for the resident worker itself.
    """

    def __init__(self, fsm: Any) -> None:
        from pynusmv_lower_interface.nusmv.dd import dd as nsdd
        from pynusmv_lower_interface.nusmv.fsm.bdd import bdd as nsfsmbdd

        self.manager = fsm.bddEnc.DDmanager
        self._mgr = self.manager._ptr
        self._fsm = fsm._ptr
        self._and, self._or, self._not = nsdd.bdd_and, nsdd.bdd_or, nsdd.bdd_not
        self._is_false = nsdd.bdd_is_false
        self._image = nsfsmbdd.BddFsm_get_forward_image

    def and_(self, a: Any, b: Any) -> Any:
        return self._and(self._mgr, a, b)

    def or_(self, a: Any, b: Any) -> Any:
        return self._or(self._mgr, a, b)

    def minus(self, a: Any, b: Any) -> Any:
        return self._and(self._mgr, a, self._not(self._mgr, b))

    def is_false(self, a: Any) -> bool:
        return bool(self._is_false(self._mgr, a))

    def post(self, a: Any) -> Any:
        return self._image(self._fsm, a)

    def union(self, cells: Mapping[tuple[int, int], Any], items: Sequence[Any], empty: Any) -> Any:
        out = empty
        for c in items:
            out = self._or(self._mgr, out, cells[(c[0], c[1])])
        return out

    def wrap(self, a: Any) -> Any:
        """Return a pynusmv BDD of ``a`` (which it will not free)."""
        from pynusmv.dd import BDD

        return BDD(a, self.manager, freeit=False)


def _job_grid(query: dict[str, Any]) -> dict[str, Any]:
    """Earliest-arrival path in the resident grid model, constraints given as data.

    The breadth-first search of the timed shortest encoding (``shortest.smv.j2`` with
    reservations), with the step counter taken out of the model: layer ``k`` holds the
    cells the robot can be in at step ``k``; the cells taken at step ``k`` are removed
    from it and the forbidden moves (swaps) from its image. Up to the horizon the layers
    are time-indexed (a cell may come back at a later step); from then on only parked
    cells are taken, the constraints no longer change and the search subtracts the cells
    reached, as the text model's saturated counter does. The target at step ``k``: a
    final cell that no robot is parked in and none enters at step ``k`` or later. The
    search works on NuSMV's pointers directly (:class:`_RawBdds`).
    """
    t0 = time.perf_counter()
    fsm = _RESIDENT["fsm"]
    raw = _RawBdds(fsm)
    cells, succ = _RESIDENT["cell_ptrs"], _RESIDENT["succ_ptrs"]
    x_min, x_max, y_min, y_max = _RESIDENT["bounds"]
    domain = _RESIDENT["domain"]._ptr
    false = raw.minus(domain, domain)
    allowed = _RESIDENT["allowed"][tuple((c[0], c[1]) for c in query["forbidden"])]._ptr
    horizon = int(query["horizon"])
    sx, sy = query["start"]
    taken: dict[int, list[Any]] = {}
    for c, k in query["taken"]:
        if abs(c[0] - sx) + abs(c[1] - sy) <= k:  # farther cells cannot be reached by then
            taken.setdefault(int(k), []).append(c)
    parked_from: dict[int, list[Any]] = {}
    for c, k in query["parked"]:
        parked_from.setdefault(int(k), []).append(c)
    # A final cell is a target from the step after another robot was last in it, and
    # never if one is parked in it.
    parked_cells = {(c[0], c[1]) for c, _k in query["parked"]}
    last = {(c[0], c[1]): int(k) for c, k in query["last"]}
    clear_from: dict[int, list[Any]] = {}
    for c in query["final"]:
        cell = (c[0], c[1])
        if cell not in parked_cells:
            clear_from.setdefault(last.get(cell, -1) + 1, []).append(cell)
    final = false
    swaps: dict[int, dict[tuple[int, int], list[Any]]] = {}
    for a, b, k in query["moves"]:
        if abs(a[0] - sx) + abs(a[1] - sy) <= k:
            swaps.setdefault(int(k), {}).setdefault((a[0], a[1]), []).append(b)
    parked_now = raw.union(cells, parked_from.get(0, []), false)

    frontier = raw.and_(cells[(sx, sy)], allowed) if query["start_ok"] else false
    layers = [frontier]
    reached = false
    k = 0
    hit = None
    pending = sorted(clear_from)
    while True:
        while pending and pending[0] <= k:
            clear = raw.union(cells, clear_from.pop(pending.pop(0)), false)
            final = raw.or_(final, raw.and_(clear, allowed))
        goal = raw.and_(frontier, final)
        if not raw.is_false(goal):
            hit = goal
            break
        forbidden_moves = swaps.get(k, {})
        sources = [a for a in forbidden_moves if not raw.is_false(raw.and_(frontier, cells[a]))]
        image = raw.post(raw.minus(frontier, raw.union(cells, sources, false)))
        for a in sources:
            image = raw.or_(image, raw.minus(succ[a], raw.union(cells, forbidden_moves[a], false)))
        parked_now = raw.union(cells, parked_from.get(k + 1, []), parked_now)
        image = raw.minus(raw.and_(image, allowed), parked_now)
        image = raw.minus(image, raw.union(cells, taken.get(k + 1, []), false))
        if k + 1 >= horizon:
            if k + 1 == horizon:
                reached = image
            else:
                image = raw.minus(image, reached)
                reached = raw.or_(reached, image)
        frontier = image
        k += 1
        if raw.is_false(frontier):
            break
        layers.append(frontier)
    t1 = time.perf_counter()
    if hit is None:
        phases = {"read": 0.0, "search": t1 - t0, "trace": 0.0}
        return {"found": False, "states": [], "layers": len(layers), "phases": phases}

    def cell_of(values: dict[str, str]) -> tuple[int, int]:
        return (int(values.get("x", x_min)), int(values.get("y", y_min)))

    state = fsm.pick_one_state(raw.wrap(hit))
    values = _state_values(fsm, state)
    states = [values]
    for j in range(len(layers) - 2, -1, -1):
        here = cell_of(values)
        sources = [a for a, bs in swaps.get(j, {}).items() if here in {tuple(b) for b in bs}]
        pre = fsm.pre(state)  # kept while its pointer is in use
        choice = raw.minus(raw.and_(pre._ptr, layers[j]), raw.union(cells, sources, false))
        state = fsm.pick_one_state(raw.wrap(choice))
        values = _state_values(fsm, state)
        states.append(values)
    states.reverse()
    phases = {"read": 0.0, "search": t1 - t0, "trace": time.perf_counter() - t1}
    return {"found": True, "states": states, "layers": len(layers), "phases": phases}


def _first_meeting(cumulative: list[Any], target: Any, lo: int = 0) -> int | None:
    """Return the least index whose cumulative union meets ``target`` (binary search).

    ``lo``: an index known not to be above the answer.
    """
    if (cumulative[-1] & target).is_false():
        return None
    hi = len(cumulative) - 1
    lo = min(lo, hi)
    while lo < hi:
        mid = (lo + hi) // 2
        if (cumulative[mid] & target).isnot_false():
            hi = mid
        else:
            lo = mid + 1
    return lo


def _cumulative(layers: list[Any]) -> list[Any]:
    out = [layers[0]]
    for layer in layers[1:]:
        out.append(out[-1] | layer)
    return out


def _through(
    fsm: Any,
    inv: Any,
    reach: Any,
    p: Any,
    i_p: int,
    u0: list[Any],
    d0: list[Any],
    a: int,
    b: int,
    limit: int | None,
) -> dict[str, Any] | None:
    """Return the cheapest lasso whose loop passes through the state ``p``, below ``limit``.

    The loop enters at a state ``e`` (the lasso is init -> e -> p -> e): the cost is
    ``b * d0(e) + a * (d(e, p) + d(p, e))``, or ``b * d0(p) + a * cycle(p)`` when e = p.
    """

    def below(cost: int) -> bool:
        return limit is None or cost < limit

    # As d(init, p) <= d(init, e) + d(e, p), a lasso entered at e costs at least
    # min(a, b) * d(init, p) + a * d(p, e): the layers from p need go no further.
    low = min(a, b) * i_p
    best: dict[str, Any] | None = None
    fwd, seen = [p], p
    while below(low + a * len(fwd)):
        image = fsm.post(fwd[-1]) & inv
        if best is None and (image & p).isnot_false():  # a shortest cycle through p
            cost = b * i_p + a * len(fwd)
            if below(cost):
                best = {"cost": cost, "i": i_p, "j": 0, "k": len(fwd), "e": p}
                limit = cost
                if not below(low + a * len(fwd)):
                    break
        nxt = image & ~seen
        if nxt.is_false():
            break
        seen = seen | nxt
        fwd.append(nxt)
    # Layers of the distance to p: a loop through e != p has d(e, p) + d(p, e) >= k + 1.
    back, seen = [p], p
    while below(a * (len(back) + 1)):
        prev = fsm.pre(back[-1]) & inv & reach & ~seen
        if prev.is_false():
            break
        seen = seen | prev
        back.append(prev)
    back_cum = _cumulative(back)
    for j in range(1, len(fwd)):
        if not below(max(low + a * j, a * (j + 1))):
            break
        rest = fwd[j]
        k0 = _first_meeting(back_cum, rest)
        if k0 is None:
            continue
        for k in range(max(k0, 1), len(back)):
            if not below(a * (j + k)):
                break
            part = rest & back[k]
            if part.isnot_false():
                rest = rest & ~back[k]
                # d(init, e) >= d(init, p) - k, and b * d(init, e) must stay below the rest.
                top = len(u0) - 1 if limit is None else (limit - a * (j + k) - 1) // b
                lo = max(0, i_p - k)
                if lo <= top:
                    i = _first_meeting(u0[: top + 1], part, lo)
                    if i is not None:
                        limit = b * i + a * (j + k)
                        best = {"cost": limit, "i": i, "j": j, "k": k, "e": part & d0[i]}
                if rest.is_false():
                    break
    if best is not None:
        best["back"] = back
        best["fwd"] = fwd
    return best


def _job_lasso(model: str, accepting: str, a: int, b: int, reorder: bool) -> dict[str, Any]:
    """Find the cheapest lasso of a product model whose loop meets ``accepting``.

    Cost of a lasso: ``b`` per prefix move plus ``a`` per loop move (integers).
    """
    from pynusmv import mc

    glob = _load(model, reorder)
    fsm = glob.prop_database().master.bddFsm
    # The invariants, and only valid encodings (a complement such as ~p has invalid ones).
    inv = fsm.state_constraints & fsm.bddEnc.statesMask
    acc = mc.eval_simple_expression(fsm, accepting) & inv
    d0 = [fsm.init & inv]
    reach = d0[0]
    while True:
        nxt = fsm.post(d0[-1]) & inv & ~reach
        if nxt.is_false():
            break
        reach = reach | nxt
        d0.append(nxt)
    # Keep the reachable states with an infinite path (a lasso never leaves them).
    alive = reach
    while True:
        kept = alive & fsm.pre(alive)
        if kept.equal(alive):
            break
        alive = kept
    inv = inv & alive
    reach = reach & alive
    d0 = [layer & alive for layer in d0]
    acc = acc & alive
    u0 = _cumulative(d0)
    best: dict[str, Any] | None = None
    candidates = 0
    low = min(a, b)
    for i_p, layer in enumerate(d0):
        if best is not None and low * i_p + a >= best["cost"]:
            break  # no lasso through a later accepting state can be cheaper
        cand = layer & acc
        while cand.isnot_false():
            if best is not None and low * i_p + a >= best["cost"]:
                break
            p = fsm.pick_one_state(cand)
            cand = cand & ~p
            candidates += 1
            found = _through(
                fsm, inv, reach, p, i_p, u0, d0, a, b, None if best is None else best["cost"]
            )
            if found is not None:
                best = found
                best["p"] = p
    stats = {"candidates": candidates, "layers": len(d0)}
    if best is None:
        return {"found": False, "states": [], "loop_start": 0, **stats}
    return {"found": True, **_lasso_path(fsm, inv, best, d0), **stats}


def _lasso_path(fsm: Any, inv: Any, best: dict[str, Any], d0: list[Any]) -> dict[str, Any]:
    """Return the states of the lasso ``best`` describes (picked layer by layer)."""
    p, i, j, k = best["p"], best["i"], best["j"], best["k"]
    back, fwd = best["back"], best["fwd"]
    e = fsm.pick_one_state(best["e"])
    prefix = [e]
    for layer in reversed(d0[:i]):
        prefix.append(fsm.pick_one_state(fsm.pre(prefix[-1]) & inv & layer))
    path = prefix[::-1]
    if j == 0:  # the loop enters at p: a shortest cycle through p (layers from p)
        cycle = []
        cur = p
        for kk in range(k - 1, 0, -1):
            cur = fsm.pick_one_state(fsm.pre(cur) & inv & fwd[kk])
            cycle.append(cur)
        path.extend(reversed(cycle))
    else:  # e -> p along the layers to p, then p -> e along the layers from p
        cur = e
        for kk in range(k - 1, -1, -1):
            cur = fsm.pick_one_state(fsm.post(cur) & inv & back[kk])
            path.append(cur)
        tail = []
        cur = e
        for jj in range(j - 1, 0, -1):
            cur = fsm.pick_one_state(fsm.pre(cur) & inv & fwd[jj])
            tail.append(cur)
        path.extend(reversed(tail))
    return {
        "states": [_state_values(fsm, s) for s in path],
        "loop_start": i,
        "prefix_moves": i,
        "loop_moves": j + k,
        "cost": best["cost"],
    }


def _run_job(job: dict[str, Any], initialised: bool = False) -> dict[str, Any]:
    """Run one job; ``initialised`` says NuSMV is initialised already (a fresh fork).

    The job's process exits right after it answers, so NuSMV is torn down only before a
    retry, not after the job.
    """
    from pynusmv.exception import NuSMVBddPickingError
    from pynusmv.init import deinit_nusmv, init_nusmv

    t0 = time.perf_counter()
    reorder = job["reorder"]
    while True:
        if not initialised:
            init_nusmv()
            initialised = True
        try:
            if job["kind"] == "ltl":
                payload: Any = _job_ltl(
                    job["model"],
                    reorder,
                    job.get("bmc_bound", 0),
                    job.get("bmc_budget", 0.0),
                    job.get("bdd", True),
                )
            elif job["kind"] == "reach":
                payload = _job_reach(job["model"], job["target"], reorder, job.get("interleave"))
            elif job["kind"] == "race":
                payload = _job_race(job["model"], job["tableaux"], reorder)
            elif job["kind"] == "fair":
                payload = _job_fair(job["models"], reorder)
            elif job["kind"] == "lasso":
                payload = _job_lasso(job["model"], job["target"], job["a"], job["b"], reorder)
            elif job["kind"] == "grid":
                payload = _job_grid(job["query"])
            elif job["kind"] == "pool":
                payload = _job_pool(job)
            else:
                raise ValueError(f"unknown job kind {job['kind']!r}")
            break
        except NuSMVBddPickingError:
            # With dynamic reordering, NuSMV 2.5.4 can lose its state masks and fail to
            # extract a counterexample; the same job without reordering does not.
            if not reorder:
                raise
            reorder = False
            deinit_nusmv()
            initialised = False
    return {"ok": True, "payload": payload, "seconds": time.perf_counter() - t0}


def _run_guarded(job: dict[str, Any]) -> dict[str, Any]:
    """Run a job (on the job's large-stack thread); exceptions become an error result."""
    try:
        return _run_job(job, initialised=True)
    except Exception as exc:  # reported to the caller, which raises
        return {
            "ok": False,
            "error": f"{type(exc).__name__}: {exc}",
            "trace": traceback.format_exc(),
        }


def _die_with_parent() -> None:
    """Ask Linux to send SIGKILL to this process when its parent exits (no-op elsewhere)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


#: Address ranges of the memory NuSMV's initialisation maps (worker side, see :func:`_prefault`).
_NUSMV_MAPS: list[tuple[int, int]] = []
_MADV_POPULATE_WRITE = 23  # Linux 5.14 and later


def _anonymous_maps() -> set[tuple[int, int]]:
    """Return the private writable anonymous mappings of this process (Linux; else empty)."""
    out: set[tuple[int, int]] = set()
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) == 5 and parts[1].startswith("rw") and parts[1].endswith("p"):
                    lo, hi = parts[0].split("-")
                    out.add((int(lo, 16), int(hi, 16)))
    except OSError:
        pass
    return out


def _prefault() -> None:
    """Give this forked process its own copy of NuSMV's initialised tables now (worker side).

    ``init_nusmv`` maps one table of about 10 MB that every job writes all over;
    in a forked job each first write to one of those pages is a copy-on-write fault, about
    a third of a small job's time. The standby child copies them while it waits for its
    job (``madvise(MADV_POPULATE_WRITE)``, about 5 ms), off the job's critical path. Where
    that call is not available, nothing happens and the job pays the faults as before.

    Not in every standby child: the copy costs processor time that the jobs running
    beside it (on two cores) then lack. A race's standby hands its job to its two
    processes, which copy for themselves; a pool's bounded search (SAT, hardly any BDD)
    writes to few of those pages. Skipping the copy in those two took about a fifth off
    a small valid contract check (26 ms against 32 ms, n = 4, quiet machine).
    """
    if not _NUSMV_MAPS:
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        for lo, hi in _NUSMV_MAPS:
            libc.madvise(ctypes.c_void_p(lo), ctypes.c_size_t(hi - lo), _MADV_POPULATE_WRITE)
    except (OSError, AttributeError):
        pass


def _job_limit(job: dict[str, Any]) -> float:
    limit = job.get("timeout")
    return float(limit) if limit is not None else JOB_TIME_LIMIT


def _wait_reply(
    reply: Connection, inbox: Connection, pid: int, limit: float, standby: int = 0
) -> Any:
    """Wait for a job's answer; kill the job on its time limit or when the caller is gone.

    Returns the answer, None when the job died without one, or the string "timeout".
    """
    import select

    deadline = time.monotonic() + limit + _GRACE
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            return "timeout"
        ready, _, _ = select.select([reply.fileno(), inbox.fileno()], [], [], min(left, 1.0))
        if reply.fileno() in ready:
            try:
                return reply.recv()
            except EOFError:
                return None
        if inbox.fileno() in ready:
            # The caller sends nothing while a job runs: the pipe is readable because the
            # caller is gone (end of file). Kill the job and leave.
            for child in (pid, standby) if standby else (pid,):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(child, signal.SIGKILL)
                os.waitpid(child, 0)
            os._exit(0)


def _preload() -> None:
    """Import every pynusmv module a job uses, so that no forked job imports any."""
    import importlib

    for name in (
        "pynusmv.dd",
        "pynusmv.exception",
        "pynusmv.fsm",
        "pynusmv.glob",
        "pynusmv.mc",
        "pynusmv.prop",
        "pynusmv.sat",
        "pynusmv.trace",
        "pynusmv.bmc.glob",
        "pynusmv.bmc.ltlspec",
        "pynusmv.bmc.utils",
        "pynusmv.be.expression",
        "pynusmv.node",
        "pynusmv.parser",
        "pynusmv_lower_interface.nusmv.bmc.bmc",
        "pynusmv_lower_interface.nusmv.compile.compile",
        "pynusmv_lower_interface.nusmv.compile.symb_table.symb_table",
        "pynusmv_lower_interface.nusmv.dd.dd",
        "pynusmv_lower_interface.nusmv.enc.bdd.bdd",
        "pynusmv_lower_interface.nusmv.fsm.bdd.bdd",
        "pynusmv_lower_interface.nusmv.ltl.ltl",
        "pynusmv_lower_interface.nusmv.mc.mc",
        "pynusmv_lower_interface.nusmv.node.node",
        "pynusmv_lower_interface.nusmv.opt.opt",
        "pynusmv_lower_interface.nusmv.parser.parser",
        "pynusmv_lower_interface.nusmv.prop.prop",
    ):
        importlib.import_module(name)


def _standby_child(
    inbox: Connection, outbox: Connection, sides: bool = False
) -> tuple[int, Connection, Connection]:
    """Fork the process that will run the next job, ready before the job arrives.

    Returns its pid, the pipe the job goes to and the pipe its answer comes back on. The
    child waits for one job, runs it, answers with its own processor time and peak memory
    (so the worker can forward the answer before the child has exited), and exits. With
    ``sides``, it first forks the two processes of a race (:func:`_side_process`), which
    exit unused when the job is not a race. It copies NuSMV's tables (:func:`_prefault`)
    unless it has such processes or the worker keeps a pool.
    """
    import resource

    job_r, job_w = os.pipe()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the job's own process
        _die_with_parent()  # the worker forked it from its main thread
        os.close(job_w)
        os.close(r)
        inbox.close()
        outbox.close()  # only the worker answers the caller: if it dies, the caller sees EOF
        if sides:  # a race runs in its two processes: this one only hands it on
            for name in _SIDE_TASKS:
                _SIDES[name] = _side_process()
        elif "be_fsm" not in _RESIDENT:  # a pool's bounded search barely writes to them
            _prefault()
        box: dict[str, Any] = {}

        def serve() -> None:  # on the large-stack thread, started before the job arrives
            try:
                job = Connection(job_r, writable=False).recv()
            except EOFError:  # the worker is shutting down
                return
            if job["kind"] != "race":
                _release_sides()
            cpu = int(_job_limit(job) + 2 * _GRACE) + 1
            with contextlib.suppress(ValueError, OSError):
                resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))
            box["result"] = _run_guarded(job)

        t = threading.Thread(target=serve, name="nusmv")
        t.start()
        t.join()
        if "result" not in box:
            os._exit(0)
        result = box["result"]
        usage = resource.getrusage(resource.RUSAGE_SELF)
        forks = resource.getrusage(resource.RUSAGE_CHILDREN)  # forked parts of the job
        result["peak_kb"] = max(usage.ru_maxrss, forks.ru_maxrss)
        seconds = usage.ru_utime + usage.ru_stime + forks.ru_utime + forks.ru_stime
        result["cpu_seconds"] = seconds + _LATE_CPU[0]
        Connection(w, readable=False).send(result)
        for part in _REAP_LATER:  # the job's forked parts, stopped or done
            with contextlib.suppress(ChildProcessError):
                os.waitpid(part, 0)
        os._exit(0)
    os.close(job_r)
    os.close(w)
    return pid, Connection(job_w, readable=False), Connection(r, writable=False)


def _worker_entry(
    read_fd: int, write_fd: int, parent_pid: int = 0, pdeathsig: bool = False
) -> None:
    """Serve jobs from the caller until it sends None or closes the pipe (worker side).

    The worker imports pynusmv once, then runs every job in a fresh forked child: NuSMV's
    global state never carries over from one job to the next (repeated jobs in one
    process were seen to slow down by two orders of magnitude), and a crash of NuSMV
    kills only that child, which the worker reports. Every pynusmv module is imported and
    NuSMV is initialised here once, before any model is read, so every child starts from
    the same initialised, empty state without paying for it (nor for tearing it down: the
    child exits right after answering). That is about a third of a small job's time. The
    child for the next job is forked as soon as a job has been handed to its child, while
    that job runs, and a finished child is reaped after its answer has been forwarded, so
    neither the fork nor the exit (about 10 ms each on a loaded machine) is on the
    critical path of back-to-back small jobs.

    A resident worker (one that serves ``grid`` jobs, :func:`grid_path`) loads its bare
    grid model into its own process, once per model key, so that every job forked from it
    starts with the model and its cell BDDs built; it serves no other kind of job. When a
    job needs a model the standby child was forked without, the worker loads it and
    forks a new standby child first.
    """
    if pdeathsig:
        _die_with_parent()
    if parent_pid and os.getppid() != parent_pid:
        return  # the caller died before the parent-death signal was armed
    import resource

    from pynusmv.init import init_nusmv

    _preload()  # imported once, inherited by every forked child
    untouched = _anonymous_maps()
    init_nusmv()
    _NUSMV_MAPS[:] = sorted(_anonymous_maps() - untouched)

    inbox = Connection(read_fd, writable=False)
    outbox = Connection(write_fd, readable=False)
    threading.stack_size(_STACK_BYTES)
    pid, job_pipe, reply = _standby_child(inbox, outbox)
    while True:
        try:
            job = inbox.recv()
        except EOFError:
            job = None
        if job is None:
            job_pipe.close()  # the standby child reads end of file and exits
            os.waitpid(pid, 0)
            return
        load_cpu = 0.0
        if job["kind"] in ("grid", "pool") and not _resident_ready(job):
            job_pipe.close()  # the standby child was forked without this model or cells
            os.waitpid(pid, 0)
            before = resource.getrusage(resource.RUSAGE_SELF)
            try:
                if job["kind"] == "pool":
                    _load_pool(int(job["n_vars"]))
                else:
                    if _RESIDENT.get("key") != job["key"]:
                        _load_resident(job["model"], job["key"], job["bounds"])
                    _prepare_allowed(job["query"]["forbidden"])
            except Exception as exc:  # reported to the caller, which raises
                _RESIDENT.clear()
                outbox.send({"ok": False, "error": f"{type(exc).__name__}: {exc}"})
                pid, job_pipe, reply = _standby_child(inbox, outbox)
                continue
            after = resource.getrusage(resource.RUSAGE_SELF)
            load_cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
            pid, job_pipe, reply = _standby_child(inbox, outbox)
        try:
            job_pipe.send(job)
        except (BrokenPipeError, OSError):
            pass  # the standby child died; its status is reported below
        job_pipe.close()
        running, running_reply = pid, reply
        # The next job's process is forked while this one runs (on another core). A race
        # already keeps both cores busy: its successor is forked once it has answered,
        # with the processes of a race ready in it (races come in runs).
        race = job["kind"] == "race"
        if not race:
            pid, job_pipe, reply = _standby_child(inbox, outbox)
        answer = _wait_reply(
            running_reply, inbox, running, _job_limit(job), standby=0 if race else pid
        )
        running_reply.close()
        result: dict[str, Any] | None = answer if isinstance(answer, dict) else None
        if result is not None:
            result["cpu_seconds"] = float(result.get("cpu_seconds", 0.0)) + load_cpu
            outbox.send(result)
            if race:
                pid, job_pipe, reply = _standby_child(inbox, outbox, sides=True)
            os.waitpid(running, 0)
            continue
        if race:
            pid, job_pipe, reply = _standby_child(inbox, outbox)
        _, status, usage = os.wait4(running, 0)
        if answer == "timeout":
            limit = _job_limit(job)
            result = {
                "ok": False,
                "crash": "time limit",
                "timeout": limit,
                "error": f"NuSMV did not finish within {limit:g} s",
            }
        else:
            sig = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
            code = os.WEXITSTATUS(status) if os.WIFEXITED(status) else None
            how = f"signal {sig}" if sig is not None else f"exit code {code}"
            result = {"ok": False, "crash": how, "error": f"NuSMV crashed ({how})"}
        result["peak_kb"] = usage.ru_maxrss  # the job process's peak resident memory
        result["cpu_seconds"] = usage.ru_utime + usage.ru_stime + load_cpu
        outbox.send(result)


# ------------------------------------------------------------------------------------------
# Caller side
# ------------------------------------------------------------------------------------------


class _Worker:
    """A child process hosting NuSMV, started on first use and replaced after a failure."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen[bytes] | None = None
        self._conn: Connection | None = None
        self._send: Connection | None = None
        self._log: Any = None
        self._log_offset = 0
        self.peak_kb = 0
        self.cpu_seconds = 0.0
        self._pid = os.getpid()
        self._lock = threading.Lock()

    def _start(self) -> None:
        # A fresh interpreter (not multiprocessing's spawn, which re-imports the caller's
        # main script) talking over a pipe pair of its own; NuSMV's chatter goes to a file.
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        self._log = tempfile.TemporaryFile()
        main = threading.current_thread() is threading.main_thread()
        code = (
            "from hri_formal.checker.nusmv import _worker_entry; "
            f"_worker_entry({to_child_r}, {from_child_w}, {os.getpid()}, {main})"
        )
        self._proc = subprocess.Popen(
            [sys.executable, "-c", code],
            pass_fds=(to_child_r, from_child_w),
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=self._log,
            env={**os.environ, "PYTHONPATH": _package_root_path()},
            start_new_session=True,
        )
        os.close(to_child_r)
        os.close(from_child_w)
        self._send = Connection(to_child_w, readable=False)
        self._conn = Connection(from_child_r, writable=False)
        self._pid = os.getpid()

    def _kill(self) -> None:
        if self._proc is not None:
            if self._proc.poll() is None:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(self._proc.pid, signal.SIGKILL)  # the worker and its job
                self._proc.kill()
            self._proc.wait(timeout=5)
        for c in (self._send, self._conn):
            if c is not None:
                c.close()
        self._proc = self._conn = self._send = None

    def _log_tail(self) -> str:
        if self._log is None:
            return ""
        self._log.seek(self._log_offset)
        lines = self._log.read().decode(errors="replace").strip().splitlines()
        return "\n".join(lines[-5:])

    def _alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def start(self) -> None:
        """Start the worker process now if it is not running."""
        with self._lock:
            if self._pid != os.getpid():
                self._proc = self._conn = self._send = None
            if not self._alive():
                self._kill()
                self._start()

    def run(self, job: dict[str, Any], timeout: float | None) -> dict[str, Any]:
        if timeout is None:
            timeout = JOB_TIME_LIMIT
        job = {**job, "timeout": timeout}
        with self._lock:
            if self._pid != os.getpid():  # forked caller: the worker belongs to the parent
                self._proc = self._conn = self._send = None
            if not self._alive():
                self._kill()
                self._start()
            assert self._conn is not None and self._send is not None
            self._log_offset = os.fstat(self._log.fileno()).st_size
            try:
                self._send.send(job)
                ready = self._conn.poll(timeout)
            except (BrokenPipeError, OSError) as exc:
                self._kill()
                raise ModelCheckerError(f"the NuSMV worker could not be reached: {exc}") from exc
            except BaseException:  # Ctrl-C, a command's time limit: the job must not go on
                self._kill()
                raise
            if not ready:
                self._kill()
                raise CheckTimeout(f"NuSMV did not finish within {timeout:g} s")
            try:
                result = self._conn.recv()
            except (EOFError, OSError):
                code = self._proc.wait(timeout=5) if self._proc is not None else None
                tail = self._log_tail()
                self._kill()
                how = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
                detail = f": {tail}" if tail else ""
                raise ModelCheckerError(f"NuSMV crashed ({how}){detail}") from None
        self.peak_kb = max(self.peak_kb, int(result.get("peak_kb", 0)))
        if not result["ok"] and "timeout" in result:
            raise CheckTimeout(result["error"])
        self.cpu_seconds += float(result.get("cpu_seconds", 0.0))
        if not result["ok"] and "crash" in result:
            tail = self._log_tail()
            detail = f": {tail}" if tail else ""
            raise ModelCheckerError(f"{result['error']}{detail}")
        if not result["ok"]:
            tail = self._log_tail()
            self.shutdown()  # NuSMV's global state may be inconsistent after an error
            detail = f"\n{tail}" if tail else ""
            raise ModelCheckerError(f"NuSMV rejected the model: {result['error']}{detail}")
        return result

    def shutdown(self) -> None:
        with self._lock:
            if self._send is not None and self._alive():
                try:
                    self._send.send(None)
                    assert self._proc is not None
                    self._proc.wait(timeout=5)
                except (OSError, subprocess.TimeoutExpired):
                    pass
            self._kill()


def _package_root_path() -> str:
    """Return PYTHONPATH for the worker: this package's parent folder first."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    rest = os.environ.get("PYTHONPATH", "")
    return root + (os.pathsep + rest if rest else "")


_WORKER = _Worker()
atexit.register(_WORKER.shutdown)
#: The resident workers of :func:`grid_path` (a pool: :func:`grid_paths` runs one job on each).
_RESIDENTS: list[_Worker] = []


def _resident(i: int) -> _Worker:
    while len(_RESIDENTS) <= i:
        w = _Worker()
        _RESIDENTS.append(w)
        atexit.register(w.shutdown)
    return _RESIDENTS[i]


#: The resident worker of :func:`falsify` (a pool of free variables kept loaded).
_POOL = _Worker()
atexit.register(_POOL.shutdown)


def _all_workers() -> list[_Worker]:
    return [_WORKER, _POOL, *_RESIDENTS]


def peak_memory_mb(reset: bool = False) -> float:
    """Return the largest peak resident memory of a NuSMV job so far, in MB.

    Each job runs in a process of its own; this is the largest of their peaks (Linux
    ``ru_maxrss``) since the last reset.

    Parameters
    ----------
    reset : bool
        Start a new measurement after reading.
    """
    value = max(w.peak_kb for w in _all_workers()) / 1024.0
    if reset:
        for w in _all_workers():
            w.peak_kb = 0
    return value


def job_cpu_seconds(reset: bool = False) -> float:
    """Return the processor time (user + system) of the NuSMV jobs so far, in seconds.

    Each job runs in a process of its own; this adds up their times since the last reset
    (the caller's own time is not included). Benchmarks use it to compare work done
    independently of how loaded the machine is.

    Parameters
    ----------
    reset : bool
        Start a new measurement after reading.
    """
    value = sum(w.cpu_seconds for w in _all_workers())
    if reset:
        for w in _all_workers():
            w.cpu_seconds = 0.0
    return value


def shutdown() -> None:
    """Stop the NuSMV worker processes (new ones start on the next check)."""
    for w in _all_workers():
        w.shutdown()


def check_ltl(
    model: str,
    timeout: float | None = DEFAULT_TIMEOUT,
    reorder: bool = True,
    bmc_bound: int = 0,
    bmc_budget: float = 0.5,
    bdd: bool = True,
) -> list[LtlResult]:
    """Check every ``LTLSPEC`` of an SMV model.

    Parameters
    ----------
    model : str
        NuSMV model text.
    timeout : float or None
        Time limit in seconds for the whole job (None: :data:`JOB_TIME_LIMIT`).
    reorder : bool
        Enable dynamic BDD variable reordering (sifting).
    bmc_bound : int
        When positive, each specification is first falsified by bounded model checking
        with the bounds 0, 1, ..., ``bmc_bound`` in turn; a counterexample found so has
        ``method="bmc"``. A specification it does not falsify goes to the complete BDD
        check, so ``holds=True`` always comes from a complete check.
    bmc_budget : float
        Seconds of bounded model checking per specification before giving up on it
        (checked before each bound).
    bdd : bool
        Whether a specification the bounded search does not falsify goes on to the
        complete BDD check. When False it is left undecided (``holds`` None).

    Returns
    -------
    list of LtlResult
        One per ``LTLSPEC``, in the order of the model.

    Raises
    ------
    CheckTimeout
        When the time limit is reached (the worker is killed and replaced).
    ModelCheckerError
        When NuSMV rejects the model or crashes.
    """
    if bmc_bound < 0:
        raise ValueError(f"bmc_bound must be >= 0, got {bmc_bound}")
    job = {
        "kind": "ltl",
        "model": model,
        "reorder": reorder,
        "bmc_bound": bmc_bound,
        "bmc_budget": bmc_budget,
        "bdd": bdd,
    }
    if not bdd and bmc_bound == 0:
        raise ValueError("bdd=False needs a positive bmc_bound")
    t0 = time.perf_counter()
    try:
        res = _WORKER.run(job, timeout)
    except CheckTimeout:
        raise
    except ModelCheckerError as exc:
        # NuSMV's bounded model checker aborts on some inputs its BDD checker takes; the
        # quick falsification must never cost an answer, so the job runs again without it.
        if bmc_bound == 0 or "crashed" not in str(exc):
            raise
        left = None if timeout is None else max(0.1, timeout - (time.perf_counter() - t0))
        res = _WORKER.run({**job, "bmc_bound": 0, "bdd": True}, left)
    return _ltl_results(res["payload"])


def _ltl_results(payload: Sequence[dict[str, Any]]) -> list[LtlResult]:
    """Return the results of an ``ltl`` or ``pool`` job's payload."""
    return [
        LtlResult(
            spec=r["spec"],
            holds=r["holds"],
            states=tuple(r["states"]) if r["states"] is not None else None,
            loop_start=r["loop_start"],
            seconds=r["seconds"],
            method=r.get("method", "bdd"),
            bound=r.get("bound"),
            bmc_seconds=r.get("bmc_seconds", 0.0),
        )
        for r in payload
    ]


def falsify(
    specs: Sequence[str],
    n_props: int,
    bmc_bound: int,
    bmc_budget: float = 0.5,
    timeout: float | None = DEFAULT_TIMEOUT,
) -> list[LtlResult]:
    """Falsify LTL formulas over free propositions by bounded model checking, quickly.

    The quick first stage of a validity check (what :func:`check_ltl` does with
    ``bdd=False``) for a model with no constraint: every proposition a free boolean
    variable. A resident worker keeps such a model loaded, encoded and set up for bounded
    model checking (:func:`pool_size` variables named by :func:`pool_name`), so a job only
    parses its formulas and solves; a model is built and encoded once per pool size.
    Every job starts the worker of the complete checks too, in the background, so that
    a formula left undecided finds it ready.

    Parameters
    ----------
    specs : sequence of str
        LTL formulas in NuSMV's syntax over ``pool_name(0)`` .. ``pool_name(n_props - 1)``.
    n_props : int
        How many pool variables the formulas use (the states of a counterexample report
        only those).
    bmc_bound, bmc_budget
        As :func:`check_ltl`: bounds 0 .. ``bmc_bound`` in turn, at most ``bmc_budget``
        seconds per formula.
    timeout : float or None
        Time limit of the job, seconds.

    Returns
    -------
    list of LtlResult
        One per formula, ``method="bmc"``: a counterexample (``holds`` False) or nothing
        found (``holds`` None, also when NuSMV's bounded checker crashed on the job).
    """
    if not specs:
        return []
    if bmc_bound < 0:
        raise ValueError(f"bmc_bound must be >= 0, got {bmc_bound}")
    _WORKER.start()  # the complete checks' worker boots meanwhile, if it is not running
    job = {
        "kind": "pool",
        "n_vars": pool_size(n_props),
        "keep": n_props,
        "specs": list(specs),
        "bmc_bound": bmc_bound,
        "bmc_budget": bmc_budget,
        "reorder": False,
    }
    try:
        return _ltl_results(_POOL.run(job, timeout)["payload"])
    except ModelCheckerError as exc:
        # As in check_ltl: NuSMV's bounded model checker aborts on some inputs, and the
        # quick falsification must never cost an answer: every formula is left undecided.
        if "crashed" not in str(exc):
            raise
        return [
            LtlResult(
                spec=text, holds=None, states=None, loop_start=None, seconds=0.0, method="bmc"
            )
            for text in specs
        ]


def check_ltl_race(
    model: str, tableaux: Sequence[str], timeout: float | None = DEFAULT_TIMEOUT
) -> list[LtlResult]:
    """Decide every ``LTLSPEC`` of ``model`` by two complete checks racing each other.

    NuSMV's own LTL algorithm (tableau and fair cycles, dynamic reordering) on ``model``,
    and, in a second process at the same time, the emptiness of the initial fair states
    of each model of ``tableaux`` (:func:`fair_emptiness`; one per specification, empty
    exactly when it holds). Each is fast where the other is slow (long chains of
    eventualities for the first, wide disjunctions over many robots for the second), so
    the first to settle every specification gives the answer: NuSMV's always does, with
    counterexamples; the tableaux only when every specification holds.

    Returns
    -------
    list of LtlResult
        One per specification, ``method="bdd"``. From the tableaux, ``states`` is None
        (they hold: there is no counterexample).

    Raises
    ------
    CheckTimeout, ModelCheckerError
        As :func:`check_ltl`; also when NuSMV's LTL check died while some tableau was not
        empty (a counterexample exists but none could be given).
    """
    res = _WORKER.run(
        {"kind": "race", "model": model, "tableaux": list(tableaux), "reorder": True}, timeout
    )
    payload = res["payload"]
    if payload["ltl"] is not None:
        return [
            LtlResult(
                spec=r["spec"],
                holds=r["holds"],
                states=tuple(r["states"]) if r["states"] is not None else None,
                loop_start=r["loop_start"],
                seconds=r["seconds"],
            )
            for r in payload["ltl"]
        ]
    fair = payload["fair"]
    if fair is None or not all(r["empty"] for r in fair):
        raise ModelCheckerError(
            "NuSMV's LTL check died and the tableau check found a violation it cannot show"
        )
    return [
        LtlResult(spec="", holds=True, states=None, loop_start=None, seconds=r["seconds"])
        for r in fair
    ]


def fair_emptiness(
    models: Sequence[str], timeout: float | None = DEFAULT_TIMEOUT, reorder: bool = False
) -> list[tuple[bool, float]]:
    """Decide, for each model, whether no path from an initial state is fair.

    The complete BDD-based check behind the tableau encoding of
    :mod:`hri_formal.checker.tableau`: NuSMV builds the model (in the order its variables
    are declared) and computes its fair states, the states from which some path meets
    every ``JUSTICE`` constraint infinitely often.

    Parameters
    ----------
    models : sequence of str
        NuSMV model texts, each with its ``JUSTICE`` constraints.
    timeout : float or None
        Time limit in seconds for all of them together (None: :data:`JOB_TIME_LIMIT`).
    reorder : bool
        Enable dynamic BDD variable reordering (sifting).

    Returns
    -------
    list of (bool, float)
        Per model: True when ``init & fair states`` is empty, and the seconds it took.

    Raises
    ------
    CheckTimeout, ModelCheckerError
        As :func:`check_ltl`.
    """
    if not models:
        return []
    res = _WORKER.run({"kind": "fair", "models": list(models), "reorder": reorder}, timeout)
    return [(r["empty"], r["seconds"]) for r in res["payload"]]


def bmc_lassos(result: LtlResult) -> list[tuple[tuple[dict[str, str], ...], int]]:
    """Return the lassos a bounded counterexample may stand for, earliest loop first.

    A bounded path ``s_0 .. s_k`` from bounded model checking closes a loop at ``l`` when
    ``s_l`` equals ``s_k``: the lasso is then ``s_0 .. s_(k-1)`` with its loop from ``l``.
    Several ``l`` may qualify (the SAT model does not say which one its loop condition
    used), and a path without any such ``l`` is a finite witness (every continuation
    violates the specification), which only the caller can continue in its model.

    Parameters
    ----------
    result : LtlResult
        With ``method == "bmc"``.

    Returns
    -------
    list of (states, loop_start)
        Possibly empty (a finite witness).
    """
    if result.method != "bmc" or result.states is None:
        raise ValueError("bmc_lassos needs a counterexample from bounded model checking")
    states = result.states
    last = states[-1]
    return [(states[:-1], k) for k in range(len(states) - 1) if states[k] == last]


def shortest_path_to(
    model: str,
    target: str,
    timeout: float | None = DEFAULT_TIMEOUT,
    reorder: bool = False,
    interleave: Sequence[Sequence[str]] = (),
) -> PathResult:
    """Find a shortest path of an SMV model from its initial states to a target.

    Breadth-first BDD reachability (the algorithm of NuSMV's ``check_invar`` on
    ``INVARSPEC !target``): forward images layer by layer until a layer meets the target,
    then one state per layer picked backwards through pre-images.

    Parameters
    ----------
    model : str
        NuSMV model text.
    target : str
        A simple expression of the model, usually a ``DEFINE`` name.
    timeout : float or None
        Time limit in seconds (None: :data:`JOB_TIME_LIMIT`).
    reorder : bool
        Enable dynamic BDD variable reordering.
    interleave : sequence of sequence of str
        Groups of variables whose BDD bits are interleaved (e.g. ``[("x", "y")]`` for a
        grid cell); any other variable keeps NuSMV's default place. Only the speed
        changes, never the answer.

    Returns
    -------
    PathResult

    Raises
    ------
    CheckTimeout, ModelCheckerError
        As :func:`check_ltl`.
    """
    job = {
        "kind": "reach",
        "model": model,
        "target": target,
        "reorder": reorder,
        "interleave": [list(g) for g in interleave],
    }
    res = _WORKER.run(job, timeout)
    p = res["payload"]
    return PathResult(p["found"], tuple(p["states"]), res["seconds"], p["layers"], p["phases"])


Cell2 = tuple[int, int]


@dataclass(frozen=True)
class GridQuery:
    """A timed shortest-path question on a bare grid model, as data (see :func:`grid_path`).

    Attributes
    ----------
    bounds : (int, int, int, int)
        ``x_min, x_max, y_min, y_max`` of the model's grid.
    start : (int, int)
        The robot's cell at step 0.
    start_ok : bool
        Whether the start satisfies the specification's initial condition (else no path).
    forbidden : tuple of cells
        Cells of the grid the robot must never be in (obstacles, cells outside its
        transition system, cells its invariants exclude).
    final : tuple of cells
        Cells where the path may end and stay.
    taken : tuple of (cell, int)
        ``(c, k)``: another robot is in ``c`` at step ``k``.
    parked : tuple of (cell, int)
        ``(c, k)``: another robot is in ``c`` from step ``k`` on, for ever.
    last : tuple of (cell, int)
        ``(c, k)`` for the cells of ``taken`` not parked: the last step another robot is
        in ``c`` (the path may end in ``c`` only after it).
    moves : tuple of (cell, cell, int)
        ``(a, b, k)``: the robot may not move from ``a`` to ``b`` between steps ``k`` and
        ``k + 1`` (a swap).
    horizon : int
        The first step from which only parked cells are taken (at least 1).
    """

    bounds: tuple[int, int, int, int]
    start: Cell2
    start_ok: bool = True
    forbidden: tuple[Cell2, ...] = ()
    final: tuple[Cell2, ...] = ()
    taken: tuple[tuple[Cell2, int], ...] = ()
    parked: tuple[tuple[Cell2, int], ...] = ()
    last: tuple[tuple[Cell2, int], ...] = ()
    moves: tuple[tuple[Cell2, Cell2, int], ...] = ()
    horizon: int = 1

    def job(self, model: str) -> dict[str, Any]:
        """Return the job of this query on ``model`` (plain data for the worker)."""
        return {
            "kind": "grid",
            "model": model,
            "key": model,
            "bounds": list(self.bounds),
            "reorder": False,
            "query": {
                "start": self.start,
                "start_ok": self.start_ok,
                "forbidden": self.forbidden,
                "final": self.final,
                "taken": self.taken,
                "parked": self.parked,
                "last": self.last,
                "moves": self.moves,
                "horizon": max(1, int(self.horizon)),
            },
        }


def _path_result(res: dict[str, Any]) -> PathResult:
    p = res["payload"]
    return PathResult(p["found"], tuple(p["states"]), res["seconds"], p["layers"], p["phases"])


def grid_path(
    model: str, query: GridQuery, timeout: float | None = DEFAULT_TIMEOUT, worker: int = 0
) -> PathResult:
    """Find the earliest path of a bare grid model under constraints given as data.

    The model (from :func:`hri_formal.checker.smv.grid_model`: the grid's ``x``, ``y``
    and its moves, nothing else) stays loaded in a resident worker process, with a BDD
    for every cell, across calls with the same model; each call sends only the start,
    the forbidden and final cells and the other robots' reservations, which the job turns
    into BDDs and searches breadth first with NuSMV's image and pre-image operators. The
    answer is the one the timed shortest encoding (``shortest.smv.j2`` with reservations)
    gives for the same question: a path that reaches a final cell at the earliest step,
    keeping out of the taken cells and the forbidden moves, and ending in a cell no other
    robot enters later.

    Parameters
    ----------
    model : str
        The bare grid model text.
    query : GridQuery
    timeout : float or None
        Time limit in seconds (None: :data:`JOB_TIME_LIMIT`).
    worker : int
        Which resident worker (0, 1, ...) runs the job.

    Returns
    -------
    PathResult
        ``phases["read"]`` is 0: the model was loaded before (the loading counts in
        :func:`job_cpu_seconds`).

    Raises
    ------
    CheckTimeout, ModelCheckerError
        As :func:`check_ltl`.
    """
    return _path_result(_resident(worker).run(query.job(model), timeout))


def grid_paths(
    model: str,
    queries: Sequence[GridQuery],
    timeout: float | None = DEFAULT_TIMEOUT,
    workers: int | None = None,
) -> list[PathResult]:
    """Answer several :func:`grid_path` queries at once, in parallel resident workers.

    Parameters
    ----------
    model : str
    queries : sequence of GridQuery
    timeout : float or None
        Time limit of each query, seconds.
    workers : int, optional
        Worker processes to use (default ``os.cpu_count()``); each keeps the model loaded.

    Returns
    -------
    list of PathResult
        In the order of ``queries``.
    """
    n = max(1, min(len(queries), workers or os.cpu_count() or 1))
    if n == 1 or len(queries) < 2:
        return [grid_path(model, q, timeout) for q in queries]
    from concurrent.futures import ThreadPoolExecutor

    for i in range(n):
        _resident(i).start()  # from this thread, so the worker dies with the caller
    with ThreadPoolExecutor(n) as pool:
        futures = [pool.submit(grid_path, model, q, timeout, i % n) for i, q in enumerate(queries)]
        return [f.result() for f in futures]


@dataclass(frozen=True)
class LassoResult:
    """The cheapest lasso of a product model (see :func:`cheapest_lasso`).

    Attributes
    ----------
    found : bool
        False when no lasso's loop meets the accepting states.
    states : tuple of dict
        The lasso's states (variable name to value text), prefix then loop, without the
        repeated closing state.
    loop_start : int
        Index in ``states`` where the loop begins (the number of prefix moves).
    loop_moves : int
        Moves of the loop (including the one back to ``states[loop_start]``).
    cost : int
        ``b * prefix moves + a * loop moves`` in the units of the call.
    candidates : int
        Accepting states the search tried as the loop's accepting state.
    seconds : float
        Time spent in NuSMV (model building and search).
    """

    found: bool
    states: tuple[dict[str, str], ...]
    loop_start: int
    loop_moves: int
    cost: int
    candidates: int
    seconds: float


def cheapest_lasso(
    model: str,
    accepting: str,
    loop_cost: int = 1,
    prefix_cost: int = 1,
    timeout: float | None = DEFAULT_TIMEOUT,
    reorder: bool = False,
) -> LassoResult:
    """Find the lasso of least cost of an SMV model whose loop meets ``accepting``.

    Breadth-first BDD search: the layers of the distance from the initial states, then
    for each accepting state ``p`` in the order of that distance, the layers of the
    distance to and from ``p``. A lasso init -> e -> p -> e (the loop entered at any state
    ``e``, possibly ``p`` itself) costs ``prefix_cost * d(init, e) + loop_cost * (d(e, p)
    + d(p, e))``; the least over ``e`` and ``p`` is the least over all lassos whose loop
    passes through an accepting state. The search stops once no later accepting state
    can give a cheaper lasso (its distance bounds the cost from below).

    Parameters
    ----------
    model : str
        NuSMV model text.
    accepting : str
        A simple expression of the model, usually a ``DEFINE`` name.
    loop_cost, prefix_cost : int
        Positive cost of a loop move and of a prefix move.
    timeout : float or None
        Time limit in seconds.
    reorder : bool
        Enable dynamic BDD variable reordering.

    Returns
    -------
    LassoResult

    Raises
    ------
    ValueError
        When a cost is not a positive integer.
    CheckTimeout, ModelCheckerError
        As :func:`check_ltl`.
    """
    if loop_cost < 1 or prefix_cost < 1:
        raise ValueError(f"move costs must be positive integers, got {loop_cost}, {prefix_cost}")
    job = {
        "kind": "lasso",
        "model": model,
        "target": accepting,
        "a": int(loop_cost),
        "b": int(prefix_cost),
        "reorder": reorder,
    }
    res = _WORKER.run(job, timeout)
    p = res["payload"]
    if not p["found"]:
        return LassoResult(False, (), 0, 0, 0, p["candidates"], res["seconds"])
    return LassoResult(
        True,
        tuple(p["states"]),
        p["loop_start"],
        p["loop_moves"],
        p["cost"],
        p["candidates"],
        res["seconds"],
    )

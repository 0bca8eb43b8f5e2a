import threading
import time

import pytest

from hri_formal.checker import nusmv
from hri_formal.errors import CheckTimeout, ModelCheckerError

SMALL = """MODULE main
VAR a : boolean;
LTLSPEC G a
"""

# Many free booleans and a hard LTL formula without reordering: slow enough to time out.
SLOW = "MODULE main\nVAR\n" + "".join(f"  p{i} : boolean;\n" for i in range(40)) + (
    "LTLSPEC " + " & ".join(f"(G F p{i} -> F G p{(i * 7 + 3) % 40})" for i in range(40)) + "\n"
)


def test_small_check_and_counterexample():
    (res,) = nusmv.check_ltl(SMALL)
    assert res.holds is False
    assert res.states and any(s["a"] == "FALSE" for s in res.states)


def test_timeout_is_an_error_and_the_worker_recovers():
    t0 = time.perf_counter()
    with pytest.raises(CheckTimeout, match="did not finish within 0.5 s"):
        nusmv.check_ltl(SLOW, timeout=0.5, reorder=False)
    assert time.perf_counter() - t0 < 10
    (res,) = nusmv.check_ltl(SMALL)
    assert res.holds is False


def test_rejected_model_says_why():
    with pytest.raises(ModelCheckerError, match="undefined identifier 'b'"):
        nusmv.check_ltl("MODULE main\nVAR a : boolean;\nLTLSPEC G b\n")
    with pytest.raises(ModelCheckerError):
        nusmv.check_ltl("MODULE main\nVAR a : boolean\nLTLSPEC G a\n")  # missing ';'
    assert nusmv.check_ltl(SMALL)[0].holds is False


def test_crash_is_an_error_not_a_dead_interpreter():
    nusmv.check_ltl(SMALL)  # make sure the worker runs
    proc = nusmv._WORKER._proc

    def kill_soon():
        time.sleep(0.3)
        proc.kill()

    threading.Thread(target=kill_soon).start()
    with pytest.raises(ModelCheckerError, match=r"NuSMV crashed \(signal 9\)"):
        nusmv.check_ltl(SLOW, timeout=30, reorder=False)
    assert nusmv.check_ltl(SMALL)[0].holds is False


def test_unreachable_target():
    model = "MODULE main\nVAR x : 0..3;\nASSIGN init(x) := 0; next(x) := x;\nDEFINE t := x = 2;\n"
    res = nusmv.shortest_path_to(model, "t")
    assert res.found is False and res.states == ()

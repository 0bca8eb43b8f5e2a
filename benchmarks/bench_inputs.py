"""How fast bad and large inputs are handled: the parser, the YAML limits, the writers.

Prints one line per measurement::

    .venv/bin/python benchmarks/bench_inputs.py

- LTL parsing: a conjunction of 100,000 propositions, 100 nested X (the depth limit) and
  1,000,000 nested ! (refused at the limit, after reading the whole text);
- YAML: a billion-laughs document (refused before anything is built), a scenario of
  2000 x 2000 cells with 400,000 obstacle cells (loaded and validated), the same with a key
  repeated at its end (refused);
- writing: the atomic writer on 200 small files and one of 20 MB.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from hri_formal.core.files import staged_folder, write_text_atomic
from hri_formal.errors import ScenarioError, SpecSyntaxError
from hri_formal.ltl import parse
from hri_formal.scenario import load_scenario


def timed(label: str, fn) -> None:  # noqa: ANN001 - a thunk
    t0 = time.perf_counter()
    try:
        fn()
        outcome = "ok"
    except (ScenarioError, SpecSyntaxError) as exc:
        outcome = f"refused ({len(str(exc))}-character message)"
    print(f"{label:<58} {time.perf_counter() - t0:8.3f} s  {outcome}")


def main() -> None:
    timed("parse: 100,000-way conjunction", lambda: parse(" & ".join(["a"] * 100_000)))
    timed("parse: 100 nested X", lambda: parse("X " * 100 + "a"))
    timed("parse: 1,000,000 nested !", lambda: parse("!" * 1_000_000 + "a"))
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
            f"{c}: &{c} [{', '.join([f'*{p}'] * 10)}]\n"
            for p, c in zip("abcdefgh", "bcdefghi", strict=True)
        )
        (d / "bomb.yaml").write_text(bomb + "name: *i\n")
        timed("yaml: billion laughs (10^9 nodes expanded)", lambda: load_scenario(d / "bomb.yaml"))
        cells = ", ".join(f"[{x}, {y}]" for y in range(0, 2000, 5) for x in range(0, 2000, 2))
        big = (
            "name: big\nworkspace:\n  cols: 2000\n  rows: 2000\n"
            f"  obstacles: [{cells}]\nrobots: [{{id: r1, start: [1, 1]}}]\n"
        )
        (d / "big.yaml").write_text(big)
        size = (d / "big.yaml").stat().st_size / 1e6
        timed(f"yaml: 2000 x 2000, 400,000 obstacles ({size:.1f} MB)",
              lambda: load_scenario(d / "big.yaml"))
        (d / "dup.yaml").write_text(big + "name: again\n")
        timed("yaml: the same with a repeated key", lambda: load_scenario(d / "dup.yaml"))

        def many() -> None:
            with staged_folder(d / "out") as stage:
                for i in range(200):
                    write_text_atomic(stage / f"r{i}.smv", "MODULE main\n" * 50)

        timed("write: 200 small files, staged and moved together", many)
        timed("write: one 20 MB file, atomically",
              lambda: write_text_atomic(d / "big.txt", "x" * 20_000_000))


if __name__ == "__main__":
    main()

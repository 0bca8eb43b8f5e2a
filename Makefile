# The few commands people need. Each sets up what it needs first (tools/setup.sh is idempotent).
VENV := .venv
HRI := $(VENV)/bin/hri
PY := $(VENV)/bin/python

.PHONY: setup demo test lint bench clean

setup:
	bash tools/setup.sh

demo: setup
	$(HRI) plan scenarios/isr.yaml --out out/isr
	$(HRI) plan scenarios/fig43.yaml --out out/fig43
	$(HRI) plan scenarios/fig44.yaml --out out/fig44
	$(HRI) verify scenarios/fig43.yaml --out out/fig43
	$(HRI) run scenarios/isr.yaml --out out/isr-run
	$(HRI) run scenarios/patrol.yaml --out out/patrol-run
	$(HRI) run scenarios/sequence.yaml --out out/sequence-run

test: setup
	$(PY) -m pytest -q -n 2

lint: setup
	$(VENV)/bin/ruff check hri_formal tests benchmarks
	$(VENV)/bin/mypy hri_formal

bench: setup
	$(PY) benchmarks/bench_planning.py
	$(PY) benchmarks/bench_contracts.py
	$(PY) benchmarks/bench_mapf.py
	$(PY) benchmarks/bench_scaling.py
	$(PY) benchmarks/bench_inputs.py
	$(PY) benchmarks/bench_console.py
	$(PY) benchmarks/bench_cli.py
	$(PY) benchmarks/bench_ltl.py

clean:
	rm -rf out .pytest_cache .mypy_cache .ruff_cache .hypothesis

# The README's two commands: `make demo` (set up + main job) and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
export CAPYTAINE_CACHE_DIR ?= $(CURDIR)/.cache/capytaine
export MPLBACKEND ?= Agg

.PHONY: setup demo test test-slow lint bench bench-sim bench-env bench-calibration bench-distributed bench-mpc database

$(VENV)/.installed: pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e ".[dev,distributed]"
	touch $@

setup: $(VENV)/.installed

# Main job on the shipped default data: RAO report and the study's comparisons, then PID, LQR, MPC, the
# privileged oracle and the shipped policy on the standard scenario set, and their leaderboard.
demo: setup
	$(VENV)/bin/auh report --db data/hydro/default.nc --out results/report
	$(VENV)/bin/auh evaluate --policy pid --out results/eval/pid.json
	$(VENV)/bin/auh evaluate --policy lqr --out results/eval/lqr.json
	$(VENV)/bin/auh evaluate --policy mpc --out results/eval/mpc.json
	$(VENV)/bin/auh evaluate --policy oracle --out results/eval/oracle.json
	$(VENV)/bin/auh evaluate --policy models/ppo_recovery --out results/eval/ppo.json
	$(VENV)/bin/auh leaderboard results/eval/pid.json results/eval/lqr.json results/eval/mpc.json \
		results/eval/ppo.json results/eval/oracle.json --out results/leaderboard
	$(VENV)/bin/auh calibrate --case configs/calibration/flume_table4.yaml --data data/measured/table4_roll.csv --out results/calibration/table4

# Rebuild the shipped database from its committed config (24-30 min on 2 cores, by the speed of the hour).
database: setup
	$(VENV)/bin/auh hydro build --config configs/hydro/default.yaml --out data/hydro/default.nc

lint: setup
	$(VENV)/bin/ruff check auh_runner hydro auh_gym agents tests bench
	$(VENV)/bin/mypy

test: setup lint
	$(PY) -m pytest -q

test-slow: setup
	$(PY) -m pytest -q -m slow

bench: bench-sim bench-env bench-calibration bench-distributed bench-mpc
	$(PY) bench/bench_database_build.py

bench-sim: setup
	$(PY) bench/bench_sim.py

# The synthetic calibration study: every effect hidden at two sizes and two noise levels, in time series of the
# time-domain flume model and beside the flume's walls (about 3 min).
bench-calibration: setup
	$(PY) bench/bench_calibration.py

# Local processes against a private 2-CPU Ray instance: a small sweep, a small BEM build, an evaluation (2 min).
bench-distributed: setup
	$(PY) bench/bench_distributed.py

# Env steps per second: one env, the vector env at 1, 64, 1024 envs, Pendulum-v1 as a yardstick.
bench-env: setup
	$(PY) bench/bench_env.py

# The controllers' time per step: the MPC and the oracle against the LQR, on recorded beam-sea observations (20 s).
bench-mpc: setup
	$(PY) bench/bench_mpc.py

# One venv, made on first use. Every target installs what it needs itself.
PY      ?= python3.11
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: install test lint typecheck pytest demo bench soak clean docs

$(BIN)/python:
	$(PY) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[test,dev,bench]'
	touch $(STAMP)

install: $(STAMP)

lint: install
	$(BIN)/ruff check src tests benchmarks

typecheck: install
	$(BIN)/mypy

pytest: install
	$(BIN)/pytest -m "not slow"

test: lint typecheck pytest

demo: install
	$(BIN)/episodic-air demo --out runs/demo

bench: install
	$(BIN)/python -m benchmarks.run

soak: install
	$(BIN)/pytest -m slow
	$(BIN)/python -m benchmarks.soak

clean: clean-numba
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache

# numba's on-disk cache is keyed on each function's own file only: after editing a module that
# jitted code in another file calls (e.g. episodic/vmath.py, called by episodic/kernels.py), drop it.
.PHONY: clean-numba
clean-numba:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

# The Ray runner on a private local 2-CPU Ray (installs the optional extra .[ray]).
.PHONY: test-ray
test-ray: install
	$(BIN)/pip install -q -e '.[ray]'
	EPISODIC_AIR_TEST_RAY=1 $(BIN)/pytest tests/experiments/test_ray.py

# Every committed figure of the README and the reports, regenerated (about an hour and a quarter on 2 cores). Each line
# is the named command of one artifact under docs/; the README's tables are then re-rendered from them.
EVAL_VARIANTS := --variant air-uniform-start=configs/relocalise_uniform_start.toml \
                 --variant air-surprised=configs/relocalise_when_surprised.toml
ROBUST_VARIANTS := --variant air-robust=configs/default_robust.toml --variant salient-robust=configs/salient_robust.toml
TIMED_VARIANTS := --variant air-timed=configs/default_timed.toml \
                  --variant air-timed-lognormal=configs/default_timed_lognormal.toml
EVENT_VARIANTS := $(TIMED_VARIANTS) --variant salient=salient \
                  --variant salient-t3=configs/salient_events_t3.toml --variant salient-timed=configs/salient_timed.toml \
                  --variant salient-timed-lognormal=configs/salient_timed_lognormal.toml \
                  --variant salient-anticipating=configs/salient_anticipating.toml \
                  --variant salient-clocked=configs/salient_clocked.toml \
                  --variant salient-clocked-hb60=configs/salient_clocked_hb60.toml \
                  --variant salient-predictive=configs/salient_predictive.toml \
                  --variant salient-timed-hb10=configs/salient_timed_hb10.toml \
                  --variant air-timed-robust-hb10=configs/default_timed_robust_hb10.toml $(ROBUST_VARIANTS) \
                  --variant salient-robust-gaussian=configs/salient_robust_gaussian.toml
LOCALISATION_VARIANTS := --variant air-timed=configs/default_timed.toml --variant salient=salient \
                         --variant salient-timed=configs/salient_timed.toml \
                         --variant air-timed-robust-hb10=configs/default_timed_robust_hb10.toml $(ROBUST_VARIANTS)
LOGS := src/episodic_air/data/logs
docs: install
	$(BIN)/episodic-air demo --out runs/demo
	cp runs/demo/summary.json docs/demo_summary.json
	cp runs/demo/trajectory.png docs/trajectory.png
	cp runs/demo/belief.png docs/belief.png
	rm -f runs/errands.sqlite runs/errands.sqlite.routes.json docs/errands/summary.json
	-$(BIN)/episodic-air errands --memory runs/errands.sqlite --map office --plan 8,2,9,5,8 --out docs/errands
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 3000 --faults --errands $(EVAL_VARIANTS) --out docs
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 3000 --controllers air,air-paper,pfoe,bc-knn,replay,switching \
	    --conditions nominal --speeds --out docs/speeds
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 3000 --controllers air --conditions nominal,perturbed,kidnapped \
	    $(EVENT_VARIANTS) --out docs/events
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 4000 --controllers air --conditions nominal,perturbed,kidnapped \
	    --variant salient-timed=configs/salient_timed.toml --variant air-timed-robust-hb10=configs/default_timed_robust_hb10.toml \
	    $(ROBUST_VARIANTS) --out docs/events/seeds4000
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 3000 --controllers air --conditions nominal --faults --errands \
	    $(TIMED_VARIANTS) --variant air-robust=configs/default_robust.toml --out docs/events/timed
	$(BIN)/python -m episodic_air.experiments.localisation --trials 20 --first-seed 3000 $(LOCALISATION_VARIANTS) \
	    --out docs/events/localisation.json
	$(BIN)/python -m episodic_air.experiments.growing_memory --repeats 16 --drives 30 $(TIMED_VARIANTS) \
	    --variant salient-timed=configs/salient_timed.toml --variant salient-predictive=configs/salient_predictive.toml \
	    --variant air-timed-robust-hb10=configs/default_timed_robust_hb10.toml $(ROBUST_VARIANTS) \
	    --out docs/events/growing_memory.json
	$(BIN)/python -m episodic_air.experiments.growing_memory --repeats 16 --drives 30 --seed 1 \
	    --variant air-timed=configs/default_timed.toml --variant air-reached-only=configs/reached_only.toml \
	    --variant air-timed-reached-only=configs/default_timed_reached_only.toml --out docs/events/growing_memory_seed1.json
	$(BIN)/python -m episodic_air.experiments.ablation --trials 20 --first-seed 1000 --out docs/ablation
	$(BIN)/python -m episodic_air.experiments.goal_identity --trials 20 --first-seed 5000 --paper --control \
	    --out docs/goal_identity.json
	$(BIN)/python -m episodic_air.experiments.relocalisation --trials 20 --first-seed 100 --out docs/relocalisation.json
	$(BIN)/python -m episodic_air.experiments.planner_check --out docs/planner.json
	$(BIN)/python -m benchmarks.event_detectors
	rm -f runs/tiny.sqlite runs/tiny.sqlite.routes.json
	$(BIN)/episodic-air import --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed1.csv --topics $(LOGS)/tiny.toml
	$(BIN)/episodic-air import --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed2.csv --topics $(LOGS)/tiny.toml
	$(BIN)/episodic-air replay --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed3.csv --topics $(LOGS)/tiny.toml \
	    --peers pfoe,bc-knn,bc-mlp --train $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv --out docs/replay
	$(BIN)/episodic-air reproduce all --out docs/results
	$(BIN)/python -m episodic_air.readme_tables

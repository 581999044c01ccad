# One venv, made on first use. Every target installs what it needs itself.
PY      ?= python3.11
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: install test lint typecheck pytest demo bench soak clean docs site

$(BIN)/python:
	$(PY) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

# The exact versions come from constraints.txt (pyproject.toml holds the ranges a library user gets).
$(STAMP): pyproject.toml constraints.txt | $(BIN)/python
	$(BIN)/pip install -q -c constraints.txt -e '.[test,dev,bench]'
	touch $(STAMP)

install: $(STAMP)

DOCS_STAMP := $(VENV)/.installed-docs
$(DOCS_STAMP): pyproject.toml constraints.txt $(STAMP)
	$(BIN)/pip install -q -c constraints.txt -e '.[docs]'
	touch $(DOCS_STAMP)

# The documentation site (mkdocs.yml, pages under docs/), warnings as errors, into site/.
site: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

lint: install
	$(BIN)/ruff check src tests benchmarks

typecheck: install
	$(BIN)/mypy

pytest: install
	$(BIN)/pytest -m "not slow" -n 2

test: lint typecheck pytest

demo: install
	$(BIN)/episodic-air demo --seed 0 --out runs/demo

bench: install
	$(BIN)/python -m benchmarks.run

soak: install
	$(BIN)/pytest -m slow
	$(BIN)/python -m benchmarks.soak

clean: clean-numba
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache

# numba's on-disk cache is keyed on each function's own file only: after editing a module that
# jitted code in another file calls (e.g. episodic/vmath.py or episodic/intrinsics.py, called by
# episodic/kernels.py), drop it.
.PHONY: clean-numba
clean-numba:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

# The Ray runner on a private local 2-CPU Ray (installs the optional extra .[ray]).
.PHONY: test-ray
test-ray: install
	$(BIN)/pip install -q -c constraints.txt -e '.[ray]'
	EPISODIC_AIR_TEST_RAY=1 $(BIN)/pytest tests/experiments/test_ray.py

# Every committed figure of the README and the site, regenerated. Each line is the named command of one
# artifact under docs/ (docs/index.md lists them all); the tables of the README and of every page are then
# re-rendered from them. The JSONs that docs/experimental.md cites were written by the make docs of an
# earlier round (the departures measured there are retired).
LOGS := src/episodic_air/data/logs
# the salient preset as it was before matching.kappa_m = 1, written out, for replay's --config
SALIENT := configs/tuning/salient_open_expect_t3.toml
REPLAY_PEERS := pfoe,pfoe-1pct,pfoe-advance,pfoe-mode,pfoe-replay,bc-gbt,bc-history,bc-knn-memoryless,bc-mlp-1s
docs: install
	$(BIN)/episodic-air demo --seed 0 --out runs/demo
	cp runs/demo/summary.json docs/demo_summary.json
	cp runs/demo/trajectory.png docs/trajectory.png
	cp runs/demo/belief.png docs/belief.png
	$(BIN)/episodic-air map office --json > docs/map_office.json
	$(BIN)/episodic-air map office --out docs/map_office.png
	rm -f runs/errands.sqlite runs/errands.sqlite.routes.json docs/errands/summary.json
	-$(BIN)/episodic-air errands --memory runs/errands.sqlite --map office --plan 8,2,9,5,8 --seed 0 --out docs/errands
	$(BIN)/episodic-air evaluate --trials 50 --first-seed 12000 --controllers air,switching \
	    --conditions nominal,perturbed,kidnapped --faults --errands --out docs
	$(BIN)/episodic-air evaluate --trials 50 --first-seed 12000 --controllers pfoe \
	    --conditions nominal,perturbed,kidnapped --errands --out docs/peers/closed_loop
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 12000 --controllers bc-gbt,bc-history,wander \
	    --conditions nominal,perturbed,kidnapped --errands --out docs/peers/cloning
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 12000 --controllers air,switching,pfoe,bc-history,bc-gbt,wander \
	    --conditions errands-speed --out docs/errands_speed
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 12000 --controllers pfoe,bc-history,bc-gbt,wander \
	    --conditions fault-dead_sonar,fault-dropout_bursts,fault-stuck_bumper --out docs/peers/faults
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 12000 --controllers pfoe-1pct,pfoe-advance,pfoe-mode,pfoe-replay \
	    --conditions nominal,perturbed,kidnapped --errands --out docs/peers/pfoe_variants
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 12000 --controllers pfoe-1pct \
	    --conditions errands-speed,fault-dead_sonar,fault-dropout_bursts,fault-stuck_bumper \
	    --out docs/peers/pfoe_1pct
	$(BIN)/episodic-air evaluate --trials 8 --first-seed 12000 --controllers air,switching \
	    --map two_halls --from 1 --to 2 --conditions nominal --errands --errands-plan 1,5,3,6,4,2 --out docs/two_halls
	$(BIN)/episodic-air evaluate --trials 8 --first-seed 12000 --controllers pfoe,pfoe-1pct,bc-history,bc-gbt,wander \
	    --map two_halls --from 1 --to 2 --conditions "" --errands --errands-plan 1,5,3,6,4,2 \
	    --out docs/two_halls/peers
	$(BIN)/episodic-air evaluate --trials 4 --first-seed 8000 --controllers air --variant air-eq20=configs/default_eq20.toml \
	    --variant salient=salient --conditions nominal,kidnapped --errands --workers 1 --out docs/selection
	$(BIN)/episodic-air evaluate --trials 50 --first-seed 12000 --controllers air --variant salient=salient \
	    --conditions nominal,perturbed,kidnapped --faults --errands --out docs/salient
	$(BIN)/episodic-air evaluate --trials 20 --first-seed 3000 --controllers air,bc-history,replay,switching,wander \
	    --conditions "" --speeds --out docs/speeds
	$(BIN)/python -m episodic_air.experiments.ablation --trials 20 --first-seed 1000 --out docs/ablation
	$(BIN)/python -m episodic_air.experiments.goal_identity --trials 20 --first-seed 5000 --paper --control \
	    --out docs/goal_identity.json
	$(BIN)/python -m episodic_air.experiments.planner_check --out docs/planner.json
	$(BIN)/python -m episodic_air.experiments.manoeuvres --trials 20 --seed 0 --out docs/manoeuvres.json
	$(BIN)/python -m episodic_air.experiments.operator_check --buildings 200 --first-building 10000 --pairs 2 --workers 2 \
	    --out docs/buildings/operator.json
	$(BIN)/episodic-air evaluate --buildings 200 --first-building 10000 --controllers air,switching,pfoe-1pct \
	    --conditions nominal,perturbed,kidnapped --errands --out docs/buildings
	$(BIN)/episodic-air evaluate --buildings 40 --first-building 10000 --controllers wander \
	    --conditions nominal,perturbed,kidnapped --errands --out docs/buildings/wander
	$(BIN)/python -m episodic_air.experiments.manoeuvres --buildings 100 --first-building 10000 --trials 2 --workers 2 \
	    --seed 0 --out docs/buildings/manoeuvres.json
	$(BIN)/python -m episodic_air.experiments.junction_box --trials 20 --first-seed 100 --outlier 0,0.05,0.18 \
	    --out docs/tuning/outlier.json
	$(BIN)/python -m episodic_air.experiments.junction_box --trials 20 --first-seed 100 --near 11.8,-0.6 \
	    --conditions perturbed --outlier 0,0.18 --out docs/tuning/box_opposite_doors.json
	rm -f runs/tiny.sqlite runs/tiny.sqlite.routes.json
	$(BIN)/episodic-air import --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed1.csv --topics $(LOGS)/tiny.toml
	$(BIN)/episodic-air import --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed2.csv --topics $(LOGS)/tiny.toml
	$(BIN)/episodic-air replay --memory runs/tiny.sqlite --csv $(LOGS)/tiny_demo_seed3.csv --topics $(LOGS)/tiny.toml \
	    --peers $(REPLAY_PEERS) --train $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv --out docs/replay
	$(BIN)/python -m episodic_air.peers.tuning --first-seed 9000 --trials 2 --out docs/peers/tuning.json
	rm -f runs/wall_following.sqlite
	$(BIN)/episodic-air import --memory runs/wall_following.sqlite --csv $(LOGS)/wall_following_laps1-3.csv \
	    --topics $(LOGS)/wall_following.toml
	$(BIN)/episodic-air replay --memory runs/wall_following.sqlite --csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --peers $(REPLAY_PEERS) --train $(LOGS)/wall_following_laps1-3.csv \
	    --out docs/replay/wall_following
	$(BIN)/episodic-air replay --memory runs/wall_following.sqlite --csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --config configs/9_done_weight.toml --out docs/replay/wall_following_gaussian
	$(BIN)/episodic-air replay --folds $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv $(LOGS)/tiny_demo_seed3.csv \
	    --topics $(LOGS)/tiny.toml --peers pfoe,bc-gbt --out docs/replay/folds/tiny
	$(BIN)/episodic-air replay --folds $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv $(LOGS)/tiny_demo_seed3.csv \
	    --topics $(LOGS)/tiny.toml --peers pfoe,bc-gbt --out docs/replay/folds/tiny_anticipate --anticipate
	$(BIN)/episodic-air replay --folds $(LOGS)/wall_following_laps1-3.csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --peers pfoe,bc-gbt --out docs/replay/folds/wall_following
	$(BIN)/episodic-air replay --folds $(LOGS)/wall_following_laps1-3.csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --out docs/replay/folds/wall_following_anticipate --anticipate
	$(BIN)/episodic-air replay --folds $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv $(LOGS)/tiny_demo_seed3.csv \
	    --topics $(LOGS)/tiny.toml --config $(SALIENT) --peers '' --out docs/replay/folds/tiny_salient
	$(BIN)/episodic-air replay --folds $(LOGS)/tiny_demo_seed1.csv $(LOGS)/tiny_demo_seed2.csv $(LOGS)/tiny_demo_seed3.csv \
	    --topics $(LOGS)/tiny.toml --config $(SALIENT) --peers '' --out docs/replay/folds/tiny_salient_anticipate --anticipate
	$(BIN)/episodic-air replay --folds $(LOGS)/wall_following_laps1-3.csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --config $(SALIENT) --peers '' --out docs/replay/folds/wall_following_salient
	$(BIN)/episodic-air replay --folds $(LOGS)/wall_following_laps1-3.csv $(LOGS)/wall_following_lap4.csv \
	    --topics $(LOGS)/wall_following.toml --config $(SALIENT) --peers '' \
	    --out docs/replay/folds/wall_following_salient_anticipate --anticipate
	$(BIN)/episodic-air reproduce all --out docs/results
	$(BIN)/python -m episodic_air.building_summary --out docs/buildings.json
	$(BIN)/python -m episodic_air.readme_tables
	for page in $$(grep -rl --include='*.md' '<!-- table: ' docs); do $(BIN)/python -m episodic_air.readme_tables --readme $$page; done

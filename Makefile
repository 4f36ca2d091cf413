# Quick start: `make run` then `make test`. Both create .venv on first use.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test test-slow bench lint clean bytecode figures variants

# setuptools boxes a UserWarning around every editable install of a flat layout ("folders named like the
# package may take precedence"); the repository is that folder, so the box tells a user nothing.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	PYTHONWARNINGS=ignore::UserWarning $(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

# An editable install leaves the package as source, and with PYTHONDONTWRITEBYTECODE set nothing caches
# the compiled modules: every start would compile them again (about 30 ms of a small net's check).
# pip compiles the packages it installs; this does the same for ours (files already fresh are skipped).
bytecode: $(STAMP)
	$(BIN)/python -m compileall -q petrigrasp simulator

run: bytecode
	$(BIN)/python -m petrigrasp.cli.main_job

# The README's figures: Fig. 3 and Fig. 5 of one run and the robustness map of the sweep in docs/scenarios.md
# (208 runs, a few minutes on 2 cores).
figures: bytecode
	mkdir -p docs/img out
	$(BIN)/petrigrasp simulate scenarios/scenario-5.yaml --plot docs/img/fig3-scenario-5.png \
		--plot-scene docs/img/fig5-scenario-5.png > /dev/null
	$(BIN)/petrigrasp sweep scenarios/scenario-1.yaml --vary object.x_cm=-0.6:0.6:13 \
		--vary object.radius_cm=1.0:2.4:8 --coordination both --quiet \
		--csv out/sweep-scenario-1.csv --plot docs/img/sweep-scenario-1.png

# The shipped coordination variants beside the paper's net (nets/README.md): the six scenarios of Table II
# and the 13 x 8 grid of scenario 1 (520 runs), each with its summary; docs/scenarios.md quotes them.
VARIANTS := --variant paper=nets/grasp.pn --variant no_release_wait=nets/variants/no_release_wait.pn \
	--variant majority_timeout=nets/variants/majority_timeout.pn \
	--variant leader_follower=nets/variants/leader_follower.pn
SIX := $(foreach n,1 2 3 4 5 6,scenarios/scenario-$(n).yaml)

variants: bytecode
	mkdir -p out
	$(BIN)/petrigrasp compare $(SIX) $(VARIANTS) --format markdown --summary out/variants-six-summary.md \
		> out/variants-six.md
	$(BIN)/petrigrasp sweep scenarios/scenario-1.yaml --vary object.x_cm=-0.6:0.6:13 \
		--vary object.radius_cm=1.0:2.4:8 $(VARIANTS) --plot-diff paper,leader_follower --quiet \
		--csv out/variants-grid.csv --plot out/variants-grid.png --summary out/variants-grid-summary.md
	@echo "wrote out/variants-six.md, out/variants-six-summary.md, out/variants-grid.csv, .png and -summary.md"

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports --no-cache
	$(BIN)/python -m pytest -q

# The slow-marked tests (the hostile-input suite's long cases, the contest's formula files whole):
# out of the default run, in CI's.
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

bench: bytecode
	$(BIN)/python benchmarks/statespace.py
	$(BIN)/python benchmarks/simulate.py
	$(BIN)/python benchmarks/queries.py
	$(BIN)/python benchmarks/throughput.py
	$(BIN)/python benchmarks/variants.py
	$(BIN)/python benchmarks/fuzz.py

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports --no-cache

clean:
	rm -rf $(VENV) build *.egg-info

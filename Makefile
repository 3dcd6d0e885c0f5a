# sphref: every target creates .venv and installs the project into it when missing.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: test verify verify-quick bench baseline regression run clean-venv

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

RUN_DIR  ?= runs/dam_break-$(shell date +%Y%m%d-%H%M%S)
RUN_ARGS ?= --set dx=0.00584
run: $(STAMP)            ## the main job: the dam break (a/25, 1 s) into a new run directory
	$(VENV)/bin/sphref run dam_break $(RUN_ARGS) --out $(RUN_DIR)

test: $(STAMP)           ## the test suite (what CI runs)
	$(PY) -m pytest -q

verify: $(STAMP)         ## every verification case over its full ladder, writing reports/
	$(PY) -m verification --tier full

verify-quick: $(STAMP)   ## the coarse tier
	$(PY) -m verification --tier quick --out reports/verification-quick

regression: $(STAMP)     ## quick tier compared with reports/baseline/ (fails on a worsened metric)
	$(PY) -m verification --tier quick --no-reports --compare-baseline

baseline: $(STAMP)       ## rewrite reports/baseline/ on purpose
	$(PY) -m verification --tier quick --no-reports --write-baseline

bench: $(STAMP)          ## benchmarks, JSON and summary under reports/bench/
	mkdir -p reports/bench
	$(PY) -m pytest benchmarks -q --benchmark-only --benchmark-json=reports/bench/benchmarks.json
	$(PY) -m benchmarks.summary reports/bench/benchmarks.json reports/bench/README.md

clean-venv:
	rm -rf $(VENV)

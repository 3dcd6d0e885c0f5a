# sphref: every target creates .venv and installs the project into it when missing.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: stability compare test verify verify-quick validate bench bench-workers bench-peers profile performance baseline regression run run-fine run-finite run-dam-break clean-venv

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

STAMP_NOW := $(shell date +%Y%m%d-%H%M%S)
RUN_ARGS ?=
WORKERS ?= $(shell nproc 2>/dev/null || echo 1)   # make verify: one worker process per core
run: $(STAMP)            ## the main job: the cylinder flume, half pulse (Fig. 5a), D/dx = 8, 1.8 s
	$(VENV)/bin/sphref run cylinder_flume $(RUN_ARGS) --out runs/cylinder_flume-$(STAMP_NOW)

FINE_ARGS ?= --set d_over_dx=20 --set cfl=0.5
run-fine: $(STAMP)       ## the same flume where the cylinder is resolved, D/dx = 20, cfl 0.5, 1.8 s (README)
	$(VENV)/bin/sphref run cylinder_flume $(FINE_ARGS) $(RUN_ARGS) --out runs/cylinder_flume-d20-$(STAMP_NOW)

run-finite: $(STAMP)     ## the same flume with the finite pulse (Fig. 5b)
	$(VENV)/bin/sphref run cylinder_flume --set generator=finite $(RUN_ARGS) --out runs/cylinder_flume-finite-$(STAMP_NOW)

run-dam-break: $(STAMP)  ## the dam break of Koshizuka & Oka (a/25, 1 s)
	$(VENV)/bin/sphref run dam_break --set dx=0.00584 $(RUN_ARGS) --out runs/dam_break-$(STAMP_NOW)

test: $(STAMP)           ## the test suite (what CI runs)
	$(PY) -m pytest -q

verify: $(STAMP)         ## every verification case over its full ladder, writing reports/
	$(PY) -m verification.stretched_lattice
	$(PY) -m verification.compressible_cylinder
	$(PY) -m verification --tier full --workers $(WORKERS)

verify-quick: $(STAMP)   ## the coarse tier
	$(PY) -m verification --tier quick --out reports/verification-quick --workers $(WORKERS)

validate: $(STAMP)       ## the flume's validation studies, writing reports/validation/
	$(PY) -m validation --workers $(WORKERS)

regression: $(STAMP)     ## quick tier compared with reports/baseline/ (fails on a worsened metric)
	$(PY) -m verification --tier quick --no-reports --compare-baseline

baseline: $(STAMP)       ## rewrite reports/baseline/ on purpose
	$(PY) -m verification --tier quick --no-reports --write-baseline

stability: $(STAMP)      ## the stability studies (studies/stability/*.toml) on local workers, reports/stability/
	for f in studies/stability/*.toml; do $(VENV)/bin/sphref study run $$f $(STUDY_ARGS) || exit 1; done

compare: $(STAMP)        ## the method comparisons (studies/comparison/*.toml) on local workers, reports/comparison/
	for f in studies/comparison/*.toml; do $(VENV)/bin/sphref study run $$f $(STUDY_ARGS) || exit 1; done

bench: $(STAMP)          ## benchmarks, JSON and summary under reports/bench/
	mkdir -p reports/bench
	$(PY) -m pytest benchmarks -q --benchmark-only --benchmark-json=reports/bench/benchmarks.json
	$(PY) -m benchmarks.summary reports/bench/benchmarks.json reports/bench/README.md

bench-workers: $(STAMP)  ## one sweep serially and on two local workers (issue 16's 0.6 target), reports/bench/study_workers/
	$(PY) -m benchmarks.study_workers --out reports/bench/study_workers

PROFILE_ARGS ?= --set d_over_dx=8 --steps 100
profile: $(STAMP)        ## where a flume step's time goes (cProfile), reports/bench/profile-cylinder_flume.md
	$(PY) -m benchmarks.profile $(PROFILE_ARGS)

PEER_VENV ?= .venv-pysph
$(PEER_VENV)/.installed:
	test -x $(PEER_VENV)/bin/python || $(PYTHON) -m venv $(PEER_VENV)
	$(PEER_VENV)/bin/pip install -q --upgrade pip
	$(PEER_VENV)/bin/pip install -q "pysph==1.0b2"
	touch $@

bench-peers: $(STAMP) $(PEER_VENV)/.installed   ## sphref and PySPH 1.0b2 on the same dam break (outside CI)
	$(PY) -m benchmarks.peers --pysph $(PEER_VENV)/bin/python --out reports/bench/peers

performance: $(STAMP)    ## run time against error from the verification tables, reports/performance/
	$(PY) -m benchmarks.performance

clean-venv:
	rm -rf $(VENV)

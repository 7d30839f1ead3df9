# Two entry points: `make run` (the study on the embedded surrogate data) and `make test`.
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.kinegen-installed
PROFILE ?= quick
COMMA  := ,
# Extra training seeds beyond seed 0: the paper profile trains and evaluates 3 seeds, and the
# report shows every table also as mean ± std over them.
EXTRA_SEEDS ?= $(if $(filter paper,$(PROFILE)),1$(COMMA)2,)
SEEDS  := 0$(if $(EXTRA_SEEDS),$(COMMA)$(EXTRA_SEEDS))

.PHONY: setup run benchmark ui test test-slow test-all clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# torch first and pinned: an unpinned torch pulls a multi-GB CUDA build.
	$(PY) -m pip install -q -c constraints.txt torch==2.13.0
	$(PY) -m pip install -q -c constraints.txt -e '.[test,pipeline]'
	touch $(STAMP)

setup: $(STAMP)

# Lists from params.yaml (one place for make run and dvc repro): `key: [a, b]` -> a,b
param = $(shell sed -n 's/^$(1): *\[\([^]]*\)\].*/\1/p' params.yaml | tr -d ' ')
GENERATORS ?= $(call param,run_generators)
# The legibility loop (robot replays classified by an observer) for the paper's model and the flow.
LEGIBILITY ?= timegan$(if $(findstring flow,$(GENERATORS)),$(COMMA)flow)
CLASSES := $(call param,classes)
FIRST_SEED := $(firstword $(subst $(COMMA), ,$(SEEDS)))
FIRST_CLASS := $(firstword $(subst $(COMMA), ,$(CLASSES)))
# Each step says how long it took: `make run: <step> took N s`.
TIMED = t0=$$(date +%s); $(2) && echo "make run: $(1) took $$(( $$(date +%s) - t0 )) s"

# First the data and one class of a closed-form baseline (its figure in seconds); then every
# generator's four classes, two jobs at a time with one thread each (the flow's first job fits its
# one model for all classes while the other worker trains TimeGANs; its other jobs reuse the
# model); the iCub replays each class with the paper's TimeGAN in one process while the legibility
# loop runs its generators one after another in another (one core each: two Hydra worker pools
# cost more in start-up than the replays themselves), and the report gathers everything: the
# dataset, then the leaderboard of all generators against the held-out real set.
run: $(STAMP)
	@$(call TIMED,data + first class (promp $(FIRST_CLASS) - outputs/train/$(PROFILE)/promp/$(FIRST_CLASS)/seed$(FIRST_SEED)/profiles.png),$(PY) run.py generator=promp class=$(FIRST_CLASS) seed=$(FIRST_SEED) profile=$(PROFILE))
	@$(call TIMED,training $(GENERATORS) x $(CLASSES),$(PY) run.py -m class=$(CLASSES) generator=$(GENERATORS) seed=$(SEEDS) profile=$(PROFILE) hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1)
	@$(call TIMED,robot replays beside the legibility loop,$(PY) run.py stage=replay profile=$(PROFILE) threads=1 & replays=$$!; $(PY) run.py -m stage=legibility generator=$(LEGIBILITY) profile=$(PROFILE) threads=1 && wait $$replays)
	@$(if $(EXTRA_SEEDS),$(call TIMED,evaluation of seeds $(EXTRA_SEEDS),$(PY) run.py -m stage=evaluate profile=$(PROFILE) seed=$(EXTRA_SEEDS)))
	@$(call TIMED,evaluation and report - outputs/report/report.html,$(PY) run.py stage=evaluate profile=$(PROFILE))

# The cross-dataset leaderboard (outputs/benchmark/report.html): every generator trained on every
# embedded dataset (the surrogate and the two real sets) with the held-out protocol, scored against
# each dataset's held-out people beside its floor, the best generator of each replayed on iCub.
# Training jobs run TimeGAN first (its surrogate job is the longest), two at a time, one thread each.
BENCH_DATA ?= $(call param,benchmark_datasets)
BENCH_GENERATORS ?= $(call param,benchmark_generators)
# Cross-fitting over people (the battery's new-people way): each generator refitted without each
# people fold; TimeGAN is left at the held-out split (fold 0), its fits take many minutes each.
BENCH_CROSSFIT ?= $(call param,crossfit_generators)
benchmark: $(STAMP)
	@$(call TIMED,benchmark training $(BENCH_GENERATORS) x $(BENCH_DATA),$(PY) run.py -m generator=$(BENCH_GENERATORS) data=$(BENCH_DATA) seed=$(FIRST_SEED) profile=$(PROFILE) hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1)
	@$(call TIMED,benchmark cross-fitting $(BENCH_CROSSFIT) x $(BENCH_DATA) over people folds,$(PY) run.py -m stage=crossfit generator=$(BENCH_CROSSFIT) data=$(BENCH_DATA) seed=$(FIRST_SEED) profile=$(PROFILE) logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1)
	@$(call TIMED,benchmark scores and robot clips - outputs/benchmark/report.html,$(PY) run.py -m stage=benchmark data=$(BENCH_DATA) seed=$(FIRST_SEED) profile=$(PROFILE) 'benchmark.generators=[$(BENCH_GENERATORS)]' hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1)

# MLflow's UI on mlflow.db; prints the address of the kinegen runs table (PORT=5000).
PORT ?= 5000
ui: $(STAMP)
	$(PY) -m kinegen.tracking.ui --port $(PORT)

# make test: unit tests and the quick end-to-end checks (pyproject's addopts skip `slow`);
# make test-slow: the heavy end-to-end ones (whole smoke studies, sweeps, DVC, tracking server);
# make test-all: both in one run. CI (.ci/run) runs make test, then make test-slow.
# One test process per core (pytest-xdist; each on one thread, its subprocesses too: tests/conftest.py),
# idle ones taking queued tests from busy ones: most of a test's time is single-threaded (imports,
# subprocesses), so two cores run the slow suite in about half the time. PYTEST_JOBS=0: one process.
PYTEST_JOBS ?= auto
XDIST := $(if $(filter 0,$(PYTEST_JOBS)),,-n $(PYTEST_JOBS) --dist worksteal)
test: $(STAMP)
	$(PY) -m pytest $(XDIST)

test-slow: $(STAMP)
	$(PY) -m pytest -m slow --durations=12 $(XDIST)

test-all: $(STAMP)
	$(PY) -m pytest -m '' $(XDIST)

clean:
	rm -rf outputs/* mlflow.db

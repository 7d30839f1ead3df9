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

.PHONY: setup run test test-slow test-all clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# torch first and pinned: an unpinned torch pulls a multi-GB CUDA build.
	$(PY) -m pip install -q -c constraints.txt torch==2.13.0
	$(PY) -m pip install -q -c constraints.txt -e '.[test,pipeline]'
	touch $(STAMP)

setup: $(STAMP)

GENERATORS ?= timegan,timegan_lengths,minjerk,promp,flow
# The legibility loop (80 robot replays each) for the paper's model and the flow.
LEGIBILITY ?= timegan$(if $(findstring flow,$(GENERATORS)),$(COMMA)flow)

# The flow (one model for all classes) trains first on both cores; then every generator's four
# classes train two at a time, one thread each (two jobs fill the two cores; the flow's jobs reuse
# its model), the iCub replays each class (the paper's TimeGAN), the legibility loop runs, and the
# report gathers everything: the leaderboard of all generators against the held-out real set first.
run: $(STAMP)
	$(if $(findstring flow,$(GENERATORS)),$(PY) run.py generator=flow class=W1-NC seed=$(firstword $(subst $(COMMA), ,$(SEEDS))) profile=$(PROFILE) threads=2)
	$(PY) run.py -m class=W1-NC,W2-NC,W1-C,W2-C generator=$(GENERATORS) seed=$(SEEDS) profile=$(PROFILE) hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
	$(PY) run.py -m stage=replay class=W1-NC,W2-NC,W1-C,W2-C profile=$(PROFILE) hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
	$(PY) run.py -m stage=legibility generator=$(LEGIBILITY) profile=$(PROFILE) hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
	$(if $(EXTRA_SEEDS),$(PY) run.py -m stage=evaluate profile=$(PROFILE) seed=$(EXTRA_SEEDS))
	$(PY) run.py stage=evaluate profile=$(PROFILE)

# make test: unit tests and the quick end-to-end checks (pyproject's addopts skip `slow`);
# make test-slow: the heavy end-to-end ones (whole smoke studies, sweeps, DVC, tracking server);
# make test-all: both in one run. CI (.ci/run) runs make test, then make test-slow.
test: $(STAMP)
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

test-all: $(STAMP)
	$(PY) -m pytest -m ''

clean:
	rm -rf outputs/* mlflow.db

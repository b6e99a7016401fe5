# Set-up is part of every target: a fresh clone needs nothing but Python 3.11.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
TEST_WORKERS ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: install demo test bench bench-macq-setup bench-macq clean

$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

install: $(STAMP)

# The paper's case study: the account on stdout, the trace and the three figures in out/demo.
demo: $(STAMP)
	$(BIN)/afplan run domains/robot/domain.pddl --trace out/demo/trace.jsonl --figures out/demo

# On every core (pytest-xdist), a test file's tests on one worker so that its shared fixtures run once.
test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

bench: $(STAMP)
	$(BIN)/python bench/run.py

# macq's OBSERVER against the hazard learner (docs/learning.md): a benchmark extra in its own
# venv, from bench/requirements-macq.lock only (afplan installed in it as in .venv); never a
# dependency of afplan, make test or make bench.
MACQ_VENV := bench/.venv-macq
MACQ_STAMP := $(MACQ_VENV)/.installed-stamp

$(MACQ_STAMP): bench/requirements-macq.lock pyproject.toml
	test -x $(MACQ_VENV)/bin/python || $(PYTHON) -m venv $(MACQ_VENV)
	$(MACQ_VENV)/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -r bench/requirements-macq.lock
	$(MACQ_VENV)/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(MACQ_STAMP)

bench-macq-setup: $(MACQ_STAMP)

bench-macq: $(MACQ_STAMP)
	$(MACQ_VENV)/bin/python bench/macq_observer.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis

# beetleleg_gen -- make test | make test-fast | make sweep | make derive | make audit | make forensics | make bench
# Each target creates .venv and installs the project into it when missing.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out

.PHONY: all test test-fast sweep derive derive-check audit forensics bench clean

all: test

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,derive,report]'
	$(PY) -m beetleleg_gen.warm
	@touch $(STAMP)

# the tests in parallel (pytest-xdist): one worker process per core (JOBS=0: serially, in pytest's own
# process), each test file in one worker (its module-level caches and fixtures are filled once); the files
# holding slow tests are handed out first (conftest.py), so that no long file is left for the end
JOBS     ?= auto
PARALLEL := -n $(JOBS) --dist loadfile --no-loadscope-reorder

test: $(STAMP)
	$(PY) -m pytest -q $(PARALLEL)

# the tests not marked slow (under a minute): what to run while working
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow" $(PARALLEL)

derive: $(STAMP)
	$(PY) -m beetleleg_gen.derive
	$(PY) -m beetleleg_gen.warm

derive-check: $(STAMP)
	$(PY) -m beetleleg_gen.derive --check

sweep: $(STAMP)
	$(PY) -m beetleleg_gen.sweep --out $(OUT)/sweep

audit: $(STAMP)
	$(PY) -m beetleleg_gen.audit --out $(OUT)/audit

forensics: $(STAMP)
	$(PY) -m beetleleg_gen.forensics --out $(OUT)/forensics

bench: $(STAMP)
	$(PY) -m beetleleg_gen.bench --out $(OUT)/bench

clean:
	rm -rf $(OUT) .pytest_cache
	find . -name __pycache__ -not -path './$(VENV)/*' -prune -exec rm -rf {} +

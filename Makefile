# The two commands a newcomer needs: `make serve` and `make test`; then `make lint` (ruff and
# mypy, configured in pyproject.toml) and `make bench` (the benchmarks against peer libraries).
# Each creates the virtual environment itself when it is missing or stale.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
BENCH_STAMP := $(VENV)/.installed-bench
EXTRAS ?= dev,de405,server,web

.PHONY: setup test lint serve bench fuzz clean

$(STAMP): pyproject.toml setup.py envcore/_ckernels.c clients/python/pyproject.toml \
          clients/typescript/package-lock.json
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[$(EXTRAS)]"
	$(PY) -m pip install --quiet -e "clients/python[jsbsim]"
	if command -v npm >/dev/null; then cd clients/typescript && npm ci --no-audit --no-fund --silent; fi
	touch $(STAMP)

setup: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy
	$(PY) tools/check_public_hints.py

serve: $(STAMP)
	$(VENV)/bin/envcore dashboard

# The peer libraries bench/ compares against (the `bench` extra), installed only for it.
$(BENCH_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e ".[bench]"
	touch $(BENCH_STAMP)

# Every benchmark but the long fuzz (bench/__main__.py, BY_NAME_ONLY), which is `make fuzz`.
bench: $(BENCH_STAMP)
	$(PY) -m bench

# The long fuzz (bench/fuzz.py: schemathesis with 1000 examples per operation, 40k
# WebSocket messages); `make test` runs the short, seeded versions (tests/reliability).
fuzz: $(STAMP)
	$(PY) -m bench fuzz

clean:
	rm -rf $(VENV) .pytest_cache

# Two commands do everything: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PORT   ?= 5006
CHROMIUM := /usr/bin/chromium
# large downloads (the traces CSV) go over plain HTTP from here: dashboard/exports.py
EXPORTS ?= /tmp/tandem-ride-exports
# the speed-ups (dashboard/speedups): SPEEDUPS=0 serves with the frameworks' own code only
SPEEDUPS ?= $(or $(TANDEM_RIDE_SPEEDUPS),1)
# exact versions of everything: `make lock` regenerates them from pyproject.toml
LOCK_RUN  := requirements/run.txt
LOCK_TEST := requirements/test.txt

.PHONY: run test docs env test-env chromium bench mutants screenshot clean lock

$(VENV)/.created:
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python >= 3.11 required, found " + sys.version' 
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	touch $@

$(VENV)/.installed: $(VENV)/.created pyproject.toml $(LOCK_RUN)
	$(PY) -m pip install --quiet -r $(LOCK_RUN)
	$(PY) -m pip install --quiet --no-deps -e .
	touch $@

$(VENV)/.test-installed: $(VENV)/.installed $(LOCK_TEST)
	$(PY) -m pip install --quiet -r $(LOCK_TEST)
	$(PY) -m pip check
	touch $@

# the newest versions pyproject.toml allows, locked for every platform (uv reads PyPI)
lock: $(VENV)/.created
	$(PY) -m pip install --quiet uv
	$(VENV)/bin/uv pip compile pyproject.toml --extra test --extra docs --universal --python-version 3.11 --upgrade -o $(LOCK_TEST)
	$(VENV)/bin/uv pip compile pyproject.toml --universal --python-version 3.11 -c $(LOCK_TEST) -o $(LOCK_RUN)

env: $(VENV)/.installed
test-env: $(VENV)/.test-installed

chromium:
	@if [ ! -x $(CHROMIUM) ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "Installing Debian chromium for the browser tests"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else \
	    echo "ERROR: $(CHROMIUM) is missing. Install it with: sudo apt-get install chromium"; exit 1; \
	  fi; \
	fi

run: env
	TANDEM_RIDE_SPEEDUPS=$(SPEEDUPS) $(VENV)/bin/tandem-ride serve --port $(PORT) --exports $(EXPORTS)

# the site in docs/_build/html; any Sphinx warning (a broken docstring, link or notebook cell) fails it
docs: test-env
	$(PY) -m sphinx -b html -W --keep-going -q -E docs docs/_build/html

test: test-env chromium docs
	$(PY) -m pytest -n 2 --dist loadgroup -q

mutants: test-env
	$(PY) .ci/mutants.py

bench: test-env chromium
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_sweep.py
	$(PY) benchmarks/bench_nonlinear.py
	$(PY) benchmarks/bench_dashboard.py
	$(PY) benchmarks/bench_serve.py --quick
	$(PY) benchmarks/bench_browser.py --presses 11 --csv 1
	$(PY) benchmarks/bench_study.py --designs 20000

screenshot: test-env chromium
	SCREENSHOT_PATH=$(CURDIR)/assets/screenshot.png STUDY_SCREENSHOT_PATH=$(CURDIR)/assets/study.png $(PY) -m pytest -q tests/browser -k screenshot

clean:
	rm -rf $(VENV) .pytest_cache docs/_build docs/jupyter_execute

# Two commands do everything: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PORT   ?= 5006
CHROMIUM := /usr/bin/chromium
# large downloads (the traces CSV) go over plain HTTP from here: dashboard/exports.py
EXPORTS ?= /tmp/tandem-ride-exports

.PHONY: run test env test-env chromium bench screenshot clean

$(VENV)/.created:
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python >= 3.11 required, found " + sys.version' 
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	touch $@

$(VENV)/.installed: $(VENV)/.created pyproject.toml
	$(PY) -m pip install --quiet -e .
	touch $@

$(VENV)/.test-installed: $(VENV)/.installed pyproject.toml
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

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
	@echo "Serving the dashboard at http://127.0.0.1:$(PORT)/app"
	@mkdir -p $(EXPORTS)
	TANDEM_RIDE_EXPORTS=$(EXPORTS) $(VENV)/bin/panel serve dashboard/app.py --static-dirs exports=$(EXPORTS) --address 127.0.0.1 --port $(PORT) --allow-websocket-origin=127.0.0.1:$(PORT) --allow-websocket-origin=localhost:$(PORT)

test: test-env chromium
	$(PY) -m pytest -n 2 --dist loadgroup -q

bench: test-env chromium
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_nonlinear.py
	$(PY) benchmarks/bench_dashboard.py
	$(PY) benchmarks/bench_serve.py --quick
	$(PY) benchmarks/bench_browser.py --presses 11 --csv 1
	$(PY) benchmarks/bench_study.py --designs 20000

screenshot: test-env chromium
	SCREENSHOT_PATH=$(CURDIR)/assets/screenshot.png STUDY_SCREENSHOT_PATH=$(CURDIR)/assets/study.png $(PY) -m pytest -q tests/browser -k screenshot

clean:
	rm -rf $(VENV) .pytest_cache

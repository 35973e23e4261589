# Quick start: `make demo` (the simulator end to end) and `make test`. Each sets itself up on a fresh
# Debian machine with Python 3.11: the system library open3d needs, a .venv, the package (editable).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench accuracy clean

$(STAMP): pyproject.toml
	@ldconfig -p 2>/dev/null | grep -q libusb-1.0 || { \
		echo "installing libusb-1.0-0 (open3d needs it)"; \
		SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
		$$SUDO apt-get update -qq && $$SUDO apt-get install -y -qq libusb-1.0-0 >/dev/null; }
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/wcs demo --out demo_out

test: $(STAMP)
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks scripts

bench: $(STAMP)
	$(PY) benchmarks/bench_compute.py

accuracy: $(STAMP)
	$(PY) benchmarks/accuracy.py --scans 100

clean:
	rm -rf $(VENV) demo_out .pytest_cache

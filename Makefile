PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
INSTALLED := $(VENV)/.installed
BUILT := $(VENV)/.built
SOURCES := $(shell find granular_slip -name '*.pyx' -o -name '*.pxd')

.PHONY: test test-all demo bench clean

$(INSTALLED): setup.py pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -U "setuptools>=64" wheel "Cython>=3" "numpy>=2"
	$(PY) -m pip install -q --no-build-isolation -e ".[test]"
	touch $@

$(BUILT): $(INSTALLED) $(SOURCES)
	$(PY) setup.py -q build_ext --inplace
	touch $@

test: $(BUILT)
	$(PY) -m pytest -q tests

demo: $(BUILT)
	$(PY) -m granular_slip.demo

bench: $(BUILT)
	$(PY) bench/engine.py

clean:
	rm -rf build $(VENV)
	find granular_slip -name '*.so' -delete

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

# build beside, then rename into place: a running simulation keeps its loaded kernels intact
$(BUILT): $(INSTALLED) $(SOURCES)
	$(PY) setup.py -q build_ext -b build/lib-inplace
	cd build/lib-inplace && find granular_slip -name '*.so' -exec sh -c 'cp "$$1" "../../$$1.new" && mv "../../$$1.new" "../../$$1"' _ {} \;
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

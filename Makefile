PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
INSTALLED := $(VENV)/.installed
BUILT := $(VENV)/.built
SOURCES := $(shell find granular_slip -name '*.pyx' -o -name '*.pxd')

.PHONY: test demo bench figures report campaign campaign-paper campaign-quick campaign-replicas hstop hstop-from-flow continuum clean

$(INSTALLED): setup.py pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -U "setuptools>=64" wheel "Cython>=3" "numpy>=2"
	$(PY) -m pip install -q --no-build-isolation -e ".[test,report,campaign]"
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

figures: $(BUILT)
	$(PY) figures/make_all.py

report: $(BUILT)
	$(PY) paper/build.py

# the letter's whole study under its conventions (hours: resumable, rerun to continue; the expected
# cost is printed first), then its slip laws under the letter's and the package's readings
campaign: $(BUILT)
	$(VENV)/bin/granular-slip carry unpack letter
	$(VENV)/bin/granular-slip campaign letter --jobs 2
	$(VENV)/bin/granular-slip fit --preset letter --reading letter -o data/processed/letter/slip_law_letter.json
	$(VENV)/bin/granular-slip fit --preset letter -o data/processed/letter/slip_law.json

# the same study under the package's own numerics (data/processed/paper/)
campaign-paper: $(BUILT)
	$(VENV)/bin/granular-slip carry unpack paper
	$(VENV)/bin/granular-slip campaign paper --jobs 2
	$(VENV)/bin/granular-slip fit --preset paper -o data/processed/paper/slip_law.json

campaign-quick: $(BUILT)
	$(VENV)/bin/granular-slip campaign quick --jobs 2
	$(VENV)/bin/granular-slip fit --preset quick -o data/processed/quick/slip_law.json

# other realisations of the quick runs (seeds 1-4, about 70 core-minutes): the scatter the quick-campaign test is stated by
campaign-replicas: $(BUILT)
	$(VENV)/bin/granular-slip campaign quick-replicas --jobs 2
	$(VENV)/bin/granular-slip replicas quick quick-replicas -o data/processed/quick/replicas.json

# the mu(I) continuum's parameters and predicted flow rates (data/processed/<preset>/continuum.json, seconds)
continuum: $(BUILT)
	$(PY) -m granular_slip.continuum paper letter-vertex-gaps

hstop: $(BUILT)
	$(VENV)/bin/granular-slip hstop 28 30 27 26 29 32 27.5 31 34 33 --jobs 2

# the stopping protocol near theta1: each bed set flowing at 30 deg for 1 s, then observed 6 s on its chute
# (up to 12 s while it is still slowing)
# (29 deg from [4, 18] d: its bed is thinner than 18 d, and 3 midpoints give the others' 1.75 d)
hstop-from-flow: $(BUILT)
	$(VENV)/bin/granular-slip hstop 27 26 28 --launch-angle 30 --jobs 2
	$(VENV)/bin/granular-slip hstop 29 --launch-angle 30 --low 4 --high 18 --max-bisections 3 --jobs 1

clean:
	rm -rf build $(VENV)
	find granular_slip -name '*.so' -delete

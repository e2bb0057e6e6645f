# gearoma: `make demo`, `make test`, `make bench`, `make wheel`. Everything runs in the virtual environment .venv,
# created on first use from the machine's python3.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check -q
# BLAS threading collapses on a busy 2-core machine; the NumPy/SciPy references run single-threaded.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MPLBACKEND := Agg

.PHONY: demo test test-rust test-python bench wheel develop develop-test clean

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade pip "maturin>=1.16,<2"
	touch $@

# Core install (numpy, matplotlib, tqdm) with the extension compiled in release mode.
develop: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet

# The same plus the test extras (pytest, hypothesis, scipy, nbmake, pyuff, npTDMS).
develop-test: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras test

demo: develop
	$(PY) -m gearoma paper --out results/paper

test-rust:
	cargo test --release

test-python: develop-test
	GEAROMA_FAST=1 $(PY) -m pytest -q tests $(if $(wildcard notebooks/*.ipynb),--nbmake notebooks)

test: test-rust test-python

bench: develop-test
	$(PIP) install -r benchmarks/requirements.txt
	$(PY) benchmarks/run.py --out benchmarks/RESULTS.md

wheel: $(VENV)/.created
	$(VENV)/bin/maturin build --release --out target/wheels

clean:
	rm -rf target $(VENV) results python/gearoma/*.so

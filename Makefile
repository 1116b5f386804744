# vfurrow_fenicsx: set-up, tests and the default run.
# Python 3.12+ is searched for in this order: $(PYTHON) if given, python3.12, python3.13, python3,
# then pyenv's interpreters (found via `pyenv root`, no home folder hard-coded).
VENV    ?= .venv
VPY     := $(VENV)/bin/python
CONFIG  ?= configs/alpha4.yaml
NP      ?= 2

.PHONY: install test test-serial test-mpi run docs clean

install: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@py=$$(sh .ci/find_python.sh) || exit 1; \
	echo "using $$py ($$($$py --version))"; \
	$$py -m venv $(VENV) && \
	$(VPY) -m pip install --upgrade pip && \
	$(VPY) -m pip install -e '.[test]' && \
	$(VPY) -c "import vfurrow_fenicsx, dolfinx; print('dolfinx', dolfinx.__version__)" && \
	touch $@

test: test-serial test-mpi

test-serial:
	$(VPY) -m pytest -q tests

test-mpi:
	$(VENV)/bin/mpirun -n 2 $(VPY) -m pytest -q -m mpi tests -p no:cacheprovider

run:
	$(VENV)/bin/mpirun -n $(NP) $(VPY) -m vfurrow_fenicsx run $(CONFIG) --output results/$$(basename $(CONFIG) .yaml)

docs:
	$(VPY) -m vfurrow_fenicsx schema-doc > docs/config.md

clean:
	rm -rf results .pytest_cache meshes/cache

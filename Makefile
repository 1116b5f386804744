# vfurrow_fenicsx: set-up, tests and the default run.
# Python 3.12+ is searched for in this order: $(PYTHON) if given, python3.12, python3.13, python3,
# then pyenv's interpreters (found via `pyenv root`, no home folder hard-coded).
VENV    ?= .venv
VPY     := $(VENV)/bin/python
CONFIG  ?= configs/alpha4.yaml
ARGS    ?=
NP      ?= 2
# The lock tool, for `make lock` only (`make install` does not need it).
UV_VERSION  ?= 0.13.15
# The one platform the lock is for: CPython 3.12 on Linux x86_64, glibc >= 2.36 (the
# dolfinx-solver-real wheel needs manylinux_2_34; this machine's Debian 12 has 2.36).
LOCK_TARGET := --python-version 3.12 --python-platform x86_64-manylinux_2_36

.PHONY: install lock lint test test-fast test-serial test-mpi run docs site results results-3d docs-check clean

install: $(VENV)/.installed

# Exactly the versions of requirements.lock, hash-checked (pip refuses any file whose
# sha256 is not in the lock), then the project itself without resolving anything again.
$(VENV)/.installed: requirements.lock pyproject.toml
	@py=$$(sh .ci/find_python.sh) || exit 1; \
	echo "using $$py ($$($$py --version))"; \
	$$py -m venv $(VENV) && \
	$(VPY) -m pip install --upgrade pip && \
	$(VPY) -m pip install --require-hashes -r requirements.lock && \
	$(VPY) -m pip install --no-deps -e . && \
	$(VPY) -c "from vfurrow_fenicsx.solver import DOLFINX_VERSION; print('dolfinx', DOLFINX_VERSION)" && \
	touch $@

# requirements.lock from pyproject.toml's ranges (with the solver, test and docs extras): always the
# newest releases the ranges allow, pinned with the sha256 of every file of each release.
# `make lock UPGRADE=` keeps every pin the lock has and resolves only what is new (an added extra).
UPGRADE ?= --upgrade
lock:
	@test -x $(VPY) || { py=$$(sh .ci/find_python.sh) && $$py -m venv $(VENV); } || exit 1
	@$(VPY) -m uv --version 2>/dev/null | grep -qx 'uv $(UV_VERSION)' || $(VPY) -m pip install 'uv==$(UV_VERSION)'
	$(VPY) -m uv pip compile pyproject.toml --extra solver --extra test --extra docs $(LOCK_TARGET) $(UPGRADE) --generate-hashes \
	    --custom-compile-command 'make lock' --output-file requirements.lock >/dev/null
	sed -i '2a # For CPython 3.12 on Linux x86_64 (glibc >= 2.36) only; `make install` installs exactly this.' requirements.lock
	sed -i "3a # Resolved from pyproject.toml sha256 $$(sha256sum pyproject.toml | cut -c1-64)" requirements.lock

lint:
	$(VPY) -m ruff check vfurrow_fenicsx tests bench meshes demos scripts

# the suite (its 15 slowest tests named: the budget is 20 minutes on 2 cores), then the
# documentation site (about a minute: its demos run coarse scenes)
test: lint test-serial test-mpi site

test-serial:
	$(VPY) -m pytest -q --durations=15 tests

# the inner loop: everything but the full runs (marked slow), serially
test-fast:
	$(VPY) -m pytest -q -m "not slow" tests

test-mpi:
	$(VENV)/bin/mpirun -n 2 $(VPY) -m pytest -q -m mpi tests -p no:cacheprovider

run:
	$(VENV)/bin/mpirun -n $(NP) $(VPY) -m vfurrow_fenicsx run $(CONFIG) --output results/$$(basename $(CONFIG) .yaml) $(ARGS)

# docs/config.md anew from the schema (tests/test_config.py fails when it is stale), then the site
docs:
	$(VPY) -m vfurrow_fenicsx schema-doc > docs/config.md
	$(MAKE) site

# The documentation site, build/site/index.html: Sphinx over docs/ (MyST pages, the demos of
# demos/ executed, the API from the docstrings), every warning an error; -E reads every page
# afresh, so the demos always run the code as it is.
site:
	$(VPY) -m sphinx -E -W --keep-going -q -b html docs build/site
	@echo "the site: build/site/index.html"

# The numbers of docs/results.md from their studies (docs/values/tables.yaml names them; scripts/docs_values.py):
# each study run afresh into results/studies/<name>, its values kept in docs/values/<name>.yaml, its
# figures drawn into docs/figures, the generated tables written again. `results`: the 2D studies (about
# 2.5 min on 2 shared cores); `results-3d`: the 3D ones, on request (about 15 min; their figures need
# the 2D folders too). `docs-check`: a generated table edited by hand (tests/test_docs_values.py too).
results:
	$(VPY) -P scripts/docs_values.py run 2d

results-3d: results
	$(VPY) -P scripts/docs_values.py run 3d

docs-check:
	$(VPY) -P scripts/docs_values.py check

clean:
	rm -rf results .pytest_cache meshes/cache build/site

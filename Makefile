# The two commands of the README: `make run` (the main job) and `make test` (the whole suite);
# `make docs` reruns the docs' cheap measurements and rewrites their generated blocks.
# Both create or reuse .venv, install the pinned requirements and the five packages into it,
# and reinstall nothing when the requirement files and package manifests have not changed.

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
VPY := $(VENV)/bin/python
# The stamp is keyed on the content of everything that decides what gets installed.
INSTALL_INPUTS := requirements.txt $(wildcard src/*/setup.py src/*/setup.cfg src/*/package.xml)
STAMP := $(VENV)/.installed-$(shell cat $(INSTALL_INPUTS) | sha256sum | cut -c1-16)
PACKAGES := hexapod_msgs_py hexapod_terrain hexapod_planner hexapod_learner hexapod_sim

# Keep every run on this machine unless the user has chosen otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
# Let Python keep the project's bytecode (in the gitignored __pycache__ folders): the suite
# starts some 300 Python processes, and compiling the sources again in every one cost about
# a quarter of their CPU (docs/testing.md).  An empty value is Python's "unset".
export PYTHONDONTWRITEBYTECODE :=

.PHONY: run test docs venv clean help
.DEFAULT_GOAL := help

help:
	@echo "make run   - set up .venv and run the main job (the walk over the default terrain)"
	@echo "make test  - set up .venv and run the whole test suite (colcon build included)"
	@echo "make docs  - rerun the cheap measurements (main job, tests, turns, routes, sim bench), rewrite the docs' figures"

venv: $(STAMP)

$(STAMP):
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else "Python 3.11 is required (the ROS 2 Jazzy and pybullet wheels are cp311); set PYTHON=/path/to/python3.11")'
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	@touch $(VENV)/COLCON_IGNORE
	$(VPY) -m pip install --quiet --upgrade "pip>=24" "setuptools<80" wheel
	$(VPY) -m pip install --quiet -r requirements.txt
	$(VPY) -m pip install --quiet --no-deps --no-build-isolation $(addprefix -e src/,$(PACKAGES))
	@rm -f $(VENV)/.installed-*
	@touch $@
	@echo "installed into $(VENV) (stamp $(notdir $@))"

# hexapod_planner.jit compiles the walking model's numba kernels into their disk cache first
# (once per kernel version; docs/benchmarks.md has the times), so that no node or test
# process compiles them itself against a timeout, and two test workers never both do.
run: $(STAMP)
	@$(VPY) -m hexapod_planner.jit
	$(VENV)/bin/hexapod_launch $(ARGS)

# One pytest worker more than cores: the process-level tests spend about a third of their
# time waiting (discovery, a node's hold, a timeout they test), which the extra worker fills
# (docs/testing.md has the figures).
TEST_WORKERS ?= $(shell echo $$(( $$(nproc) + 1 )))

test: $(STAMP)
	@$(VPY) -m hexapod_planner.jit
	$(VPY) -m pytest -n $(TEST_WORKERS) --dist loadfile $(PYTEST_ARGS)

docs: $(STAMP)
	$(VENV)/bin/hexapod_docs --measure all

clean:
	rm -rf build install log .pytest_cache

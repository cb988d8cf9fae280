# Two commands for a fresh Debian 12 machine (both idempotent, quick once installed):
#   make study   installs what is missing, then runs the whole study (snakemake -j2 all)
#   make test    installs what is missing (and what only the tests use), then runs the tests
# and the long scientific checks, an hour or more on 2 cores (README, "Tests and validations"):
#   make validate                                 every validation in validation/
#   make validate TARGETS="track_check_draft"     one (or several) of them, by name
# Extra arguments: make study SNAKEMAKE_ARGS="--config fidelity=draft"; make test PYTEST_ARGS="-m 'not dem'"
SHELL := /bin/bash
VENV := .venv
BASE_PYTHON ?= python3
INSTALLED := $(VENV)/.dpnc-installed
YADE_MODULE := /usr/lib/x86_64-linux-gnu/yade-double/py/yade
# Debian packages installed where missing, each as package:a-path-it-installs.
# yade: the DEM engine (scenes run with Debian's python3 and its module path; about 260 MB to
# download). chromium: the report test opens the study report in it (headless).
DEBIAN_PACKAGES := yade:$(YADE_MODULE) chromium:/usr/bin/chromium
# For the tests only: the cluster test starts a one-node SLURM on localhost with its own
# config, key and ports (the system's SLURM and munge services, if any, are left alone).
TEST_DEBIAN_PACKAGES := slurm-wlm:/usr/sbin/slurmctld munge:/usr/sbin/munged
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
SNAKEMAKE_ARGS ?=
PYTEST_ARGS ?=
# pytest's workers (pytest-xdist): one per core; each takes whole test files, so a file's shared
# DEM runs (its module fixtures) run once, in the collection's order: the longest files first
# (tests/conftest.py). PYTEST_WORKERS=0 runs the tests in this process.
PYTEST_WORKERS ?= auto
PYTEST_XDIST = -n $(PYTEST_WORKERS) --dist loadfile --no-loadscope-reorder
# The validations: validation/test_<name>.py; TARGETS picks some by name (default: all).
VALIDATIONS := $(patsubst validation/test_%.py,%,$(wildcard validation/test_*.py))
TARGETS ?= $(VALIDATIONS)
UNKNOWN_TARGETS := $(filter-out $(VALIDATIONS),$(TARGETS))
ifneq ($(filter validate,$(MAKECMDGOALS)),)
ifneq ($(UNKNOWN_TARGETS),)
$(error unknown validation(s) in TARGETS: $(UNKNOWN_TARGETS) (accepted: $(VALIDATIONS)))
endif
endif

.PHONY: study test validate bootstrap debian-packages test-debian-packages

study: bootstrap
	$(VENV)/bin/snakemake -j2 all $(SNAKEMAKE_ARGS)

test: bootstrap test-debian-packages
	$(VENV)/bin/pytest $(PYTEST_XDIST) --durations=12 tests $(PYTEST_ARGS)

# Each validation writes its figures, outcome, commit and config to validation/records/.
validate: bootstrap test-debian-packages
	$(VENV)/bin/pytest $(PYTEST_XDIST) $(patsubst %,validation/test_%.py,$(TARGETS)) $(PYTEST_ARGS)

bootstrap: debian-packages $(INSTALLED)

# $(call install_missing,package:path ...): apt-get install the packages whose path is missing.
define install_missing
	@missing=""; \
	for entry in $(1); do [ -e "$${entry#*:}" ] || missing="$$missing $${entry%%:*}"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian's$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi
endef

debian-packages:
	$(call install_missing,$(DEBIAN_PACKAGES))

test-debian-packages:
	$(call install_missing,$(TEST_DEBIAN_PACKAGES))

# The venv with the pinned Python dependencies and dpnc itself (editable).
$(INSTALLED): requirements.txt pyproject.toml
	@[ -x $(VENV)/bin/python ] || $(BASE_PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements.txt
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	@touch $@

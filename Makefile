# Two commands for a fresh Debian 12 machine (both idempotent, quick once installed):
#   make study   installs what is missing, then runs the whole study (snakemake -j2 all)
#   make test    installs what is missing, then runs the tests
# Extra arguments: make study SNAKEMAKE_ARGS="--config fidelity=draft"; make test PYTEST_ARGS="-m 'not dem'"
SHELL := /bin/bash
VENV := .venv
BASE_PYTHON ?= python3
INSTALLED := $(VENV)/.dpnc-installed
YADE_MODULE := /usr/lib/x86_64-linux-gnu/yade-double/py/yade
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
SNAKEMAKE_ARGS ?=
PYTEST_ARGS ?=

.PHONY: study test bootstrap debian-packages

study: bootstrap
	$(VENV)/bin/snakemake -j2 all $(SNAKEMAKE_ARGS)

test: bootstrap
	$(VENV)/bin/pytest $(PYTEST_ARGS)

bootstrap: debian-packages $(INSTALLED)

# Debian's yade package (the DEM engine); scenes run with Debian's python3 and its module path.
# Debian's chromium: the report test opens the study report in it (headless).
debian-packages:
	@missing=""; \
	[ -d $(YADE_MODULE) ] || missing="$$missing yade"; \
	command -v chromium >/dev/null || missing="$$missing chromium"; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian's$$missing (yade: about 260 MB to download)"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

# The venv with the pinned Python dependencies and dpnc itself (editable).
$(INSTALLED): requirements.txt pyproject.toml
	@[ -x $(VENV)/bin/python ] || $(BASE_PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements.txt
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-deps -e .
	@touch $@

# Two everyday commands (see README): `make demo` and `make test`. Both set up .venv first.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

# The offline Panda model: ../shared/menagerie when it is there (CI, these machines); otherwise
# mujoco_menagerie downloads it on first use.
ifneq ($(wildcard ../shared/menagerie),)
MENAGERIE_ROOT ?= $(abspath ../shared/menagerie)
export MENAGERIE_ROOT
endif

.PHONY: setup demo test lint
setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[dev]"
	touch $@

demo: setup
	$(BIN)/video2bt demo

test: setup
	$(BIN)/pytest

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports

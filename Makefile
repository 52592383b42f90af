# primalctl: one-command set-up. `make demo` runs the pipeline end to end, `make test` runs the tests;
# both create .venv and install everything on first use.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
# CPU build of PyTorch (on this project's machines it installs from local disk). GPU users: see README.
TORCH  ?= torch==2.13.0
STAMP  := $(VENV)/.primalctl-installed
NATIVE := $(wildcard src/native/*.cpp src/native/*.hpp src/native/*/*.cpp src/native/*/*.hpp)

.PHONY: demo test test-all lint bench peers install clean

$(STAMP): pyproject.toml CMakeLists.txt $(NATIVE)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "$(TORCH)"
	$(BIN)/python -m pip install -q "scikit-build-core>=0.10" "nanobind>=2.0"
	$(BIN)/python -m pip install -q --no-build-isolation -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/primalctl demo --out demo-out

test: $(STAMP)
	$(BIN)/python -m pytest -q

test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m "slow or not slow"

lint: $(STAMP)
	$(BIN)/ruff check primalctl tests benchmarks maps

bench: $(STAMP)
	$(BIN)/primalctl bench env --dim 2 --agents 1000 --size 256 --density 0.2
	$(BIN)/primalctl bench env --dim 3 --agents 1000 --size 64 --density 0.1

# POGEMA 1.4.0 pins pydantic 1.x, so it gets a virtual environment of its own for side-by-side runs.
peers:
	test -x .venv-peers/bin/python || $(PYTHON) -m venv .venv-peers
	.venv-peers/bin/python -m pip install -q "pogema==1.4.0" numpy
	@echo "now: $(BIN)/primalctl bench env --pogema-python .venv-peers/bin/python"

clean:
	rm -rf build demo-out

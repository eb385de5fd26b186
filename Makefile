# Two commands: `make demo` and `make test`. Each creates .venv when missing and installs actgen.
PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

EXTRAS := .[sim,cad,opcua,cluster,test]

# uv installs the same packages from the same index in half pip's time (parallel downloads and
# unpacking; bytecode compiled, as pip does); where uv cannot be had or fails, pip does it all.
$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -q uv && $(BIN)/python -m uv pip install -q --python $(BIN)/python \
		--compile-bytecode -e '$(EXTRAS)' \
	|| { $(BIN)/python -m pip install -q --upgrade pip && $(BIN)/python -m pip install -q -e '$(EXTRAS)'; }
	touch $(STAMP)

# Both start many actgen interpreters (cell processes, robot programs, the CLI). Where the shell sets
# PYTHONDONTWRITEBYTECODE, none of them writes bytecode and each compiles actgen's source again:
# compiled once here (compileall writes it whatever that variable says; up to date, it costs ~0.3 s).
COMPILE := $(BIN)/python -m compileall -q src

demo: $(STAMP)
	$(COMPILE)
	$(BIN)/actgen demo

test: $(STAMP)
	$(COMPILE)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(COMPILE)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) build out

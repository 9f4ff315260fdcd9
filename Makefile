# The two commands of the README: `make run` (main job) and `make test` (tests).
# Both create .venv and install everything on first use; nothing else is needed
# beyond Python 3.11 and make.
PYTHON ?= python3.11
VENV   ?= .venv
BIN    := $(VENV)/bin
# Pinned so that pip takes a CPU build where one lies on disk; any machine
# can install the same pin from PyPI.
TORCH  ?= torch==2.13.0
OUT    ?= results

.PHONY: run test lint install clean

$(BIN)/.installed: pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet "$(TORCH)"
	$(BIN)/python -m pip install --quiet -e ".[train,dev]"
	touch $@

install: $(BIN)/.installed

run: $(BIN)/.installed
	$(BIN)/ride-env benchmark --out $(OUT)/benchmark
	$(BIN)/ride-env analyze --plots $(OUT)/nominal

test: $(BIN)/.installed
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q

lint: $(BIN)/.installed
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) results build dist *.egg-info

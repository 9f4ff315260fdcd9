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
# The locked, tested versions of every dependency (Python 3.11, Linux x86_64): `make install`
# (and so `make run` and `make test`) installs exactly these. `make lock` re-resolves the
# newest versions, runs the tests on them and rewrites the file only if they pass.
LOCK   ?= requirements-lock.txt
# pip itself is locked too (read from the lock file's header line "# pip==X").
PIP_VERSION := $(shell sed -n 's/^# pip==\([0-9.]*\).*/\1/p' $(LOCK) 2>/dev/null | head -1)
PIP_INSTALL := $(BIN)/python -m pip install --quiet --disable-pip-version-check

.PHONY: run test lint install clean test-lowest test-lowest-train test-newest lock

# The core dependencies at the lowest versions pyproject.toml allows (the `train` extra
# is left out: torch's lowest allowed build is a multi-GB download), and the tests that
# do not need it; keeps the lower bounds true. Not part of `make test`.
LOWEST := "numpy==1.26.*" "scipy==1.11.*" "matplotlib==3.8.*" "gymnasium==1.1.*" \
          "numba==0.60.*" "pyyaml==6.0" "tqdm==4.66.*" pytest
LOWEST_TESTS := tests/test_engine.py tests/test_sim_batch.py tests/test_sim_iso.py \
                tests/test_sim_road.py tests/test_sim_semiactive.py tests/test_sim_discretize.py \
                tests/test_iso2631.py tests/test_model.py tests/test_config.py tests/test_road.py \
                tests/test_observations_v1.py tests/test_hardening.py tests/test_layers.py

# The `train` extra at its lowest allowed versions too, with the pinned torch (torch's lowest
# build allowed by SB3 2.6, 2.3, is a multi-GB CUDA download from PyPI): `make test-lowest-train`.
LOWEST_TRAIN := "stable-baselines3==2.6.0" "sb3-contrib==2.6.0" "safetensors==0.4.*" "tensorboard==2.15.*" \
                "optuna==4.0.*" "sqlalchemy==2.0.*" "psycopg2-binary==2.9.5"
LOWEST_TRAIN_TESTS := tests/test_policies_safe.py tests/test_train.py tests/test_tune.py \
                      tests/test_imitation.py

$(BIN)/.installed: pyproject.toml $(LOCK)
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PIP_INSTALL) "pip==$(PIP_VERSION)"
	$(PIP_INSTALL) -c $(LOCK) "$(TORCH)"
	$(PIP_INSTALL) -c $(LOCK) -e ".[train,dev]"
	touch $@

install: $(BIN)/.installed

run: $(BIN)/.installed
	$(BIN)/ride-env benchmark --out $(OUT)/benchmark
	$(BIN)/ride-env benchmark --tasks SeatDamper AllDampers --information sensors \
	    --vehicles fleet --out $(OUT)/benchmark_sensors_fleet
	$(BIN)/ride-env analyze --plots $(OUT)/nominal

test: $(BIN)/.installed
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q

lint: $(BIN)/.installed
	$(BIN)/ruff check .

test-lowest:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	rm -rf .venv-lowest
	$(PYTHON) -m venv .venv-lowest
	.venv-lowest/bin/python -m pip install --quiet $(LOWEST)
	.venv-lowest/bin/python -m pip install --quiet --no-deps -e .
	.venv-lowest/bin/python -m pip check || true
	.venv-lowest/bin/python -m pytest -q -p no:cacheprovider $(LOWEST_TESTS)

test-lowest-train:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	rm -rf .venv-lowest-train
	$(PYTHON) -m venv .venv-lowest-train
	.venv-lowest-train/bin/python -m pip install --quiet "$(TORCH)"
	.venv-lowest-train/bin/python -m pip install --quiet $(LOWEST) $(LOWEST_TRAIN) "pytest-timeout>=2.3"
	.venv-lowest-train/bin/python -m pip install --quiet --no-deps -e .
	.venv-lowest-train/bin/python -m pip check || true
	.venv-lowest-train/bin/python -m pytest -q -p no:cacheprovider $(LOWEST_TRAIN_TESTS)

# The newest versions that pyproject.toml allows (no lock), in .venv-newest, and the whole
# suite on them: what next month's `make lock` would bring in. Not part of `make test`.
NEWEST_VENV := .venv-newest
test-newest:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	rm -rf $(NEWEST_VENV)
	$(PYTHON) -m venv $(NEWEST_VENV)
	$(NEWEST_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(NEWEST_VENV)/bin/python -m pip install --quiet "$(TORCH)"
	$(NEWEST_VENV)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -e ".[train,dev]"
	$(NEWEST_VENV)/bin/python -m pip freeze --exclude-editable > $(NEWEST_VENV)/freeze.txt
	$(NEWEST_VENV)/bin/ruff check .
	$(NEWEST_VENV)/bin/python -m pytest -q -p no:cacheprovider

# Re-lock: test the newest versions (above), then write them to $(LOCK) (the torch pin
# without its local build label, so that any machine resolves it). Review the diff, commit.
lock: test-newest
	$(NEWEST_VENV)/bin/python scripts/write_lock.py $(NEWEST_VENV)/freeze.txt $(LOCK) \
	    --pip "$$($(NEWEST_VENV)/bin/python -m pip --version | cut -d' ' -f2)"

clean:
	rm -rf $(VENV) .venv-lowest .venv-lowest-train .venv-newest results build dist *.egg-info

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

.PHONY: run test lint install clean test-lowest test-lowest-train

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
LOWEST_TRAIN := "stable-baselines3==2.6.0" "safetensors==0.4.*" "tensorboard==2.15.*" \
                "optuna==4.0.*" "sqlalchemy==2.0.*" "psycopg2-binary==2.9.5"
LOWEST_TRAIN_TESTS := tests/test_policies_safe.py tests/test_train.py tests/test_tune.py \
                      tests/test_imitation.py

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

clean:
	rm -rf $(VENV) .venv-lowest .venv-lowest-train results build dist *.egg-info

# Two commands do all set-up on a fresh machine: `make train` and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3
SEED ?= 1

.PHONY: venv train test test-slow lint format clean

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[dev]'
	touch $@

# The main job: BC pretraining then ROT finetuning on the shipped drawer-close demo, features, CPU.
train: venv
	$(PY) scripts/pretrain_bc.py suite=metaworld task=drawer_close obs_type=features \
		num_demos=1 seed=$(SEED) device=cpu
	$(PY) scripts/train_rot.py suite=metaworld task=drawer_close obs_type=features \
		num_demos=1 seed=$(SEED) device=cpu load_bc=true \
		num_train_frames=20000 eval_every_frames=5000

test: venv
	$(PY) -m pytest -q --durations=15  # the slowest tests, for keeping the suite under ~15 min

test-slow: venv
	$(PY) -m pytest -q -m slow

lint: venv
	$(VENV)/bin/ruff check rot scripts tests benchmarks
	$(VENV)/bin/ruff format --check rot scripts tests benchmarks
	$(VENV)/bin/mypy

format: venv
	$(VENV)/bin/ruff format rot scripts tests benchmarks
	$(VENV)/bin/ruff check --fix rot scripts tests benchmarks

clean:
	rm -rf runs .pytest_cache

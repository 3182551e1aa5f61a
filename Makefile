# Two commands do all set-up on a fresh machine: `make train` and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3
SEED ?= 1
# pytest-xdist processes for make test (the CI machine has 2 cores)
TEST_JOBS ?= 2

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

# Test files are spread over TEST_JOBS processes (pytest-xdist, a file's tests in one process, each
# process and its subprocesses on one thread): 7.97 min on a fresh clone of the 2-core CI machine
# (2026-12-17, Zen 4, quiet); 10.5 min on the slower Zen 2 box (2026-12-18, quiet, with the 3
# longest tests moved to test-slow); --durations shows what keeps it near 10 min.
test: venv
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadfile --durations=15

test-slow: venv
	$(PY) -m pytest -q -m slow -n $(TEST_JOBS) --dist loadfile

lint: venv
	$(VENV)/bin/ruff check rot scripts tests benchmarks
	$(VENV)/bin/ruff format --check rot scripts tests benchmarks
	$(VENV)/bin/mypy

format: venv
	$(VENV)/bin/ruff format rot scripts tests benchmarks
	$(VENV)/bin/ruff check --fix rot scripts tests benchmarks

clean:
	rm -rf runs .pytest_cache

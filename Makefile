# Two commands do all the set-up: `make run` (install + main job) and `make test` (install + tests).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
TORCH_SPEC ?= torch==2.13.0
export WANDB_SILENT := true

.PHONY: run test bench install clean

$(VENV)/.installed: pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip "setuptools>=77"  # the wheel test builds without isolation
	$(BIN)/python -m pip install --quiet "$(TORCH_SPEC)"
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $@

install: $(VENV)/.installed

run: $(VENV)/.installed
	WANDB_MODE=offline $(BIN)/arl benchmark env=site10x100 'algos=[iql,ptq,planner,auction,greedy,random]' checkpoint=results/iql_site10x100/checkpoints/best.pt eval.episodes=20 output=outputs/benchmark overwrite=true

test: $(VENV)/.installed
	WANDB_MODE=disabled $(BIN)/python -m pytest -n 2 tests

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/env_throughput.py

clean:
	rm -rf $(VENV) outputs

# Two commands do everything on a fresh machine:  `make run`  and  `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

SWEEP ?= multirun/paper

.PHONY: setup run test sweep tables tables-all figures report dataset train eval-policy bench clean

$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c constraints.txt torch==2.13.0
	$(BIN)/pip install -q -c constraints.txt -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)  ## one episode of the full method in the randomised-obstacle office
	WANDB_MODE=$${WANDB_MODE:-offline} $(BIN)/python run.py method=odg_full env=randobs $(ARGS)

test: $(STAMP)  ## the whole test suite (what CI runs)
	WANDB_MODE=disabled $(BIN)/python -m pytest $(ARGS)

sweep: $(STAMP)  ## the paper protocol: 4 methods x 2 envs x 3 paths x 3 seeds, 2 local workers
	$(BIN)/python run.py -m +sweep=paper hydra/launcher=joblib $(ARGS)

tables: $(STAMP)  ## the paper's Tables 1-2 (Markdown + LaTeX) from a finished sweep
	$(BIN)/python runners/tables.py $(SWEEP)

tables-all: $(STAMP)  ## every table under docs/results/ again from its records archive, in place (runners/tables_all.py)
	$(BIN)/python runners/tables_all.py

figures: $(STAMP)  ## Figs. 5-7 from a finished sweep
	$(BIN)/python runners/figures.py $(SWEEP)

report: tables figures

dataset: $(STAMP)  ## training data for conf/train.yaml (v5: DART expert + 5 alternatives per step with their goal views, 128 procedural offices, ~15 min)
	$(BIN)/python runners/make_dataset.py --recipe expert --rooms 128 --alt-goals 5 --alt-fov 270 --alt-goal-frames --out data/sim_dataset_v5.npz

train: $(STAMP)  ## train (or resume) the sim checkpoint; rerun to continue
	$(BIN)/python runners/train_policy.py $(ARGS)

eval-policy: $(STAMP)  ## is the policy good enough? (20 unseen rooms)
	$(BIN)/python runners/eval_policy.py $(ARGS)

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_geometry.py

clean:
	rm -rf $(VENV) outputs multirun

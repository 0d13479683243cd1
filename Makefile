# The user interface of the harness (the README's commands).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
TORCH_VERSION ?= 2.13.0
# Where pip finds CPU-only torch wheels on Linux; PyPI's default Linux wheel is the CUDA build.
TORCH_CPU_INDEX ?= https://download.pytorch.org/whl/cpu

ALGO ?= mave
ENV ?= Hopper-v5
SEED ?= 0
PROFILE ?= paper
STEPS ?=
SET ?=
RESULTS ?= results
# empty: a sweep's figures go beside its runs, <RESULTS>/<profile>/figures; the committed ones under
# paper_figures/ are redrawn only by the targets that own them (evidence, validate, validate-100k)
FIGURES ?=
RECORD_FIGURES = $(or $(FIGURES),paper_figures)
SEEDS ?=
TASKS ?=
ALGOS ?=
SMOOTH ?=
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
BACKEND ?= loky
SCHEDULER ?=
CLUSTER ?=
CLUSTER_JOBS ?= 1
CLUSTER_CORES ?= 16
CLUSTER_MEMORY ?= 64GB
CLUSTER_WALLTIME ?= 48:00:00
CLUSTER_QUEUE ?=
CLUSTER_ACCOUNT ?=
# which runs of a grid: SEEDS, TASKS and ALGOS replace its lists (sweeps, plan, status, evidence; docs/USAGE.md)
SELECT_ARGS = $(if $(SEEDS),--seeds "$(SEEDS)") $(if $(TASKS),--tasks "$(TASKS)") $(if $(ALGOS),--algos "$(ALGOS)")
SWEEP_ARGS = --profile "$(PROFILE)" $(SELECT_ARGS) --jobs "$(JOBS)" --backend "$(BACKEND)" \
	$(if $(SCHEDULER),--scheduler "$(SCHEDULER)") $(foreach s,$(SET),--set "$(s)") \
	$(if $(CLUSTER),--cluster "$(CLUSTER)" --cluster-jobs "$(CLUSTER_JOBS)" --cluster-cores "$(CLUSTER_CORES)" \
		--cluster-memory "$(CLUSTER_MEMORY)" --cluster-walltime "$(CLUSTER_WALLTIME)" \
		$(if $(CLUSTER_QUEUE),--cluster-queue "$(CLUSTER_QUEUE)") $(if $(CLUSTER_ACCOUNT),--cluster-account "$(CLUSTER_ACCOUNT)")) \
	--results "$(RESULTS)" $(if $(FIGURES),--figures "$(FIGURES)")
# figures take PROFILE only when it was given; else the one profile the results hold
PROFILE_GIVEN = $(if $(filter command line environment,$(origin PROFILE)),--profile "$(PROFILE)")

.PHONY: install test test-fast run figures figure2 ablations figure2-ref validate validate-100k bench bench-plan fidelity evidence claims status plan

install: $(VENV)/.installed

# torch into the venv at $(1): the CPU build unless there is a GPU (or macOS)
define install_torch
	@if nvidia-smi -L >/dev/null 2>&1 || [ "$$(uname -s)" = Darwin ]; then \
		echo "installing torch $(TORCH_VERSION) into $(1) (default build: GPU found, or macOS)"; \
		$(1)/bin/pip install -q "torch==$(TORCH_VERSION)"; \
	else \
		echo "installing torch $(TORCH_VERSION)+cpu into $(1) (no GPU found)"; \
		$(1)/bin/pip install -q "torch==$(TORCH_VERSION)+cpu" --extra-index-url $(TORCH_CPU_INDEX); \
	fi
endef

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(call install_torch,$(VENV))
	$(PIP) install -q -c constraints.txt -e ".[dev]"
	@touch $@

# SBX's own environment for make bench's reference row: SBX, CPU jax, gymnasium and SB3's torch, nothing
# of the project (bench/sbx_ref.py runs there alone); the bench extra puts the same SBX in .venv, the control
SBX_VENV := .venv-sbx
SBX_PACKAGES := "sbx-rl>=0.20" "jax[cpu]>=0.4" "gymnasium[mujoco]>=1.0"
$(SBX_VENV)/.installed:
	$(PYTHON) -m venv $(SBX_VENV)
	$(call install_torch,$(SBX_VENV))
	$(SBX_VENV)/bin/pip install -q $(SBX_PACKAGES)
	@touch $@

$(VENV)/.bench-installed: $(VENV)/.installed
	$(PIP) install -q -c constraints.txt -e ".[bench]"
	@touch $@

test: install
	$(PY) -m pytest -n 2 --dist worksteal -q

test-fast: install
	$(PY) -m pytest -n 2 --dist worksteal -q -m "not slow"

# figure2-ref: MAVE against the baselines as their authors published them (sweeps/grids/figure2-ref.yaml)
figure2 ablations figure2-ref: install
	@$(VENV)/bin/mave $@ $(SWEEP_ARGS)

# pairs of implementations at 30k steps, with verdicts (about 2.5 hours on 2 cores, resumable),
# into docs/VALIDATION.md; the runs' CSVs are copied to docs/validation/ to be committed
validate: install
	@$(VENV)/bin/mave validate --jobs "$(JOBS)" --results "$(RESULTS)" --record-figures "$(RECORD_FIGURES)"

# the baselines at 100k steps against SB3 and MBPO's published Hopper curve (sweeps/grids/validate-100k.yaml;
# make plan GRID=validate-100k PROFILE=validate-100k prices it: mbpo-ref takes about 7 core-hours a run alone, 10 beside another);
# SEEDS, TASKS and ALGOS replace its lists; finished runs are copied to docs/validation/ to be committed
validate-100k: install
	@$(VENV)/bin/mave validate-100k $(SELECT_ARGS) --jobs "$(JOBS)" --results "$(RESULTS)" --record-figures "$(RECORD_FIGURES)"

# docs/REPRODUCTION.md's fidelity measurements (about 3 hours on 2 cores), then their report
fidelity: install
	@$(VENV)/bin/mave fidelity --jobs "$(JOBS)" --results "$(RESULTS)" --record-figures "$(RECORD_FIGURES)"

# the evidence (sweeps/grids/evidence.yaml; make plan GRID=evidence PROFILE=evidence prices it): train what is missing into
# RESULTS, copy every finished run into docs/evidence (never a checkpoint), redraw its figures and claims
# PROFILE=evidence-300k trains the grid's 300k-step pair into the same record
EVIDENCE ?= docs/evidence
EVIDENCE_PROFILE = $(if $(filter command line environment,$(origin PROFILE)),$(PROFILE),evidence)
evidence: install
	@$(VENV)/bin/mave evidence --profile "$(EVIDENCE_PROFILE)" $(SELECT_ARGS) --jobs "$(JOBS)" --results "$(RESULTS)" \
		--record "$(EVIDENCE)" --record-figures "$(RECORD_FIGURES)"

# docs/CLAIMS.md's generated table, from the committed evidence record and the bench record; trains nothing
claims: install
	@$(VENV)/bin/mave claims --record "$(EVIDENCE)"

# what a sweep has done (every run folder of PROFILE; GRID=figure2 also counts its missing runs)
GRID ?=
status: install
	@$(VENV)/bin/mave status --profile "$(PROFILE)" --results "$(RESULTS)" $(if $(GRID),--grid "$(GRID)") $(SELECT_ARGS)

# what a sweep will cost before it runs (GRID defaults to figure2), from make bench's record
plan: install
	@$(VENV)/bin/mave plan --grid "$(or $(GRID),figure2)" $(SWEEP_ARGS)

figures: install
	@$(VENV)/bin/mave figures --results "$(RESULTS)" $(if $(FIGURES),--figures "$(FIGURES)") $(PROFILE_GIVEN) $(if $(SMOOTH),--smooth "$(SMOOTH)")

run: install
	@$(VENV)/bin/mave run --algo "$(ALGO)" --env "$(ENV)" --seed "$(SEED)" --profile "$(PROFILE)" \
		$(if $(STEPS),--steps "$(STEPS)") $(foreach s,$(SET),--set "$(s)") --results "$(RESULTS)"

# steps/s against Stable-Baselines3 and the cost of evaluation, into docs/BENCHMARKS.md
BENCH_TASKS ?= Hopper-v5,Humanoid-v5
bench: install $(VENV)/.bench-installed $(SBX_VENV)/.installed
	$(VENV)/bin/mave bench --tasks "$(BENCH_TASKS)" $(if $(BENCH_ALGOS),--algos "$(BENCH_ALGOS)") $(if $(BENCH_REPEATS),--repeats $(BENCH_REPEATS))

# one shorter measurement per (algorithm, task) of Figures 2 and 4 that the pairs leave out, so make
# plan covers the paper grid, and one mbpo model-fit update per task, which make plan adds at the fits'
# cap (about 35 minutes on a quiet machine; never beside a sweep)
bench-plan: install
	$(VENV)/bin/mave bench-plan

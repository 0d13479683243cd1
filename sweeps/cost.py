"""What a sweep will cost, from the steps/s `make bench` recorded on this machine (docs/BENCHMARKS.json).

A recorded rate applies to a run only when the run's agent, task and the settings that set the
cost of a step match the bench's (the paper profile's); otherwise the run has no estimate, and the plan
says so rather than guess. Rates are training steps/s after warm-up and leave out evaluation.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from mave.config import Config

# MAVE_BENCH_RECORD points at another machine's record
BENCH = Path(os.environ.get("MAVE_BENCH_RECORD", Path(__file__).resolve().parent.parent / "docs" / "BENCHMARKS.json"))
# the keys that change what one step costs; bench runs them as the paper profile sets them
COST_KEYS = ("hidden", "batch_size", "updates_per_step", "device", "compile")
AGENT_COST_KEYS = {"mave": ("transition_sample",),
                   "mbpo": ("mbpo_ensemble", "mbpo_train_every", "mbpo_rollouts_per_step", "mbpo_max_updates",
                            "mbpo_epoch_length", "mbpo_retain_epochs", "mbpo_hidden", "mbpo_layers",
                            "mbpo_model_obs_dims", "mbpo_patience")}


def read_record(path: Path | None = None) -> dict:
    """A bench record's contents; empty when there is none or it does not parse."""
    try:
        return json.loads(Path(path or BENCH).read_text())
    except (OSError, ValueError):
        return {}


def recorded_rates(path: Path | None = None) -> dict[tuple[str, str], float]:
    """(agent, env) -> steps/s, from a bench record; empty when there is none."""
    return rates_of(read_record(path))


def rates_of(record: dict, kind: str | None = None) -> dict[tuple[str, str], float]:
    """(agent, env) -> steps/s of a bench record's contents: a rate measured on this machine's kind of
    CPU (`kind`, default this one's) wins over one measured on another kind."""
    from mave.runlog import cpu_kind

    kind = kind or cpu_kind()
    # make bench's pairs first; make bench-plan's single cells where no pair measured the algorithm
    rates = {(m["algo"], m["env"]): float(m["sps"]) for m in record.get("plan", [])}
    pairs = sorted(record.get("pairs", []), key=lambda pair: pair[0].get("cpu_kind") == kind)  # this kind's last
    rates.update({(m["algo"], m["env"]): float(m["sps"]) for pair in pairs for m in pair})
    return with_model_fits(rates, record)


def with_model_fits(rates: dict, record: dict) -> dict:
    """mbpo's rate with its model fits at their cap added, on each task where make bench-plan timed
    a fit (bench/model_fit.py): make bench times mbpo's first steps, whose fits are small."""
    from baselines.mbpo import MBPO

    from .spec import build_config

    out = dict(rates)
    for fit in record.get("mbpo_fit", []):
        key = ("mbpo", fit["env"])
        extra = MBPO.fit_seconds_per_step(build_config("mbpo", fit["env"], 0, "paper"), float(fit["update_s"]))
        if key in out and extra:
            out[key] = 1 / (1 / out[key] + extra)
    return out


def model_fit_note(path: Path | None = None) -> str:
    """What the plan's mbpo rows rest on: the bench's rate with the fits at their cap, or without."""
    fits = read_record(path).get("mbpo_fit", [])
    if fits:
        return ("mbpo: the bench's steps/s with its model fits at their cap added on " +
                ", ".join(sorted(f["env"] for f in fits)) + " (make bench-plan), an upper bound early in a run")
    return ("mbpo: the bench's steps/s of its first steps only; its model fits grow with its buffer, so a long "
            "run costs several times more (make bench-plan times a fit)")


def rate_for(cfg: Config, rates: dict) -> tuple[float | None, str]:
    """The recorded steps/s that applies to `cfg`, or None with the reason: the bench record of
    its algorithm (mbpo-ref's own), else of its agent's algorithm, each as bench ran it: at the
    paper profile."""
    from baselines.registry import AGENTS

    from .spec import build_config

    why = AGENTS[cfg.agent].cost_unknown(cfg) if cfg.agent in AGENTS else ""
    if why:
        return None, why
    keys = COST_KEYS + AGENT_COST_KEYS.get(cfg.agent, ())
    names = list(dict.fromkeys((cfg.algo, cfg.agent)))
    for name in names:
        sps = rates.get((name, cfg.env))
        if sps is None:
            continue
        reference = build_config(name, cfg.env, 0, "paper")
        differ = [k for k in keys if getattr(cfg, k) != getattr(reference, k)]
        if differ:
            return None, f"bench ran {name}'s paper settings, this run changes {', '.join(differ)}"
        return sps, ""
    return None, f"no bench record for {' or '.join(names)} on {cfg.env}"


def core_seconds(cfg: Config, sps: float) -> float:
    """Training time of one run: its learning steps at the recorded rate (warm-up steps cost little)."""
    return max(0, cfg.total_steps - cfg.warmup_steps) / sps


def plan_rows(configs: list[Config], rates: dict) -> list[dict]:
    """Per algorithm: runs, steps, core-hours of the runs with a rate, and why the others have none."""
    rows: dict[str, dict] = {}
    for cfg in configs:
        row = rows.setdefault(cfg.algo, {"algo": cfg.algo, "runs": 0, "steps": 0, "core_hours": 0.0,
                                         "unknown": []})
        row["runs"] += 1
        row["steps"] += cfg.total_steps
        sps, why = rate_for(cfg, rates)
        if sps is None:
            row["unknown"].append(why)
        else:
            row["core_hours"] += core_seconds(cfg, sps) / 3600
    return list(rows.values())


COST_COLUMNS = ["algo", "env", "core_hours_a_run"]


def run_costs(configs: list[Config], rates: dict) -> list[dict]:
    """Per (algorithm, task): the core-hours of one run by the bench's rate, blank without one: what a
    figure names beside a curve it has no run of (analysis.load.read_costs)."""
    rows = {}
    for cfg in configs:
        sps, _ = rate_for(cfg, rates)
        rows.setdefault((cfg.algo, cfg.env), {"algo": cfg.algo, "env": cfg.env,
                                              "core_hours_a_run": core_seconds(cfg, sps) / 3600 if sps else None})
    return list(rows.values())


def write_costs(path: Path, rows: list[dict]) -> None:
    """`run_costs` rows into the CSV at `path`, in place of its rows of the same (algorithm, task) and
    beside the others, so the plans of several grids share one file."""
    import csv

    from mave.runlog import write_table
    new = {(r["algo"], r["env"]) for r in rows}
    kept = []
    if path.exists():
        with open(path, newline="") as f:
            kept = [r for r in csv.DictReader(f) if (r["algo"], r["env"]) not in new]
    write_table(path, COST_COLUMNS, kept + rows)


def run_hours(configs: list[Config], rates: dict) -> list[tuple[float, Config]]:
    """(core-hours, config) of each run that has a rate."""
    return [(core_seconds(c, sps) / 3600, c) for c in configs for sps in [rate_for(c, rates)[0]] if sps]


def longest_run(priced: list[tuple[float, Config]]) -> tuple[float, Config] | None:
    """The longest of `run_hours`' runs: no sweep ends before it."""
    return max(priced, key=lambda x: x[0]) if priced else None


def buffer_bytes(cfg: Config, obs_dim: int, act_dim: int) -> int:
    """The memory of a run's transitions: its replay buffer and what its agent holds beside it
    (MBPO's model buffer), float32 rows of s, a, r, s', not_done (mave/buffer.py)."""
    from baselines.registry import AGENTS

    rows = min(cfg.buffer_size, cfg.total_steps)
    rows += AGENTS[cfg.agent].extra_buffer_rows(cfg) if cfg.agent in AGENTS else 0
    return rows * (2 * obs_dim + act_dim + 2) * 4


def largest_buffer(configs: list[Config]) -> tuple[int, Config] | None:
    """The run whose transitions take the most memory, and their bytes."""
    from mave.envs import dims_of

    dims: dict = {}
    sized = []
    for c in configs:
        key = (c.env, repr(sorted(c.env_kwargs.items())))
        if key not in dims:
            dims[key] = dims_of(c)
        sized.append((buffer_bytes(c, *dims[key]), c))
    return max(sized, key=lambda x: x[0]) if sized else None


def walltime_text(priced: list[tuple[float, Config]], walltime: str) -> str:
    """Whether `run_hours`' runs fit one batch job, and what happens to one that does not."""
    from .cluster import walltime_hours

    limit = walltime_hours(walltime)
    over = [c for h, c in priced if h > limit]
    text = (f"on Slurm (--cluster-walltime {walltime}, {limit:g} h): {len(over)} of the {len(priced)} priced runs "
            f"take longer than one job")
    if over:
        text += (". A job's workers retire shortly before its wall time and a new job replaces it "
                 "(sweeps/cluster.py); a run cut there resumes on another worker from its last checkpoint "
                 f"(every {over[0].checkpoint_every:,} steps), so it loses at most those steps and no row")
    return text


def plan_text(configs: list[Config], jobs: int, rates: dict, walltime: str | None = None) -> str:
    """make plan's table and totals: core-hours per algorithm, wall time, the longest run, memory."""
    rows = plan_rows(configs, rates)
    lines = [f"{'algorithm':<18} {'runs':>5} {'env steps':>13} {'core-hours':>11} {'no estimate':>12}"]
    for r in rows:
        why = f"  ({'; '.join(sorted(set(r['unknown'])))})" if r["unknown"] else ""
        lines.append(f"{r['algo']:<18} {r['runs']:>5} {r['steps']:>13,} {r['core_hours']:>11.1f} "
                     f"{len(r['unknown']):>12}{why}")
    known, missing = totals(rows)
    priced = run_hours(configs, rates)
    longest = longest_run(priced)
    wall = max(known / jobs, longest[0] if longest else 0.0)
    total = f"total: {known:.1f} core-hours, {wall:.1f} h of wall time on {jobs} cores"
    if missing:
        total += f", for the {sum(r['runs'] for r in rows) - missing} runs with a bench record; " \
                 f"{missing} runs have none, so the real total is larger"
    lines.append(total + ". Training only: evaluation adds 15-60% (docs/BENCHMARKS.md)")
    if longest:
        lines.append(f"longest run: {longest[0]:.1f} core-hours ({longest[1].algo} on {longest[1].env}); "
                     "the wall time is at least that, whatever the cores")
    biggest = largest_buffer(configs)
    if biggest:
        lines.append(f"memory: a run's transitions take up to {biggest[0] / 1e9:.2f} GB ({biggest[1].algo} on "
                     f"{biggest[1].env}); each of {jobs} parallel runs holds its own")
    if walltime:
        lines.append(walltime_text(priced, walltime))
    return "\n".join(lines)


def totals(rows: list[dict]) -> tuple[float, int]:
    """Core-hours of `plan_rows`' runs that have a bench rate, and how many runs have none."""
    return sum(r["core_hours"] for r in rows), sum(len(r["unknown"]) for r in rows)


def summary_line(configs: list[Config], jobs: int | None) -> str:
    """One line for a sweep's start: the totals of `plan_rows`."""
    known, missing = totals(plan_rows(configs, recorded_rates()))
    text = f"planned: {sum(c.total_steps for c in configs):,} env steps"
    if missing == len(configs):  # a total of 0.0 core-hours would read as "free"
        return text + f"; none of the {missing} runs has a bench record, so no time estimate (see make plan)"
    text += f", {known:.1f} core-hours from make bench"
    if jobs:
        text += f" ({known / jobs:.1f} h on {jobs} cores)"
    if missing:
        text += f"; {missing} of {len(configs)} runs have no bench record (see make plan)"
    return text

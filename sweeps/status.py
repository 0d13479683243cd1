"""`mave status`: what a sweep has done, from the run folders alone; it never trains.

A run folder is complete (DONE), failed (error.txt), partial (a heartbeat, eval.csv or checkpoint,
with its last step), or, where a grid is named, missing.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from analysis.load import last_row
from mave import runlog


@dataclass
class RunState:
    algo: str
    env: str
    seed: int
    state: str  # complete | partial | failed | missing
    step: int | None = None
    total: int | None = None
    error: str = ""
    wall_s: float = 0.0
    sps: float | None = None
    last_eval: tuple[int, float] | None = None  # (step, mean return) of its last evaluation


def partial_words(r: RunState) -> str:
    """A partial run's progress for a note: its step, its last evaluation and its steps/s."""
    words = f"seed {r.seed} at {r.step if r.step is not None else '?'}/{r.total or '?'}"
    extra = ([f"last return {r.last_eval[1]:,.0f} at {r.last_eval[0]:,}"] if r.last_eval else []) \
        + ([f"{r.sps:.3g} steps/s"] if r.sps else [])
    return words + (f" ({', '.join(extra)})" if extra else "")


def last_evaluation(folder: Path) -> tuple[int, float, float] | None:
    """(step, wall time, mean return) of a run's last row in eval.csv, or None before its first."""
    row = last_row(folder / "eval.csv")
    try:
        return int(row["step"]), float(row["wall_time_s"] or 0), float(row["return_mean"])
    except (TypeError, ValueError, KeyError):  # TypeError: no row, or a cut-off last line (None fields)
        return None


def read_run(folder: Path, algo: str, env: str, seed: int) -> RunState:
    beat = runlog.read_heartbeat(folder) or {}
    last = last_evaluation(folder)
    step, wall = beat.get("step"), float(beat.get("wall_time_s") or 0)
    if step is None and last:
        step, wall = last[0], last[1]
    total = beat.get("total_steps")
    if total is None:
        cfg = runlog.read_config(folder)  # None without a config.json
        total = cfg.get("total_steps") if cfg else None
    run = RunState(algo, env, seed, "partial", step, total, wall_s=wall, sps=beat.get("sps"),
                   last_eval=(last[0], last[2]) if last else None)
    if runlog.is_done(folder):
        done = json.loads((folder / "DONE").read_text() or "{}")
        run.state, run.step = "complete", done.get("steps", step)
        run.wall_s = float(done.get("wall_time_s", wall) or wall)
    elif (folder / "error.txt").exists():
        lines = [x for x in (folder / "error.txt").read_text().splitlines() if x.strip()]
        run.state, run.error = "failed", (lines[-1] if lines else "error.txt is empty")
    return run


def scan(results: Path, profile: str) -> list[RunState]:
    """Every run folder, in the layout of docs/USAGE.md "What a run writes", under RESULTS/<profile>/."""
    runs = []
    for folder in sorted(Path(results, profile).glob("*/*/seed_*")):
        if not folder.is_dir():
            continue
        algo, env, seed = folder.parent.parent.name, folder.parent.name, folder.name[len("seed_"):]
        if seed.isdigit():
            runs.append(read_run(folder, algo, env, int(seed)))
    return runs


def with_missing(runs: list[RunState], expected: list[tuple[str, str, int, int]]) -> list[RunState]:
    """`runs` plus a missing entry for each expected (algo, env, seed, total_steps) with no folder."""
    have = {(r.algo, r.env, r.seed) for r in runs}
    return runs + [RunState(a, e, s, "missing", None, total) for a, e, s, total in expected
                   if (a, e, s) not in have]


def measured_walls(runs: list[RunState]) -> dict[tuple[str, str, int], float]:
    """(algo, env, total steps) -> mean wall time of its complete runs: what one more such run
    costs here, evaluation and a neighbour included, which a bench rate taken early in a run and
    alone leaves out (mbpo's model fits grow with its buffer)."""
    walls: dict[tuple[str, str, int], list[float]] = {}
    for r in runs:
        if r.state == "complete" and r.wall_s > 0 and r.total:
            walls.setdefault((r.algo, r.env, r.total), []).append(r.wall_s)
    return {k: sum(v) / len(v) for k, v in walls.items()}


def table(runs: list[RunState], rates: dict | None = None, configs: dict | None = None) -> str:
    """One row per (algorithm, task), then a total line in core-hours spent and left: a missing
    run left at its arm's complete runs' mean wall time where there are some, else at the bench's
    rate; a partial or failed one at its own last rate."""
    from .cost import core_seconds, rate_for

    groups: dict[tuple[str, str], list[RunState]] = {}
    for r in runs:
        groups.setdefault((r.algo, r.env), []).append(r)
    wa = max([18, *(len(a) + 1 for a, _ in groups)])  # columns as wide as the longest name
    we = max([16, *(len(e) + 1 for _, e in groups)])
    lines = [f"{'algorithm':<{wa}} {'task':<{we}} {'complete':>8} {'partial':>8} {'failed':>7} {'missing':>8}  details"]
    spent = left = 0.0
    unknown = by_runs = by_rates = 0
    walls = measured_walls(runs)
    for (algo, env), group in sorted(groups.items()):
        count = {s: sum(r.state == s for r in group) for s in ("complete", "partial", "failed", "missing")}
        details = [partial_words(r) for r in group if r.state == "partial"]
        details += [f"seed {r.seed} failed: {r.error}" for r in group if r.state == "failed"]
        lines.append(f"{algo:<{wa}} {env:<{we}} {count['complete']:>8} {count['partial']:>8} {count['failed']:>7} "
                     f"{count['missing']:>8}  {'; '.join(details)}")
        for r in group:
            spent += r.wall_s
            if r.state in ("complete",):
                continue
            if r.state in ("partial", "failed") and r.sps and r.total and r.step is not None:
                left += (r.total - r.step) / r.sps
            elif r.state == "missing" and (r.algo, r.env, r.total) in walls:
                left += walls[(r.algo, r.env, r.total)]
                by_runs += 1
            elif configs is not None and rates is not None and (r.algo, r.env, r.seed) in configs:
                cfg = configs[(r.algo, r.env, r.seed)]
                sps, _ = rate_for(cfg, rates)
                if sps:
                    left += core_seconds(cfg, sps)
                    by_rates += r.state == "missing"
                else:
                    unknown += 1
            else:
                unknown += 1
    total = f"total: {len(runs)} runs, {spent / 3600:.2f} core-hours spent, {left / 3600:.2f} core-hours left"
    priced = ([f"{by_runs} missing runs at their arm's complete runs' mean wall time"] if by_runs else []) + \
        ([f"{by_rates} at the bench's rates"] if by_rates else [])
    if priced:
        total += f" ({'; '.join(priced)})"
    if unknown:
        total += f" (not counting {unknown} runs with no rate to go by)"
    lines.append(total)
    return "\n".join(lines)

"""docs/CLAIMS.md's per-run and per-arm tables, and the commits the runs were trained at."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd

from .claims_registry import GRID, PROFILE
from .load import run_meta


def plateau_steps(run: pd.DataFrame, rise: float = 0.1) -> int:
    """The longest span of steps over which a run's best return so far did not rise by more than
    `rise` (10%) of the run's best: how long it sat on a plateau (PLATEAU_WORDS)."""
    steps, returns = run["step"].to_numpy(), run["return_mean"].to_numpy(float)
    tol = rise * max(abs(np.nanmax(returns)), 1.0)
    longest, start, best = 0, steps[0], returns[0]
    for step, ret in zip(steps[1:], returns[1:]):
        if ret > best + tol:  # a new best by more than the tolerance ends the span
            longest, start, best = max(longest, step - start), step, ret
    return int(max(longest, steps[-1] - start))


PLATEAU_WORDS = ("plateau: the longest span of steps over which the run's best evaluation so far rose by no more "
                 "than 10% of the run's best return; Q bias: the run's mean q_bias, min Q minus the discounted "
                 "Monte-Carlo return in return units, over its second half (claim 7's window)")


def run_table(df: pd.DataFrame, runs: pd.DataFrame, results: Path, profile: str = PROFILE) -> pd.DataFrame:
    """Per complete run of `profile`: final and best return, the step of the best, its plateau, the k
    it ended at, its Q bias over the second half, the actor's layout, its products' backend (mkl or onednn, both float32) and the
    commits it was trained at (config.json)."""
    rows = []
    for (algo, env, seed), run in df.groupby(["algo", "env", "seed"], sort=True):
        run = run.sort_values("step")
        best = run.loc[run["return_mean"].idxmax()]
        meta = run_meta(Path(results) / profile / algo / env / f"seed_{seed}") or {}
        one = runs[(runs["algo"] == algo) & (runs["env"] == env) & (runs["seed"] == seed)].iloc[0]
        rows.append({"task": env, "arm": algo, "seed": int(seed), "final return": f"{one['final_return']:,.0f}",
                     "best return": f"{best['return_mean']:,.0f}", "at step": f"{int(best['step']) // 1000}k",
                     "plateau (steps)": f"{plateau_steps(run) // 1000}k",
                     "k at the end": "" if np.isnan(one["k_end"]) else f"{one['k_end']:.2g}",
                     # a critic that diverged shows here by orders of magnitude, where the return alone does not say why
                     "Q bias (second half)": q_bias_cell(one["q_bias"]),
                     # runs from before the key existed built Appendix F's two nets
                     "actor": (meta.get("config") or {}).get("actor_trunk", "separate"),
                     # the products' backend the run started on and kept (MKL for runs from before the choice)
                     "products": (meta.get("matmul") or {}).get("backend", "mkl"),
                     "commit": run_commits(meta)})
    return pd.DataFrame(rows)


def q_bias_cell(q: float) -> str:
    """A run's Q bias for the table: whole above 10 in size, two digits below, blank where not logged."""
    return "" if np.isnan(q) else f"{q:,.0f}" if abs(q) >= 10 else f"{q:.2g}"


def run_commits(meta: dict) -> str:
    """The commit a run started at, then "+" each other commit a resume ran at (config.json's
    `resumes`), short: "ada5c83+75a3b71"."""
    commits = [str(meta.get("git_commit") or "")[:7]]
    for resume in meta.get("resumes") or []:
        commit = str(resume.get("git_commit") or "")[:7]
        if commit and commit not in commits:
            commits.append(commit)
    return "+".join(commits)


def commits_words(commits: list[str], root: Path = GRID.parents[2]) -> str:
    """Which commits the runs were trained at (one entry per run, run_commits's "a+b" where it
    resumed at others, "" where none was recorded: run_table's column), and whether mave/ or
    baselines/ changed between the first and the last of them (git log; "not known" without the
    history)."""
    known = sorted({c for run in commits for c in run.split("+") if c})
    words = f"{len(commits)} complete runs trained at {len(known)} commits"
    if "" in commits:
        words += f" ({commits.count('')} without one)"
    try:
        ordered = subprocess.run(["git", "log", "--format=%H", "--reverse", "--no-walk=sorted", *known], cwd=root,
                                 capture_output=True, text=True, check=True).stdout.split()
        first, last = ordered[0], ordered[-1]
        touched = subprocess.run(["git", "log", "--format=%h", f"{first}..{last}", "--", "mave", "baselines"],
                                 cwd=root, capture_output=True, text=True, check=True).stdout.split()
        words += (f", from {first[:7]} to {last[:7]}; {len(touched)} commits between them change mave/ or "
                  "baselines/. tests/test_numbers.py checks that short runs of sac (compiled) and mave (eager) "
                  "on Hopper-v5 still give the values recorded before the speed changes, on each kind of CPU "
                  "with numbers of its own (vendor, family and instruction set; skipped on others): it guards "
                  "changes meant to leave numbers alone, not a change of an algorithm's reading, which the runs' "
                  "config.json would show")
    except (subprocess.CalledProcessError, OSError, IndexError):
        words += "; the order of the commits is not known without the repository's history"
    return words


def arm_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per task and arm: complete runs, their mean final return, their mean k at the last
    evaluation (`mave`'s literal k is near 0 at this budget), and the mean over runs of the
    largest policy std each run logged (a std that runs away leaves nearly every action clipped);
    blank for an arm without k or std. `runs` is per_run of the complete runs."""
    std_col = "mean of each run's largest policy std"
    out = runs.groupby(["env", "algo"]).agg(**{"complete runs": ("seed", "nunique"),
                                               "mean final return": ("final_return", "mean"),
                                               "k at the end": ("k_end", "mean"),
                                               std_col: ("std_max", "mean")}).reset_index()
    out["mean final return"] = out["mean final return"].map(lambda v: f"{v:,.0f}")
    for col, spec in (("k at the end", ".2g"), (std_col, ".3g")):
        out[col] = out[col].map(lambda v, spec=spec: "" if np.isnan(v) else format(v, spec))
    return out



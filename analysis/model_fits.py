"""What an MBPO run's model and rollouts did, per window of env steps, from the model_fits.csv it
writes at each model fit (baselines/mbpo.py `take_logs`) and its eval.csv; no torch.

The quantities are those the authors' code logs of a fit and of its rollouts (mbpo/algorithms/
mbpo.py: the elites' holdout loss, the rollout length, the model buffer): the first place to look
when an MBPO run falls short of its published curve.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .load import run_identity, run_state

FILE = "model_fits.csv"
# baselines/mbpo.py's FIT_COLUMNS; tests/test_analysis.py checks the two agree
COLUMNS = ["step", "epoch", "real_rows", "holdout_rows", "epochs", "updates", "elite_holdout_mse",
           "rollout_length", "rollouts", "model_steps", "alive_at_end", "model_buffer", "model_buffer_capacity"]


def read_fits(results: Path, profile: str) -> pd.DataFrame:
    """Every run's model_fits.csv rows below `results` (finished or not), with algo, env, seed and
    status; ValueError naming a file whose columns are not COLUMNS."""
    frames = []
    for path in sorted(Path(results).rglob(FILE)):
        ident = run_identity(path, results)
        if ident is None or ident[0] != profile:
            continue
        df = pd.read_csv(path)
        if list(df.columns) != COLUMNS:
            raise ValueError(f"{path}: columns are not model_fits.csv's ({', '.join(COLUMNS)})")
        frames.append(df.assign(algo=ident[1], env=ident[2], seed=ident[3], status=run_state(path.parent)))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(
        columns=[*COLUMNS, "algo", "env", "seed", "status"])


def internals_table(fits: pd.DataFrame, evals: pd.DataFrame, window: int = 10_000) -> pd.DataFrame:
    """Per run and window of `window` env steps that holds a fit: the fits made, the elites' mean
    holdout MSE, the rollout lengths, the share of rollouts the termination rule let run to their
    end, imagined steps per fit, the model buffer at the window's last fit; and from eval.csv over
    the same window the mean return, q_bias and the model's one-step state error on evaluation
    episodes. `evals` is load_runs' frame; a fit after the run's last evaluation is left out."""
    rows = []
    for (algo, env, seed), run in fits.groupby(["algo", "env", "seed"], sort=True):
        ev = evals[(evals["algo"] == algo) & (evals["env"] == env) & (evals["seed"] == seed)]
        # rows past the last evaluation come from a go that a resume discarded (rewritten as the
        # run passes their steps again), or from steps not yet evaluated
        run = run[run["step"] <= (ev["step"].max() if len(ev) else -1)]
        for start, part in run.groupby((run["step"] - 1) // window * window, sort=True):
            near = ev[(ev["step"] > start) & (ev["step"] <= start + window)]
            lengths = sorted(part["rollout_length"].unique())
            rows.append({
                "algo": algo, "env": env, "seed": int(seed),
                "steps": f"{start / 1000:.0f}k-{(start + window) / 1000:.0f}k", "fits": len(part),
                "elite holdout MSE": f"{part['elite_holdout_mse'].mean():.4f}",
                "rollout length": str(lengths[0]) if len(lengths) == 1 else f"{lengths[0]}-{lengths[-1]}",
                "rollouts run to the end": f"{(part['alive_at_end'] / part['rollouts']).mean():.1%}",
                "imagined steps a fit": f"{part['model_steps'].mean():,.0f}",
                "model buffer": f"{int(part['model_buffer'].iloc[-1]):,}",
                "return": number(near["return_mean"], "{:,.0f}"),
                "q_bias": number(near["q_bias"], "{:,.0f}"),
                "one-step state MSE": number(near["model_state_mse"], "{:.4f}"),
            })
    return pd.DataFrame(rows)


def number(values: pd.Series, form: str) -> str:
    """The mean of `values` in `form`, or "" where none is a number."""
    mean = values.mean()
    return "" if np.isnan(mean) else form.format(mean)

"""Where the clipped Normal's means sit, per run, from the std_forces.csv a run writes at each
checkpoint (`record_std_forces`, mave/std_forces.py) or `mave std-forces` writes; no torch.

One row per complete run with the file: its checkpoints, the action whose mean is at a bound
(|tanh| > 0.99) at the largest share of the sampled states at the last checkpoint, the share of all
state-action means at a bound there, and at how many checkpoints one action's mean is at a bound at
(nearly) every state: the pattern CLAIMS.md's reading asks about in MAVE's stalled runs.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .load import run_identity, run_state

FILE = "std_forces.csv"
# mave/std_forces.py's STD_COLUMNS; tests/test_claims.py checks the two agree
COLUMNS = ["dim", "states", "mean_saturated", "std_mean", "std_median", "clipped_share", "q_push",
           "q_push_up_share", "entropy_push", "step"]
PINNED = 0.99  # one action at a bound at this share of states or more counts as pinned there


def read_forces(results: Path, profile: str) -> pd.DataFrame:
    """Every complete run's std_forces.csv rows below `results`, with algo, env and seed; ValueError
    naming a file whose columns are not COLUMNS."""
    frames = []
    for path in sorted(Path(results).rglob(FILE)):
        ident = run_identity(path, results)
        if ident is None or ident[0] != profile or run_state(path.parent) != "complete":
            continue
        df = pd.read_csv(path, dtype={"dim": str})
        if list(df.columns) != COLUMNS:
            raise ValueError(f"{path}: columns are not std_forces.csv's ({', '.join(COLUMNS)})")
        frames.append(df.assign(algo=ident[1], env=ident[2], seed=ident[3]))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=[*COLUMNS, "algo", "env", "seed"])


def span(first: int, last: int) -> str:
    return f"{last / 1000:.0f}k" if round(first, -3) == round(last, -3) else f"{first / 1000:.0f}k-{last / 1000:.0f}k"


def bound_table(forces: pd.DataFrame, finals: pd.DataFrame) -> pd.DataFrame:
    """Per run (env, algo, seed): checkpoints read, the most-bound action at the last one and its
    share of states, all means' share there, and the checkpoints where one action is pinned
    (share >= PINNED). `finals` has env, algo, seed and final_return."""
    rows = []
    for (env, algo, seed), run in forces.groupby(["env", "algo", "seed"], sort=True):
        dims = run[run["dim"] != "all"]
        top = dims.groupby("step")["mean_saturated"].max()  # per checkpoint, the most-bound action
        end = top.index.max()
        last = dims[dims["step"] == end]
        worst = last.loc[last["mean_saturated"].idxmax()]
        everything = run[(run["dim"] == "all") & (run["step"] == end)]["mean_saturated"]
        final = finals[(finals["env"] == env) & (finals["algo"] == algo) & (finals["seed"] == seed)]["final_return"]
        rows.append({"env": env, "algo": algo, "seed": int(seed),
                     "final return": f"{final.iloc[0]:,.0f}" if len(final) else "",
                     "checkpoints": f"{len(top)} ({span(top.index.min(), end)})",
                     "most-bound action, last checkpoint": f"{worst['dim']}: {worst['mean_saturated']:.0%}",
                     "all means at a bound, last": f"{everything.iloc[0]:.0%}" if len(everything) else "",
                     "checkpoints with one action pinned": f"{int((top >= PINNED).sum())} of {len(top)}"})
    return pd.DataFrame(rows)

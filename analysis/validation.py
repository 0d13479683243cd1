"""docs/VALIDATION.md: our implementations against Stable-Baselines3's, from the validate runs."""
from __future__ import annotations

import argparse
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from . import stats
from .load import load_runs
from .report import markdown

PAIRS = [("sac", "sb3-sac"), ("td3", "sb3-td3")]


def difference_ci(x: np.ndarray, y: np.ndarray, reps: int = stats.BOOTSTRAP_REPS, seed: int = 0):
    """95% percentile bootstrap interval of mean(x) - mean(y), runs resampled within each side."""
    rng = np.random.default_rng(seed)
    diffs = [x[rng.integers(0, len(x), len(x))].mean() - y[rng.integers(0, len(y), len(y))].mean()
             for _ in range(reps)]
    return tuple(float(v) for v in np.percentile(diffs, [2.5, 97.5]))


def comparison(finals: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for env in sorted(finals["env"].unique()):
        here = finals[finals["env"] == env]
        for ours, theirs in PAIRS:
            x = here[here["algo"] == ours]["final_return"].to_numpy()
            y = here[here["algo"] == theirs]["final_return"].to_numpy()
            if len(x) == 0 or len(y) == 0:
                continue
            lo, hi = difference_ci(x, y)
            verdict = "ours lower" if hi < 0 else ("ours higher" if lo > 0 else "no difference beyond noise")
            rows.append({"env": env, "ours": ours, "sb3": theirs, "runs": f"{len(x)} / {len(y)}",
                         "ours_mean": x.mean(), "sb3_mean": y.mean(), "diff_ci_low": lo,
                         "diff_ci_high": hi, "verdict": verdict})
    return pd.DataFrame(rows)


def speed(df: pd.DataFrame) -> pd.DataFrame:
    """Median training steps per second after warm-up, per algorithm and task."""
    trained = df[df["critic_loss"].notna()]
    return trained.groupby(["env", "algo"])["sps"].median().rename("median_sps").reset_index()


def write(results: Path, out: Path, command: str) -> str:
    df = load_runs(results, "validate")
    finals = stats.final_returns(df)
    text = "\n".join([
        "# Validation against Stable-Baselines3", "",
        f"Made by `{command}` on a {platform.machine()} machine with 2 cores, one torch thread a run.",
        "Our `sac` (squashed policy, as SB3's) and `td3` against SB3's own SAC and TD3 with the same",
        "hyperparameters (Table 1: alpha 0.1 fixed, noise 0.2, batch 256, 256x256, lr 3e-4, tau",
        "0.005, the same warm-up) and the same evaluation code. Final return: the mean of a run's last",
        "10% of evaluations. The interval is a 95% bootstrap interval of the difference of means.", "",
        markdown(comparison(finals)), "",
        "With 3 seeds at 10k steps the intervals are wide: this check rules out gross errors "
        "(a wrong sign, a broken target), not differences of a few percent.", "",
        "## Per algorithm", "", markdown(stats.summary_table(finals)), "",
        "## Training speed (median steps/s over the evaluation intervals)", "",
        "The sweep runs two jobs at a time, so each number depends on what ran beside it and on "
        "anything else on the machine; `make bench` is the place for a fair comparison.", "",
        markdown(speed(df)), ""])
    out.write_text(text)
    return text


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m analysis.validation")
    p.add_argument("--results", default="results")
    p.add_argument("--out", default="docs/VALIDATION.md")
    p.add_argument("--command", default="make validate")
    args = p.parse_args(argv)
    print(write(Path(args.results), Path(args.out), args.command))


if __name__ == "__main__":
    main()

"""Statistics the paper lacks: final returns with IQM and stratified-bootstrap intervals.

The estimators are rliable's (Agarwal et al., 2021), written out in numpy: rliable 1.2.0 cannot
be imported beside pandas 3 (its dependency arch 7.2.0 fails at import).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

BOOTSTRAP_REPS = 2000


def final_returns(df: pd.DataFrame, window: float = 0.1) -> pd.DataFrame:
    """Per run: the mean return over its last `window` fraction of evaluations (at least one)."""
    rows = []
    for (profile, algo, env, seed), run in df.groupby(["profile", "algo", "env", "seed"], sort=True):
        run = run.sort_values("step")
        n = max(1, int(np.ceil(window * len(run))))
        rows.append({"profile": profile, "algo": algo, "env": env, "seed": seed,
                     "final_return": float(run["return_mean"].iloc[-n:].mean()),
                     "last_step": int(run["step"].iloc[-1]), "evaluations": len(run)})
    return pd.DataFrame(rows, columns=["profile", "algo", "env", "seed", "final_return",
                                       "last_step", "evaluations"])


def iqm(x: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of the scores (rliable's IQM)."""
    x = np.sort(np.asarray(x, dtype=float))
    n = len(x)
    if n == 0:
        return float("nan")
    # fractional trimming, as rliable's scipy.stats.trim_mean(x, 0.25) rounds down
    cut = int(0.25 * n)
    return float(x[cut:n - cut].mean())


def stratified_bootstrap_ci(groups: list[np.ndarray], statistic, reps: int = BOOTSTRAP_REPS,
                            seed: int = 0, level: float = 0.95) -> tuple[float, float]:
    """Percentile interval of `statistic(groups)` with each group (task) resampled on its own."""
    rng = np.random.default_rng(seed)
    values = []
    for _ in range(reps):
        sample = [g[rng.integers(0, len(g), len(g))] for g in groups]
        values.append(statistic(sample))
    lo, hi = np.percentile(values, [50 * (1 - level), 100 - 50 * (1 - level)])
    return float(lo), float(hi)


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + P(X = Y)/2 over all run pairs: the Mann-Whitney U statistic over n m."""
    x, y = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
    return float(((x > y) + 0.5 * (x == y)).mean())


def summary_table(finals: pd.DataFrame) -> pd.DataFrame:
    """Per task and algorithm: runs, mean, sd, IQM, and 95% bootstrap intervals of mean and IQM."""
    rows = []
    for (env, algo), g in finals.groupby(["env", "algo"], sort=True):
        x = g["final_return"].to_numpy()
        mean_ci = stratified_bootstrap_ci([x], lambda s: s[0].mean())
        iqm_ci = stratified_bootstrap_ci([x], lambda s: iqm(s[0]))
        rows.append({"env": env, "algo": algo, "runs": len(x), "mean": x.mean(),
                     "sd": x.std(ddof=1) if len(x) > 1 else float("nan"),
                     "mean_ci_low": mean_ci[0], "mean_ci_high": mean_ci[1],
                     "iqm": iqm(x), "iqm_ci_low": iqm_ci[0], "iqm_ci_high": iqm_ci[1]})
    return pd.DataFrame(rows)


def normalised(finals: pd.DataFrame) -> pd.DataFrame:
    """Scores mapped per task onto [0, 1] by the lowest and highest final return of any run there.

    The paper gives no random or expert reference scores, so the reference is the data itself:
    an aggregate says how algorithms rank against each other, not against a fixed yardstick.
    """
    out = finals.copy()
    lo = out.groupby("env")["final_return"].transform("min")
    hi = out.groupby("env")["final_return"].transform("max")
    span = (hi - lo).where(hi > lo, 1.0)
    out["score"] = (out["final_return"] - lo) / span
    return out


def aggregate_table(finals: pd.DataFrame) -> pd.DataFrame:
    """Across tasks on normalised scores: mean and IQM with task-stratified 95% intervals."""
    scores = normalised(finals)
    rows = []
    for algo, g in scores.groupby("algo", sort=True):
        groups = [t["score"].to_numpy() for _, t in g.groupby("env")]
        pooled = lambda s: np.concatenate(s)  # noqa: E731
        rows.append({"algo": algo, "tasks": len(groups), "runs": len(g),
                     "mean": pooled(groups).mean(),
                     "mean_ci": stratified_bootstrap_ci(groups, lambda s: pooled(s).mean()),
                     "iqm": iqm(pooled(groups)),
                     "iqm_ci": stratified_bootstrap_ci(groups, lambda s: iqm(pooled(s)))})
    return pd.DataFrame(rows)


def improvement_table(finals: pd.DataFrame, reference: str = "mave") -> pd.DataFrame:
    """P(reference > baseline), averaged over the tasks both ran, with a stratified interval."""
    rows = []
    ref = finals[finals["algo"] == reference]
    for algo in sorted(set(finals["algo"]) - {reference}):
        other = finals[finals["algo"] == algo]
        tasks = sorted(set(ref["env"]) & set(other["env"]))
        if not tasks:
            continue
        pairs = [(ref[ref["env"] == t]["final_return"].to_numpy(),
                  other[other["env"] == t]["final_return"].to_numpy()) for t in tasks]
        point = np.mean([probability_of_improvement(x, y) for x, y in pairs])
        rng = np.random.default_rng(0)
        boot = [np.mean([probability_of_improvement(x[rng.integers(0, len(x), len(x))],
                                                    y[rng.integers(0, len(y), len(y))])
                         for x, y in pairs]) for _ in range(BOOTSTRAP_REPS)]
        lo, hi = np.percentile(boot, [2.5, 97.5])
        rows.append({"reference": reference, "baseline": algo, "tasks": len(tasks),
                     "p_improvement": point, "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(rows)

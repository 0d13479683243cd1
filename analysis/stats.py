"""Statistics the paper lacks, as rliable (Agarwal et al., 2021) defines them, in numpy.

- Final return: a run's mean evaluation return over its last 10% of evaluations.
- Score matrices: runs x tasks, over the tasks every compared algorithm ran, normalised by fixed
  per-task reference scores (reference_scores.csv), so one algorithm's number never depends on
  what else is in the folder.
- Aggregate mean: the mean of per-task means; IQM: the trimmed mean of all runs' scores.
- Intervals: 95% percentile bootstrap, stratified by task (runs resampled within each task),
  50,000 resamples drawn at once, for the IQM and the aggregates across tasks; a task's mean gets
  Student's t interval; left blank, with the reason, below MIN_RUNS_INTERVAL runs.
- Verdicts on two arms (claims, validation, fidelity): Welch's t interval, which keeps its level
  with 3-5 runs an arm where the bootstrap's does not (welch_ci).
rliable 1.2.0 cannot be imported beside pandas 3 (its dependency arch 7.2.0 fails at import);
tests/test_analysis.py pins these estimators to numbers rliable itself produced.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import t as student_t

from .pages import plural

BOOTSTRAP_REPS = 50_000
MIN_RUNS_INTERVAL = 5  # fewer runs: an interval would be little more than the runs' own min and max
REFERENCE_SCORES = Path(__file__).resolve().parent / "reference_scores.csv"


def last_fraction_mean(values: pd.Series, window: float = 0.1) -> float:
    """The mean of a series' last `window` fraction of measured values (at least one), NaN without any:
    the final return's rule, for any column."""
    v = values.dropna()
    return float(v.iloc[-max(1, int(np.ceil(window * len(v)))):].mean()) if len(v) else np.nan


def final_returns(df: pd.DataFrame, window: float = 0.1) -> pd.DataFrame:
    """Per run: the mean return over its last `window` fraction of evaluations (at least one)."""
    rows = []
    for (profile, algo, env, seed), run in df.groupby(["profile", "algo", "env", "seed"], sort=True):
        run = run.sort_values("step")
        rows.append({"profile": profile, "algo": algo, "env": env, "seed": seed,
                     "final_return": last_fraction_mean(run["return_mean"], window),
                     "last_step": int(run["step"].iloc[-1]), "evaluations": len(run)})
    return pd.DataFrame(rows, columns=["profile", "algo", "env", "seed", "final_return",
                                       "last_step", "evaluations"])


AUC_WORDS = ("the area under a run's learning curve divided by its length: the trapezoid rule over its "
             "evaluations, so a run's time-weighted mean return (the harness's one definition).")


def curve_areas(df: pd.DataFrame) -> pd.DataFrame:
    """Per run: the area under its return curve divided by its length (AUC_WORDS)."""
    rows = []
    for (algo, env, seed), run in df.groupby(["algo", "env", "seed"], sort=True):
        run = run.sort_values("step")
        steps, returns = run["step"].to_numpy(float), run["return_mean"].to_numpy(float)
        span = steps[-1] - steps[0]
        area = np.trapezoid(returns, steps) / span if span > 0 else float(returns[0])
        rows.append({"algo": algo, "env": env, "seed": seed, "auc": float(area)})
    return pd.DataFrame(rows, columns=["algo", "env", "seed", "auc"])


def welch_parts(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float] | None:
    """(mean(x) - mean(y), its standard error, Welch-Satterthwaite's df), or None where there is no
    spread to scale by: an arm with one run, or every run of both arms alike."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if min(len(x), len(y)) < 2:
        return None
    vx, vy = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
    if vx + vy == 0:
        return None
    df = (vx + vy) ** 2 / (vx**2 / (len(x) - 1) + vy**2 / (len(y) - 1))
    return float(x.mean() - y.mean()), float(np.sqrt(vx + vy)), float(df)


def welch_ci(x: np.ndarray, y: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Welch's t interval of mean(x) - mean(y) (unequal variances, Welch-Satterthwaite df): the
    interval every verdict on two arms' means rests on; (nan, nan) where `welch_parts` has none.
    With 3-5 runs an arm a percentile bootstrap interval is too narrow (its nominal 5% of false
    verdicts is about 20% at 3 against 3 runs: tests/test_analysis.py), as Colas et al. (2019, "A
    Hitchhiker's Guide to Statistical Comparisons of RL Algorithms") found; Welch's keeps its level
    there, bimodal returns included."""
    parts = welch_parts(x, y)
    if parts is None:
        return float("nan"), float("nan")
    diff, se, df = parts
    half = student_t.ppf(0.5 + level / 2, df) * se
    return float(diff - half), float(diff + half)


def welch_p(x: np.ndarray, y: np.ndarray) -> float:
    """Welch's two-sided p-value for mean(x) = mean(y); nan where `welch_ci` gives no interval."""
    parts = welch_parts(x, y)
    if parts is None:
        return float("nan")
    diff, se, df = parts
    return float(2 * student_t.sf(abs(diff) / se, df))


def interim(runs: int, planned: int) -> str:
    """" (interim: 4 of 5 planned runs an arm)" for a verdict read before its planned runs, else "":
    a test is fixed at its planned runs, and one read as they come in and stopped once it decides
    would make more errors than its level."""
    return f" (interim: {runs} of {planned} planned runs an arm)" if runs < planned else ""


def holm(p: list[float]) -> list[float]:
    """Holm's step-down adjusted p-values for one family (nan: a test that could not run, counted
    in the family's size and never rejected)."""
    m = len(p)
    order = sorted(range(m), key=lambda i: (np.isnan(p[i]), p[i]))
    adjusted, running = [float("nan")] * m, 0.0
    for rank, i in enumerate(order):
        if np.isnan(p[i]):
            continue
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def welch_df_equal_arms(vx: float, vy: float, n: int) -> float:
    """Welch-Satterthwaite's df for two arms of n runs with sample variances vx and vy."""
    return (n - 1) * (vx + vy) ** 2 / (vx**2 + vy**2) if vx + vy > 0 else float(2 * n - 2)


def welch_power_at(vx: float, vy: float, diff: float, n: int, alpha: float) -> float:
    """The power of Welch's two-sided test at `alpha` with n runs an arm, if the true difference is
    `diff` and the arms' variances are vx and vy: the noncentral t at Welch's df (which is close to
    Welch's own power from about 10 runs an arm; `welch_power` simulates it at fewer)."""
    from scipy.stats import nct
    se = np.sqrt((vx + vy) / n)
    df = welch_df_equal_arms(vx, vy, n)
    crit, shift = student_t.ppf(1 - alpha / 2, df), abs(diff) / se
    return float(nct.sf(crit, df, shift) + nct.cdf(-crit, df, shift))


def equivalence_power_at(vx: float, vy: float, diff: float, bound: float, n: int, level: float = 0.90) -> float:
    """The chance that Welch's `level` interval of the difference lies inside +-bound with n runs an
    arm, if the true difference is `diff` and the variances are vx and vy, taken as known (a normal
    difference; the interval's own t width at Welch's df)."""
    from scipy.stats import norm
    se = np.sqrt((vx + vy) / n)
    half = student_t.ppf(0.5 + level / 2, welch_df_equal_arms(vx, vy, n)) * se
    return float(max(0.0, norm.cdf((bound - half - diff) / se) - norm.cdf((-bound + half - diff) / se)))


def runs_for_equivalence(x: np.ndarray, y: np.ndarray, bound: float, level: float = 0.90, power: float = 0.8,
                         most: int = 1000) -> int | None:
    """The fewest runs an arm at which the equivalence test (the `level` interval inside +-bound) says
    equivalent with probability `power`, if the true difference and variances are the measured ones;
    None where the measured difference is itself outside the margin, or beyond `most`."""
    vx, vy, diff = np.var(x, ddof=1), np.var(y, ddof=1), np.mean(x) - np.mean(y)
    if abs(diff) >= bound or np.isnan(vx + vy):
        return None
    return next((n for n in range(2, most + 1) if equivalence_power_at(vx, vy, diff, bound, n, level) >= power), None)


def runs_for_power(x: np.ndarray, y: np.ndarray, alpha: float, power: float = 0.8, most: int = 1000) -> int | None:
    """The fewest runs an arm at which Welch's test at `alpha` finds the difference with probability
    `power`, if the true difference and the arms' variances are what x and y measured (an assumption:
    the measured difference of a test that did not decide is a noisy guess); None for no difference,
    or beyond `most`."""
    vx, vy, diff = np.var(x, ddof=1), np.var(y, ddof=1), np.mean(x) - np.mean(y)
    if not diff or np.isnan(vx + vy):
        return None
    return next((n for n in range(2, most + 1) if welch_power_at(vx, vy, diff, n, alpha) >= power), None)


def welch_power(d: float, n: int, alpha: float, draws: np.ndarray) -> float:
    """The power of Welch's two-sided test at `alpha` for a true difference of d standard deviations
    between two arms of n runs each, normal with a common sd: the fraction of `draws` (a pair of
    (R, n) standard normal arrays, so every d is judged on the same samples) that it rejects."""
    x, y = draws
    y = y + d
    vx, vy = x.var(axis=1, ddof=1) / n, y.var(axis=1, ddof=1) / n
    t = np.abs(y.mean(axis=1) - x.mean(axis=1)) / np.sqrt(vx + vy)
    df = (vx + vy) ** 2 / (vx**2 / (n - 1) + vy**2 / (n - 1))
    return float(np.mean(t > student_t.ppf(1 - alpha / 2, df)))


def detectable_difference(n: int, alpha: float, power: float = 0.8, reps: int = 400_000,
                          seed: int = 0) -> float:
    """The difference, in units of the arms' common standard deviation, that Welch's two-sided test
    at `alpha` finds with probability `power` at n runs an arm: Monte Carlo over `reps` pairs of
    normal arms (Welch's df is itself random at a few runs, so the noncentral t's answer for
    Student's test is too small there), bisected to 0.01."""
    rng = np.random.default_rng(seed)
    draws = (rng.standard_normal((reps, n)), rng.standard_normal((reps, n)))
    lo, hi = 0.0, 20.0
    while hi - lo > 0.005:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if welch_power(mid, n, alpha, draws) < power else (lo, mid)
    return round((lo + hi) / 2, 2)


def t_ci(x: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Student's t interval of mean(x) (one sample: a paired change, a level)."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return float("nan"), float("nan")
    half = student_t.ppf(0.5 + level / 2, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
    return float(x.mean() - half), float(x.mean() + half)


def spread_ci(x: np.ndarray, y: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Brown-Forsythe's comparison of spread: Welch's interval of the difference of the two arms'
    mean absolute deviations from their own medians. The F interval on the variance ratio is exact
    only for normal returns and gives up to a quarter false verdicts on bimodal ones (learned or
    stalled); this one keeps its level, at the price of little power with 3-5 runs."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return welch_ci(np.abs(x - np.median(x)), np.abs(y - np.median(y)), level)


def iqm(x: np.ndarray, axis: int | None = None):
    """Interquartile mean: the mean of the middle 50% of the scores, as scipy.stats.trim_mean(x,
    0.25) (rliable's IQM) cuts int(0.25 n) from each end; along `axis` for a batch of samples."""
    x = np.sort(np.asarray(x, dtype=float), axis=axis)
    if axis is None:
        x = x.ravel()
        axis = 0
    n = x.shape[axis]
    if n == 0:
        return float("nan")
    cut = int(0.25 * n)
    out = np.take(x, np.arange(cut, n - cut), axis=axis).mean(axis=axis)
    return float(out) if np.ndim(out) == 0 else out


def stratified_bootstrap(groups: list[np.ndarray], statistic, reps: int = BOOTSTRAP_REPS,
                         seed: int = 0) -> np.ndarray:
    """`statistic` of `reps` resamples at once: each group (task) resampled with replacement on its
    own into a (reps, n_group) array; `statistic` maps that list to `reps` values."""
    rng = np.random.default_rng(seed)
    return statistic([g[rng.integers(0, len(g), (reps, len(g)))] for g in groups])


def percentile_interval(values: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    lo, hi = np.percentile(values, [50 * (1 - level), 100 - 50 * (1 - level)])
    return float(lo), float(hi)


def stratified_bootstrap_ci(groups: list[np.ndarray], statistic, reps: int = BOOTSTRAP_REPS,
                            seed: int = 0, level: float = 0.95) -> tuple[float, float]:
    """Percentile interval of a vectorised `statistic` (see stratified_bootstrap)."""
    return percentile_interval(stratified_bootstrap(groups, statistic, reps, seed), level)


def mean_of_task_means(samples: list[np.ndarray]) -> np.ndarray:
    """rliable's aggregate mean on a batch: per task the mean over runs, then the mean over tasks."""
    return np.mean([s.mean(-1) for s in samples], axis=0)


def pooled_iqm(samples: list[np.ndarray]) -> np.ndarray:
    """rliable's aggregate IQM on a batch: the IQM of every run's score on every task."""
    return iqm(np.concatenate(samples, axis=-1), axis=-1)


def probability_of_improvement(x: np.ndarray, y: np.ndarray):
    """P(X > Y) + P(X = Y)/2 over all run pairs: Mann-Whitney's U over n m (rliable's, one task);
    x and y may carry a leading batch axis."""
    x, y = np.asarray(x, dtype=float)[..., :, None], np.asarray(y, dtype=float)[..., None, :]
    out = ((x > y) + 0.5 * (x == y)).mean((-2, -1))
    return float(out) if np.ndim(out) == 0 else out


def mann_whitney_p(x: np.ndarray, y: np.ndarray) -> float:
    """The two-sided Mann-Whitney U test's p (exact where scipy can be): a rank test that one run far
    from the rest cannot move much, beside Welch's, which it can."""
    from scipy.stats import mannwhitneyu
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def too_few(*counts: int) -> str:
    """The reason an interval is left blank, or "" when every count is at least MIN_RUNS_INTERVAL."""
    low = min(counts) if counts else 0
    return f"blank: {low} {plural(low, 'run')} (< {MIN_RUNS_INTERVAL})" if low < MIN_RUNS_INTERVAL else ""


def summary_table(finals: pd.DataFrame) -> pd.DataFrame:
    """Per task and algorithm: complete runs, the range of their last steps, mean, sd, IQM, the
    mean's 95% Student t interval and the IQM's 95% percentile bootstrap (blank below MIN_RUNS_INTERVAL
    runs). The mean's bootstrap interval covered its mean in 85-89% of simulated 5-run arms, the
    t interval in 93-96%; the IQM has no such interval, so its bootstrap reads as narrow."""
    rows = []
    for (env, algo), g in finals.groupby(["env", "algo"], sort=True):
        x = g["final_return"].to_numpy()
        note = too_few(len(x))
        mean_ci = iqm_ci = (float("nan"), float("nan"))
        if not note:
            mean_ci = t_ci(x)
            iqm_ci = stratified_bootstrap_ci([x], lambda s: iqm(s[0], axis=-1))
        steps = g["last_step"]
        rows.append({"env": env, "algo": algo, "runs": len(x),
                     "last_steps": f"{steps.min()}" if steps.min() == steps.max() else f"{steps.min()}-{steps.max()}",
                     "mean": x.mean(), "sd": x.std(ddof=1) if len(x) > 1 else float("nan"),
                     "mean_ci_low": mean_ci[0], "mean_ci_high": mean_ci[1],
                     "iqm": iqm(x), "iqm_ci_low": iqm_ci[0], "iqm_ci_high": iqm_ci[1], "interval": note})
    return pd.DataFrame(rows)


def reference_scores(path: Path = REFERENCE_SCORES) -> pd.DataFrame:
    """Per task: the random policy's return (score 0) and a named reference's (score 1)."""
    return pd.read_csv(path, comment="#").set_index("env")


def normalised(finals: pd.DataFrame, refs: pd.DataFrame | None = None) -> pd.DataFrame:
    """Scores (return - random) / (reference - random) from the fixed table; tasks it lacks are
    left out."""
    refs = reference_scores() if refs is None else refs
    out = finals[finals["env"].isin(refs.index)].copy()
    lo = out["env"].map(refs["random"]).astype(float)
    hi = out["env"].map(refs["reference"]).astype(float)
    out["score"] = (out["final_return"] - lo) / (hi - lo)
    return out


def common_tasks(finals: pd.DataFrame) -> list[str]:
    """The tasks on which every algorithm in `finals` has a complete run."""
    per_algo = [set(g["env"]) for _, g in finals.groupby("algo")]
    return sorted(set.intersection(*per_algo)) if per_algo else []


def aggregate_table(finals: pd.DataFrame, refs: pd.DataFrame | None = None) -> tuple[pd.DataFrame, list[str]]:
    """Across the common tasks on normalised scores: mean of per-task means and IQM, each with a
    task-stratified 95% interval (blank where a task has fewer than MIN_RUNS_INTERVAL runs); and the tasks."""
    scores = normalised(finals, refs)
    tasks = common_tasks(scores)
    rows = []
    for algo, g in scores[scores["env"].isin(tasks)].groupby("algo", sort=True):
        groups = [t["score"].to_numpy() for _, t in g.groupby("env", sort=True)]
        note = too_few(*(len(x) for x in groups))
        row = {"algo": algo, "tasks": len(groups), "runs": len(g),
               "mean": float(np.mean([x.mean() for x in groups])),  # the mean of per-task means
               "mean_ci": (float("nan"), float("nan")), "iqm": iqm(np.concatenate(groups)),
               "iqm_ci": (float("nan"), float("nan")), "interval": note}
        if not note:
            row["mean_ci"] = stratified_bootstrap_ci(groups, mean_of_task_means)
            row["iqm_ci"] = stratified_bootstrap_ci(groups, pooled_iqm)
        rows.append(row)
    return pd.DataFrame(rows), tasks


def improvement_table(finals: pd.DataFrame, references=("mave-lin", "mave")) -> pd.DataFrame:
    """P(reference > baseline), the mean over the tasks both ran of the per-task probability,
    with a 95% interval resampling each side's runs within each task on its own."""
    rows = []
    for reference in references:
        ref = finals[finals["algo"] == reference]
        if ref.empty:
            continue
        for algo in sorted(set(finals["algo"]) - set(references)):
            other = finals[finals["algo"] == algo]
            tasks = sorted(set(ref["env"]) & set(other["env"]))
            if not tasks:
                continue
            pairs = [(ref[ref["env"] == t]["final_return"].to_numpy(),
                      other[other["env"] == t]["final_return"].to_numpy()) for t in tasks]
            point = float(np.mean([probability_of_improvement(x, y) for x, y in pairs]))
            note = too_few(*(n for x, y in pairs for n in (len(x), len(y))))
            lo = hi = float("nan")
            if not note:
                boot = np.mean([probability_of_improvement(*stratified_bootstrap([x, y], lambda s: s, seed=i))
                                for i, (x, y) in enumerate(pairs)], axis=0)
                lo, hi = percentile_interval(boot)
            rows.append({"reference": reference, "baseline": algo, "tasks": len(tasks),
                         "p_improvement": point, "ci_low": lo, "ci_high": hi, "interval": note})
    return pd.DataFrame(rows)

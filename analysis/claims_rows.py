"""One row of docs/CLAIMS.md a comparison: each claim's test on the runs, from complete runs' final
returns, spreads, levels, q_bias and model errors, with its interval, verdict and budget."""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import stats
from .claims_registry import DECIDED, Claim, MIN_RUNS_VERDICT, OFFLINE_TOLERANCE, PAPER_BUDGET, REPS, Verdict
from .pages import steps_words


def per_run(df: pd.DataFrame) -> pd.DataFrame:
    """Per complete run: final return, AUC, the return at the end of its on-line phase, mean q_bias
    over its second half, its last model errors and k, its largest policy std, and its length."""
    finals = stats.final_returns(df).set_index(["algo", "env", "seed"])
    areas = stats.curve_areas(df).set_index(["algo", "env", "seed"])
    rows = []
    for (algo, env, seed), run in df.groupby(["algo", "env", "seed"], sort=True):
        run = run.sort_values("step")
        online = run[run["phase"] == "online"]
        late = run[run["step"] > run["step"].max() / 2]
        last = lambda col: run[col].dropna().iloc[-1] if run[col].notna().any() else np.nan  # noqa: E731
        rows.append({"algo": algo, "env": env, "seed": seed,
                     "final_return": finals.loc[(algo, env, seed), "final_return"],
                     "first_return": run["return_mean"].iloc[0],  # before any learning: an untrained policy's
                     "auc": areas.loc[(algo, env, seed), "auc"],
                     "at_t1": stats.last_fraction_mean(online["return_mean"]),
                     "offline": bool((run["phase"] == "offline").any()),
                     "q_bias": late["q_bias"].dropna().mean() if late["q_bias"].notna().any() else np.nan,
                     # claim 7's other window and scale: the last 10% of the q_bias points; the returns
                     # over the second half, which q_bias is measured against
                     "q_bias_last": stats.last_fraction_mean(run["q_bias"]), "return_late": late["return_mean"].mean(),
                     "state_mse": last("model_state_mse"), "reward_mse": last("model_reward_mse"),
                     "k_end": last("k"), "std_max": run["policy_std"].max(),
                     "last_step": int(run["step"].max())})
    return pd.DataFrame(rows)


def values(runs: pd.DataFrame, algo: str, env: str, col: str) -> np.ndarray:
    x = runs[(runs["algo"] == algo) & (runs["env"] == env)][col].to_numpy(float)
    return x[~np.isnan(x)]


def interval(x: np.ndarray, y: np.ndarray | None = None, statistic=None) -> tuple[float, float, float]:
    """(point, low, high) of mean(x) - mean(y), or of `statistic` on x (and y)."""
    if statistic is None:
        statistic = (lambda s: s[0].mean(-1)) if y is None else (lambda s: s[0].mean(-1) - s[1].mean(-1))
    groups = [x] if y is None else [x, y]
    point = float(statistic([g[None, :] for g in groups])[0])
    lo, hi = stats.stratified_bootstrap_ci(groups, statistic, REPS)
    return point, lo, hi


def verdict(claim: Claim, direction: int, lo: float, hi: float) -> Verdict:
    """The verdict of an interval on a claim that says the difference has sign `direction`."""
    if claim.outcomes:
        up, down, neither = claim.outcomes
        return up if lo > 0 else down if hi < 0 else neither
    if direction * lo > 0 and direction * hi > 0:
        return Verdict.REPRODUCED
    if direction * lo < 0 and direction * hi < 0:
        return Verdict.CONTRADICTED
    return Verdict.UNDECIDED if claim.late else Verdict.NOT_SHOWN  # an interval across 0 shows nothing either way


def decided_by(claim: Claim, result: Verdict) -> str:
    """The budget that decides a row: this one where the test decided it, the paper's where a claim
    about late training is left open, more runs where an arm has too few to test."""
    if result == Verdict.TOO_FEW:
        return f"{MIN_RUNS_VERDICT} complete runs an arm at this budget"
    if not claim.late:
        return "this budget"
    if result in DECIDED:
        return "this budget (the paper's curves run 1M-3M steps)"
    return PAPER_BUDGET


def too_few(**counts: int) -> str | None:
    low = {name: n for name, n in counts.items() if n < MIN_RUNS_VERDICT}
    if not low:
        return None
    return "undecided: too few runs (" + ", ".join(f"{a} {n}" for a, n in low.items()) + f"; {MIN_RUNS_VERDICT} needed)"


def fmt(point: float, lo: float, hi: float) -> str:
    return f"{point:.0f} [{lo:.0f}, {hi:.0f}]" if abs(point) >= 10 else f"{point:.3g} [{lo:.3g}, {hi:.3g}]"


def budget_words(runs: pd.DataFrame) -> str:
    steps = runs["last_step"]
    return "no runs" if steps.empty else steps_words(steps.max())


def row(claim: Claim, env: str, arms: str, seeds: str, budget: str, final: str, auc: str, kind: Verdict,
        decides: str, test: str = "", said: str | None = None, **words) -> dict:
    """One comparison: its verdict's kind as its test decided it (`verdict kind`), and its words
    (`said`, the kind's own where it has no particulars)."""
    return {"_claim": claim.number, "claim": f"{claim.number}. {claim.text.format(**words)}",
            "where": claim.where, "task": env,
            "arms (complete runs)": f"{arms} ({seeds})", "budget": budget, "final return": final,
            "AUC": auc, "test (fixes the verdict)": test, "verdict": said or str(kind), "decided by": decides,
            "verdict kind": kind}


def named_interval(name: str, lo: float, hi: float) -> str:
    return f"{name} [{lo:.0f}, {hi:.0f}]" if max(abs(lo), abs(hi)) >= 10 else f"{name} [{lo:.3g}, {hi:.3g}]"


def compare(claim: Claim, runs: pd.DataFrame, env: str, first: str, second: str, **words) -> dict:
    """Arm `first` against arm `second` on final return and AUC; the verdict from the final return, on
    the side the claim gives (`claim.direction`). Where `first` is an ablation claimed below, the
    row says so if it never learned."""
    x, y = values(runs, first, env, "final_return"), values(runs, second, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{first: len(x), second: len(y)})
    if short:
        return row(claim, env, f"{first} - {second}", f"{len(x)} / {len(y)}", budget, "", "", Verdict.TOO_FEW,
                   decided_by(claim, Verdict.TOO_FEW), said=short, **words)
    final, auc = interval(x, y), interval(values(runs, first, env, "auc"), values(runs, second, env, "auc"))
    lo, hi = stats.welch_ci(x, y)
    head, result = f"{x.mean():.0f} vs {y.mean():.0f}: ", verdict(claim, claim.direction, lo, hi)
    return row(claim, env, f"{first} - {second}", f"{len(x)} / {len(y)}", budget, head + fmt(*final), fmt(*auc),
               result, decided_by(claim, result), named_interval("Welch", lo, hi),
               said=collapsed_words(runs, env, first, x, result) if claim.ablation else None, **words)


def collapsed_words(runs: pd.DataFrame, env: str, algo: str, finals: np.ndarray, result: Verdict) -> str | None:
    """The verdict's words where arm `algo` never learned: every run's final return at or below the
    task's untrained level, the highest first evaluation of any run on it in the record. A row
    decided by such an arm shows a collapse, not the effect its claim names."""
    untrained = runs.loc[runs["env"] == env, "first_return"].max()
    if not (finals <= untrained).all():
        return None
    return (f"{result} ({algo} never learned: every run ends at or below the untrained level of {untrained:.0f}, "
            "the task's highest first evaluation; a collapse, not the claimed effect)")


def mad(x: np.ndarray) -> float:
    """Mean absolute deviation from the median: the spread Brown-Forsythe's test compares."""
    return float(np.mean(np.abs(x - np.median(x))))


def spread(claim: Claim, runs: pd.DataFrame, env: str, a: str, b: str) -> dict:
    """Claim 2: the seed-to-seed spread of the final returns, a minus b, as the mean absolute
    deviation from each arm's median, the quantity Brown-Forsythe's interval tests (the sds shown too)."""
    x, y = values(runs, a, env, "final_return"), values(runs, b, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{a: len(x), b: len(y)})
    if short:
        return row(claim, env, f"spread {a} - {b}", f"{len(x)} / {len(y)}", budget, "", "", Verdict.TOO_FEW,
                   decided_by(claim, Verdict.TOO_FEW), said=short, b=b)
    mad_diff = lambda s: (np.abs(s[0] - np.median(s[0], -1, keepdims=True)).mean(-1)  # noqa: E731
                          - np.abs(s[1] - np.median(s[1], -1, keepdims=True)).mean(-1))
    final = interval(x, y, mad_diff)
    lo, hi = stats.spread_ci(x, y)
    result = verdict(claim, claim.direction, lo, hi)
    return row(claim, env, f"spread {a} - {b}", f"{len(x)} / {len(y)}", budget,
               f"mean |deviation from the median| {mad(x):.0f} vs {mad(y):.0f} (sd {x.std(ddof=1):.0f} vs "
               f"{y.std(ddof=1):.0f}): " + fmt(*final), "",
               result, decided_by(claim, result), named_interval("Brown-Forsythe", lo, hi), b=b)


def level(claim: Claim, runs: pd.DataFrame, env: str, algo: str, target: float) -> dict:
    """A number the paper gives at its budget (claims 3, 5b): what we measured; never decided here."""
    x = values(runs, algo, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    if len(x) == 0:
        return row(claim, env, algo, "0", budget, "not run", "", Verdict.NOT_RUN,
                   PAPER_BUDGET, said="undecided: not run", n=f"{target:,.0f}", task=env)
    measured = fmt(x.mean(), *stats.t_ci(x)) if len(x) >= MIN_RUNS_VERDICT else f"{x.mean():.0f} ({len(x)} runs)"
    # a return at 100k steps can neither confirm nor refute one the paper reports at 1M-3M
    return row(claim, env, algo, str(len(x)), budget, f"{measured}; the paper: {target:,.0f}", "",
               Verdict.UNDECIDED, PAPER_BUDGET, n=f"{target:,.0f}", task=env)


def offline_change(runs: pd.DataFrame, env: str, algo: str) -> tuple[pd.DataFrame, np.ndarray]:
    here = runs[(runs["algo"] == algo) & (runs["env"] == env) & runs["offline"]]
    return here, (here["final_return"] - here["at_t1"]).to_numpy(float)


def offline_keep(claim: Claim, runs: pd.DataFrame, env: str, algo: str, control: str | None = None) -> dict:
    """Claim 5: the final (off-line) return minus the return at the end of the on-line phase, paired
    per seed; kept if Student's interval's low end is above -10% of the return at T1. The control
    arm (SAC whose interaction stops at the same step) is shown beside it, not tested as a claim."""
    here, change = offline_change(runs, env, algo)
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{algo: len(here)})
    if short:
        return row(claim, env, f"{algo}: final - at T1", str(len(here)), budget, "", "", Verdict.TOO_FEW,
                   decided_by(claim, Verdict.TOO_FEW), said=short)
    margin = -OFFLINE_TOLERANCE * here["at_t1"].mean()
    lo, hi = stats.t_ci(change)
    result = Verdict.REPRODUCED if lo > margin else Verdict.CONTRADICTED if hi < margin else Verdict.UNDECIDED
    beside = ""
    if control is not None:
        there, moved = offline_change(runs, env, control)
        if len(there) >= MIN_RUNS_VERDICT:
            beside = (f"; its control {control} ({len(there)} runs): {there['at_t1'].mean():.0f} -> "
                      f"{there['final_return'].mean():.0f}: " + fmt(*interval(moved)))
    return row(claim, env, f"{algo}: final - at T1", str(len(here)), budget,
               f"{here['at_t1'].mean():.0f} -> {here['final_return'].mean():.0f}: " + fmt(*interval(change)) + beside,
               "", result, decided_by(claim, result),
               named_interval("Student", lo, hi) + f"; kept if the low end > {margin:.0f}")


def bias_words(x: np.ndarray) -> str:
    """Which way an arm's Q is off, by Student's 95% interval of its runs' mean q_bias."""
    lo, hi = stats.t_ci(x)
    return "overestimates" if lo > 0 else "underestimates" if hi < 0 else "no bias shown"


def q_bias_claim(claim: Claim, runs: pd.DataFrame, env: str, a: str, b: str) -> dict:
    """Claim 7: MAVE overestimates less than SAC. Each run's q_bias is its mean over the run's second
    half; each arm's sign is shown, and the test compares the bias's size, |q_bias|, a minus b.
    Only where SAC overestimates is there overestimation to avoid: elsewhere the row says what the
    runs show instead of a verdict on the claim."""
    x, y = values(runs, a, env, "q_bias"), values(runs, b, env, "q_bias")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{a: len(x), b: len(y)})
    if short:
        return row(claim, env, f"bias size {a} - {b}", f"{len(x)} / {len(y)}", budget, "", "", Verdict.TOO_FEW,
                   decided_by(claim, Verdict.TOO_FEW), said=short)
    lo, hi = stats.welch_ci(np.abs(x), np.abs(y))
    size = "smaller" if hi < 0 else "larger" if lo > 0 else "not shown different"
    sign_a, sign_b = bias_words(x), bias_words(y)
    # the same on the last 10% of the q_bias points, and each arm's bias against its own return scale
    xl, yl = values(runs, a, env, "q_bias_last"), values(runs, b, env, "q_bias_last")
    lo_l, hi_l = stats.welch_ci(np.abs(xl), np.abs(yl)) if min(len(xl), len(yl)) >= MIN_RUNS_VERDICT else (np.nan, np.nan)
    size_l = "smaller" if hi_l < 0 else "larger" if lo_l > 0 else "not shown different"
    scale = {arm: np.abs(values(runs, arm, env, "return_late")).mean() for arm in (a, b)}
    relative = ", ".join(f"{arm} {v.mean() / scale[arm]:+.1%}" for arm, v in ((a, x), (b, y)) if scale[arm] > 0)
    windows = (f"window: the mean over evaluations past half the run; relative to each arm's mean return there: "
               f"{relative}; over the last 10% of its points instead: {a} {xl.mean():.1f} ({bias_words(xl)}), "
               f"{b} {yl.mean():.1f} ({bias_words(yl)}), size {size_l} (Welch [{lo_l:.1f}, {hi_l:.1f}]): the windows "
               + ("agree" if (size_l, bias_words(yl)) == (size, sign_b) else "disagree"))
    said = None
    if sign_b == "overestimates":
        result = {"smaller": Verdict.REPRODUCED, "larger": Verdict.CONTRADICTED}.get(size, Verdict.NOT_SHOWN)
    else:
        more = {"smaller": "less", "larger": "more"}.get(size)
        what = (f"{a} {sign_a} {more}" if more and sign_a != "no bias shown" else f"{a}'s bias is {size}")
        result, said = Verdict.NOT_TESTABLE, f"not testable: {b} does not overestimate here ({sign_b}); {what}"
    return row(claim, env, f"bias size {a} - {b}", f"{len(x)} / {len(y)}", budget,
               f"q_bias {a} {x.mean():.1f} ({sign_a}), {b} {y.mean():.1f} ({sign_b}); size of the bias: "
               + fmt(*interval(np.abs(x), np.abs(y))) + f"; {windows}", "",
               result, "this budget", named_interval("Welch on the size", lo, hi), said=said)


def model_claim(claim: Claim, runs: pd.DataFrame, env: str, algo: str) -> dict:
    """Claim 8: the model's last one-step errors; the paper states no level to test them against."""
    s, r = values(runs, algo, env, "state_mse"), values(runs, algo, env, "reward_mse")
    budget = budget_words(runs[runs["env"] == env])
    decides = "a stated level (none in the paper)"  # more runs alone would not decide it
    if len(s) < MIN_RUNS_VERDICT:
        return row(claim, env, algo, str(len(s)), budget, "", "", Verdict.TOO_FEW, decides,
                   said=too_few(**{algo: len(s)}))
    spans = [f"{v.mean():.3g} (runs {v.min():.3g}-{v.max():.3g})" for v in (s, r)]
    return row(claim, env, algo, str(len(s)), budget, f"state MSE per element {spans[0]}; reward MSE {spans[1]}", "",
               Verdict.NO_LEVEL, decides, said="undecided: the paper states no error level to test")


def cost_claim(claim: Claim, bench: dict | None) -> list[dict]:
    """Claim 9: time per step from make bench's record: MAVE's extra over SAC against MBPO's extra
    over SAC, each measured in one run beside SAC. Reproduced below a quarter, contradicted at or
    above one."""
    out = []
    if not bench:
        return [row(claim, "", "mave, sac, mbpo", "", "", "no bench record", "", Verdict.NO_BENCH, "",
                    said="undecided: no bench record")]
    extra = {}
    for pair in bench.get("pairs", []):
        by = {p["algo"]: p for p in pair}
        for algo in ("mave", "mbpo"):
            if algo in by and "sac" in by:
                extra[(algo, by["sac"]["env"])] = (1e3 / by[algo]["sps"], 1e3 / by["sac"]["sps"])
    for env in sorted({env for _, env in extra}):
        if ("mave", env) not in extra or ("mbpo", env) not in extra:
            continue
        (mave, sac1), (mbpo, sac2) = extra[("mave", env)], extra[("mbpo", env)]
        share = (mave - sac1) / (mbpo - sac2)
        result = (Verdict.REPRODUCED if share < 0.25 else Verdict.CONTRADICTED if share >= 1.0
                  else Verdict.NOT_REPRODUCED)
        out.append(row(claim, env, "mave, sac, mbpo (make bench)", "the pairs' mean steps/s", "bench",
                       f"ms/step: mave {mave:.1f}, sac {sac1:.1f}; mbpo {mbpo:.1f}, sac {sac2:.1f}; MAVE's extra is "
                       f"{100 * share:.0f}% of MBPO's (reproduced below 25%)", "", result, "this budget"))
    return out



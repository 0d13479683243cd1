"""docs/CLAIMS.md: the paper's claims, one row each, with our numbers and a verdict (`make claims`).

From the evidence profile's CSVs (docs/evidence/, sweeps/grids/evidence.yaml) and, for the cost
claim, make bench's record (docs/BENCHMARKS.json); no torch. Complete runs only (DONE). Each row
compares two arms on one task by the difference of their means, shown with a 95% percentile
bootstrap interval (runs resampled within each arm), and gives a verdict fixed by a test that keeps
its level with 3-5 runs an arm, which the bootstrap does not (stats.welch_ci): Welch's 95% t
interval of the difference (claim 2: Brown-Forsythe's, on the spread; claim 5: Student's, on the
paired change):
- reproduced (contradicted) at the run budget: the interval lies on the side of 0 the paper claims (the other);
- undecided at this budget: it covers 0 and the claim is about late training (1M-3M steps);
- not shown: it covers 0 and the claim is one this budget can test (the mechanism): a wide interval
  across 0 is no negative result;
- too few runs: an arm has fewer than MIN_RUNS_VERDICT complete runs (named in the verdict).
The generated section sits between markers; the text around it is written by hand and kept.
"""
from __future__ import annotations

import argparse
import json
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sweeps.seeds import parse_seeds, planned_runs  # the grid file's spelling of seeds (torch-free)

from . import forces, stats
from .load import complete_runs, load_runs, run_meta, versions_words
from .pages import markdown, put_marked, update_marked, write_atomic
from .report import exit_on_bad_input

PROFILE = "evidence"
GRID = Path(__file__).resolve().parent.parent / "sweeps" / "grids" / "evidence.yaml"
BEGIN, END = "<!-- claims:begin -->", "<!-- claims:end -->"
ANSWER_BEGIN, ANSWER_END = "<!-- answer:begin -->", "<!-- answer:end -->"
RUNS_BEGIN, RUNS_END = "<!-- runs:begin -->", "<!-- runs:end -->"
MIN_RUNS_VERDICT = 3  # per arm
REPS = 20_000
PAPER_BUDGET = "1M-3M steps, as the paper's curves"
BASELINES = ["sac", "td3", "brac", "mbpo"]
OFFLINE_TOLERANCE = 0.1  # "keeps its T1 performance": the off-line change within -10% of the return at T1


@dataclass(frozen=True)
class Claim:
    number: str
    text: str
    where: str
    late: bool  # about late training: an interval covering 0 is "undecided at this budget"
    # a question with no direction (what a reading changes): the words for above 0, below 0, neither
    outcomes: tuple[str, str, str] | None = None


CLAIMS = {
    "1": Claim("1", "MAVE's return is above {b}'s late in training", "Figure 2, Section 6.1", True),
    "2": Claim("2", "MAVE's seed-to-seed spread is smaller than {b}'s late in training", "Section 6.1", True),
    "3": Claim("3", "MAVE reaches {n} on {task}", "Figure 2, Section 6.1", True),
    "4": Claim("4", "TD3 is the worst: below {b}", "Section 6.1", True),
    "5": Claim("5", "MAVE-P keeps its T1 performance off-line", "Figure 2, Appendix H", True),
    "5b": Claim("5b", "MAVE-P reaches 3,500 off-line on Hopper", "Appendix H", True),
    "6": Claim("6", "{b} is below MAVE", "Figure 4, Appendix I", True),
    "7": Claim("7", "the model-based target avoids overestimation: MAVE's Q overestimates less than SAC's",
               "abstract, Theorem 2", False),
    "8": Claim("8", "the learned models are accurate where the target queries them",
               "Theorem 2 (delta, xi)", False),
    "9": Claim("9", "the model term costs tiny computation next to MBPO's rollouts", "Section 4.3", False),
    "H": Claim("H", "MAVE's plateau at k = 1 goes away with {b}", "the harness's own finding", False),
    "N": Claim("N", "the exploration noise read as a variance (std 0.447) moves {b}", "Section 6, Table 1", False,
               ("raises it", "lowers it", "not shown to move it")),
}
POLICIES = {"sac": "the paper's clipped Normal", "sac-squashed": "the squashed policy"}
PAPER_NUMBERS = {"Hopper-v5": 3700, "Walker2d-v5": 5000, "Humanoid-v5": 6200}
PROBES = {"mave-lin-squashed": "the squashed policy", "mave-lin-slow": "a slow k (T1 = T)",
          "mave-lin-abar-noise": "noise 0.2 on a_bar"}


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


def verdict(claim: Claim, direction: int, lo: float, hi: float) -> str:
    """The verdict of an interval on a claim that says the difference has sign `direction`."""
    if claim.outcomes:
        up, down, neither = claim.outcomes
        return up if lo > 0 else down if hi < 0 else neither
    if direction * lo > 0 and direction * hi > 0:
        return "reproduced"
    if direction * lo < 0 and direction * hi < 0:
        return "contradicted"
    return "undecided at this budget" if claim.late else "not shown"  # an interval across 0 shows nothing either way


def decided_by(claim: Claim, result: str) -> str:
    """The budget that decides a row: this one where the test decided it, the paper's where a claim
    about late training is left open."""
    if not claim.late:
        return "this budget"
    if result in ("reproduced", "contradicted"):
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
    return "no runs" if steps.empty else f"{steps.max() / 1000:g}k steps"


def row(claim: Claim, env: str, arms: str, seeds: str, budget: str, final: str, auc: str, result: str,
        decides: str, test: str = "", **words) -> dict:
    return {"_claim": claim.number, "_fixed": False, "claim": f"{claim.number}. {claim.text.format(**words)}",
            "where": claim.where, "task": env,
            "arms (complete runs)": f"{arms} ({seeds})", "budget": budget, "final return": final,
            "AUC": auc, "test (fixes the verdict)": test, "verdict": result, "decided by": decides}


def named_interval(name: str, lo: float, hi: float) -> str:
    return f"{name} [{lo:.0f}, {hi:.0f}]" if max(abs(lo), abs(hi)) >= 10 else f"{name} [{lo:.3g}, {hi:.3g}]"


def compare(claim: Claim, runs: pd.DataFrame, env: str, first: str, second: str, direction: int,
            **words) -> dict:
    """Arm `first` against arm `second` on final return and AUC; the verdict from the final return."""
    x, y = values(runs, first, env, "final_return"), values(runs, second, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{first: len(x), second: len(y)})
    if short:
        return row(claim, env, f"{first} - {second}", f"{len(x)} / {len(y)}", budget, "", "", short,
                   decided_by(claim, short), **words)
    final, auc = interval(x, y), interval(values(runs, first, env, "auc"), values(runs, second, env, "auc"))
    lo, hi = stats.welch_ci(x, y)
    head, result = f"{x.mean():.0f} vs {y.mean():.0f}: ", verdict(claim, direction, lo, hi)
    return row(claim, env, f"{first} - {second}", f"{len(x)} / {len(y)}", budget, head + fmt(*final), fmt(*auc),
               result, decided_by(claim, result), named_interval("Welch", lo, hi), **words)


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
        return row(claim, env, f"spread {a} - {b}", f"{len(x)} / {len(y)}", budget, "", "", short,
                   decided_by(claim, short), b=b)
    mad_diff = lambda s: (np.abs(s[0] - np.median(s[0], -1, keepdims=True)).mean(-1)  # noqa: E731
                          - np.abs(s[1] - np.median(s[1], -1, keepdims=True)).mean(-1))
    final = interval(x, y, mad_diff)
    lo, hi = stats.spread_ci(x, y)
    result = verdict(claim, -1, lo, hi)
    return row(claim, env, f"spread {a} - {b}", f"{len(x)} / {len(y)}", budget,
               f"mean |deviation from the median| {mad(x):.0f} vs {mad(y):.0f} (sd {x.std(ddof=1):.0f} vs "
               f"{y.std(ddof=1):.0f}): " + fmt(*final), "",
               result, decided_by(claim, result), named_interval("Brown-Forsythe", lo, hi), b=b)


def level(claim: Claim, runs: pd.DataFrame, env: str, algo: str, target: float) -> dict:
    """A number the paper gives at its budget (claims 3, 5b): what we measured; never decided here."""
    x = values(runs, algo, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    if len(x) == 0:
        return row(claim, env, algo, "0", budget, "not run", "", "undecided: not run",
                   PAPER_BUDGET, n=f"{target:,.0f}", task=env)
    measured = fmt(x.mean(), *stats.t_ci(x)) if len(x) >= MIN_RUNS_VERDICT else f"{x.mean():.0f} ({len(x)} runs)"
    # a return at 100k steps can neither confirm nor refute one the paper reports at 1M-3M
    return row(claim, env, algo, str(len(x)), budget, f"{measured}; the paper: {target:,.0f}", "",
               "undecided at this budget",
               PAPER_BUDGET, n=f"{target:,.0f}", task=env)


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
        return row(claim, env, f"{algo}: final - at T1", str(len(here)), budget, "", "", short,
                   decided_by(claim, short))
    margin = -OFFLINE_TOLERANCE * here["at_t1"].mean()
    lo, hi = stats.t_ci(change)
    result = ("reproduced" if lo > margin else "contradicted" if hi < margin else "undecided at this budget")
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
        return row(claim, env, f"bias size {a} - {b}", f"{len(x)} / {len(y)}", budget, "", "", short, "this budget")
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
    if sign_b == "overestimates":
        result = {"smaller": "reproduced", "larger": "contradicted"}.get(size, "not shown")
    else:
        more = {"smaller": "less", "larger": "more"}.get(size)
        what = (f"{a} {sign_a} {more}" if more and sign_a != "no bias shown" else f"{a}'s bias is {size}")
        result = f"not testable: {b} does not overestimate here ({sign_b}); {what}"
    return row(claim, env, f"bias size {a} - {b}", f"{len(x)} / {len(y)}", budget,
               f"q_bias {a} {x.mean():.1f} ({sign_a}), {b} {y.mean():.1f} ({sign_b}); size of the bias: "
               + fmt(*interval(np.abs(x), np.abs(y))) + f"; {windows}", "",
               result, "this budget", named_interval("Welch on the size", lo, hi))


def model_claim(claim: Claim, runs: pd.DataFrame, env: str, algo: str) -> dict:
    """Claim 8: the model's last one-step errors; the paper states no level to test them against."""
    s, r = values(runs, algo, env, "state_mse"), values(runs, algo, env, "reward_mse")
    budget = budget_words(runs[runs["env"] == env])
    decides = "a stated level (none in the paper)"  # more runs alone would not decide it
    if len(s) < MIN_RUNS_VERDICT:
        return row(claim, env, algo, str(len(s)), budget, "", "", too_few(**{algo: len(s)}) or "", decides)
    spans = [f"{v.mean():.3g} (runs {v.min():.3g}-{v.max():.3g})" for v in (s, r)]
    return row(claim, env, algo, str(len(s)), budget, f"state MSE per element {spans[0]}; reward MSE {spans[1]}", "",
               "undecided: the paper states no error level to test", decides)


def cost_claim(claim: Claim, bench: dict | None) -> list[dict]:
    """Claim 9: time per step from make bench's record: MAVE's extra over SAC against MBPO's extra
    over SAC, each measured in one run beside SAC. Reproduced below a quarter, contradicted at or
    above one."""
    out = []
    if not bench:
        return [row(claim, "", "mave, sac, mbpo", "", "", "no bench record", "", "undecided: no bench record", "")]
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
        result = "reproduced" if share < 0.25 else "contradicted" if share >= 1.0 else "not reproduced"
        out.append(row(claim, env, "mave, sac, mbpo (make bench)", "the pairs' mean steps/s", "bench",
                       f"ms/step: mave {mave:.1f}, sac {sac1:.1f}; mbpo {mbpo:.1f}, sac {sac2:.1f}; MAVE's extra is "
                       f"{100 * share:.0f}% of MBPO's (reproduced below 25%)", "", result, "this budget"))
    return out


def read_plan(path: Path = GRID) -> dict:
    """The comparisons the evidence grid named before their runs: the primary families (`primary`,
    `primary_2`: each one level, Holm over its own comparisons) and `secondary` (each with its own
    seeds where it names them)."""
    grid = yaml.safe_load(Path(path).read_text()) or {}
    return {"primary": grid.get("primary") or {"level": 0.05, "comparisons": []},
            **{key: grid[key] for key in FAMILIES[1:] if grid.get(key)},
            "secondary": grid.get("secondary") or [], "planned": planned_runs(grid)}


# the primary families, each Holm-corrected on its own: the grid's keys and the label of their rows
FAMILIES = ("primary", "primary_2")
FAMILY_LABELS = {"primary": "primary", "primary_2": "primary 2"}


def families(plan: dict | None) -> list[str]:
    """The keys of `plan`'s primary families that name comparisons, in the grid's order."""
    return [key for key in FAMILIES if ((plan or {}).get(key) or {}).get("comparisons")]


FIXED = " (fixed before its runs)"  # a planned secondary row's words; its `_fixed` key keeps it out of the primary family


def elsewhere(planned: dict) -> bool:
    """Whether a planned comparison names another profile's runs than the record's own."""
    return planned.get("profile", PROFILE) != PROFILE


def planned_row(claim: Claim, runs: pd.DataFrame, planned: dict, other: dict | None = None) -> dict:
    """A secondary comparison fixed before its runs, on the seeds it names (a lead is tested on runs
    that did not suggest it), and on another profile's runs where it names one (`other`: profile ->
    per_run of its complete runs)."""
    (a, b), env = planned["arms"], planned["task"]
    if elsewhere(planned):
        runs = (other or {}).get(planned["profile"], runs.iloc[0:0])
    if planned.get("seeds"):
        keep = ~runs["algo"].isin((a, b))
        for arm, seeds in zip((a, b), planned["seeds"]):
            keep |= (runs["algo"] == arm) & runs["seed"].isin(parse_seeds(str(seeds)))
        runs = runs[keep]
    out = compare(claim, runs, env, a, b, +1, b=b)
    if planned.get("seeds"):
        out["arms (complete runs)"] += f", seeds {planned['seeds'][0]} / {planned['seeds'][1]}"
    out["claim"] += FIXED + (f", profile {planned['profile']}" if elsewhere(planned) else "")
    out["_fixed"] = True
    return out


def primary_family(runs: pd.DataFrame, plan: dict | None, key: str = "primary") -> pd.DataFrame:
    """The primary family `key` of `plan`: each comparison's Welch test on the final return,
    Holm-corrected at the family's level over all of its comparisons (those without enough runs
    count in its size and decide nothing), with what would decide the rest."""
    family = (plan or {}).get(key) or {}
    comparisons, level = family.get("comparisons") or [], float(family.get("level", 0.05))
    planned = (plan or {}).get("planned") or {}
    rows = []
    for c in comparisons:
        (a, b), env = c["arms"], c["task"]
        x, y = values(runs, a, env, "final_return"), values(runs, b, env, "final_return")
        enough = min(len(x), len(y)) >= MIN_RUNS_VERDICT
        lo, hi = stats.welch_ci(x, y) if enough else (np.nan, np.nan)
        rows.append({"task": env, "policy": POLICIES.get(b, b), "MAVE": a, "SAC": b, "runs": f"{len(x)} / {len(y)}",
                     "MAVE's mean": x.mean() if len(x) else np.nan, "SAC's mean": y.mean() if len(y) else np.nan,
                     "difference": x.mean() - y.mean() if enough else np.nan, "Welch 95%": (lo, hi),
                     "p": stats.welch_p(x, y) if enough else np.nan, "_x": x, "_y": y,
                     "_budget": budget_words(runs[runs["algo"].isin((a, b)) & (runs["env"] == env)]),
                     "_planned": min(planned.get((a, env), 0), planned.get((b, env), 0))})
    for r in rows:  # a rank-based reading beside the fixed test: where the two part, a run or two decides the row
        x, y = r["_x"], r["_y"]
        r["rank check (sensitivity)"] = (f"P(MAVE > SAC) {stats.probability_of_improvement(x, y):.2f}, "
                                         f"Mann-Whitney p {stats.mann_whitney_p(x, y):.3g}"
                                         if min(len(x), len(y)) >= MIN_RUNS_VERDICT else "")
    confirmatory = family.get("confirmatory") or {}
    for r, c in zip(rows, comparisons):
        if c["task"] in confirmatory:
            r["confirmatory part"] = confirmatory_words(runs, c, str(confirmatory[c["task"]]))
    adjusted = stats.holm([r["p"] for r in rows])
    for r, p in zip(rows, adjusted):
        x, y, want = r.pop("_x"), r.pop("_y"), r.pop("_planned")
        budget = r.pop("_budget")
        r["Holm p"] = p
        if min(len(x), len(y)) < MIN_RUNS_VERDICT:
            r["verdict"] = too_few(**{r["MAVE"]: len(x), r["SAC"]: len(y)})
            r["what would decide it"] = f"{MIN_RUNS_VERDICT} complete runs an arm, then the grid's seeds"
        elif p < level:
            r["verdict"] = with_budget("reproduced" if r["difference"] > 0 else "contradicted", budget)
            r["what would decide it"] = "this budget"
        else:
            r["verdict"] = "undecided at this budget"
            n = stats.runs_for_power(x, y, level / len(rows))
            r["what would decide it"] = (f"about {n} runs an arm for 80% power at Holm's first level "
                                         f"({level:g} / {len(rows)}), if the true difference and spread are the "
                                         "measured ones; or the paper's 1M-3M steps" if n else
                                         "over 1,000 runs an arm at the measured difference; the paper's 1M-3M steps")
        r["verdict"] += stats.interim(min(len(x), len(y)), want)
    out = pd.DataFrame(rows)
    if not out.empty:  # after the verdict: it decides nothing
        out["rank check (sensitivity)"] = out.pop("rank check (sensitivity)")
    if "confirmatory part" in out:  # last, labelled: it decides nothing, it shows what the later runs say
        label = "confirmatory part: the runs after the family was fixed (uncorrected)"
        out[label] = out.pop("confirmatory part").fillna("")
    return out


def confirmatory_words(runs: pd.DataFrame, comparison: dict, seeds: str) -> str:
    """A comparison on the runs that came in after its family was fixed alone (`seeds`, of both arms):
    the difference, Welch's 95% interval and uncorrected p, so a reader sees what the runs that could
    not have shaped the plan say."""
    (a, b), env = comparison["arms"], comparison["task"]
    mine = runs[runs["seed"].isin(parse_seeds(seeds))]
    x, y = values(mine, a, env, "final_return"), values(mine, b, env, "final_return")
    head = f"seeds {seeds} ({len(x)} / {len(y)})"
    if min(len(x), len(y)) < MIN_RUNS_VERDICT:
        return f"{head}: too few runs"
    lo, hi = stats.welch_ci(x, y)
    return f"{head}: {x.mean() - y.mean():,.0f}, Welch [{lo:.0f}, {hi:.0f}], p {stats.welch_p(x, y):.3g}"


def mark_family(table: pd.DataFrame, family: pd.DataFrame, label: str = "primary") -> pd.DataFrame:
    """The rows of one primary family take its label and its Holm-corrected verdicts. Rows are
    matched by their keys (claims_table's `_claim`, `_arms`, `_fixed`), never by their words."""
    table = table.copy()
    primary = f"{label} (Holm, {len(family)} tests)"
    for _, f in family.iterrows():
        hit = ((table["_claim"] == "1") & ~table["_fixed"] & (table["task"] == f["task"])
               & table["_arms"].map(lambda arms: arms == (f["MAVE"], f["SAC"])))
        table.loc[hit, "family"] = primary
        table.loc[hit, "verdict"] = f["verdict"]
        if not np.isnan(f["Holm p"]):
            table.loc[hit, "test (fixes the verdict)"] += f"; p {f['p']:.3g}, Holm p {f['Holm p']:.3g}"
        table.loc[hit, "decided by"] = f["what would decide it"]
    return table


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
                 "than 10% of the run's best return")


def run_table(df: pd.DataFrame, runs: pd.DataFrame, results: Path, profile: str = PROFILE) -> pd.DataFrame:
    """Per complete run of `profile`: final and best return, the step of the best, its plateau, the k
    it ended at, the actor's layout and the commits it was trained at (config.json)."""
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
                     # runs from before the key existed built Appendix F's two nets
                     "actor": (meta.get("config") or {}).get("actor_trunk", "separate"),
                     "commit": run_commits(meta)})
    return pd.DataFrame(rows)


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


def claims_table(runs: pd.DataFrame, bench: dict | None,
                 ran: set[tuple[str, str]] | None = None, plan: dict | None = None,
                 other: dict | None = None) -> pd.DataFrame:
    """Every claim on every task with runs; `runs` is per_run of the complete runs. With `ran`, the
    (algo, env) pairs with a run in the record, complete or not, a row appears only on a task where
    each of its arms ran: a task the grid runs with a few arms gets their rows alone. With `plan`
    (`read_plan`), the primary family's rows take its Holm-corrected verdicts, the secondary tests
    fixed before their runs are added, and each row says which family it is in."""
    rows = []
    tasks = sorted(runs["env"].unique()) if not runs.empty else []
    for env in tasks:
        found = []  # (the row's arms, the row)
        for b in BASELINES:
            found.append((("mave-lin", b), compare(CLAIMS["1"], runs, env, "mave-lin", b, +1, b=b)))
            if b == "sac":  # the primary family's second policy
                found.append((("mave-lin-squashed", "sac-squashed"),
                              compare(CLAIMS["1"], runs, env, "mave-lin-squashed", "sac-squashed", +1, b="sac-squashed")))
            found.append((("mave", b), compare(CLAIMS["1"], runs, env, "mave", b, +1, b=b)))
        for b in BASELINES:
            found.append((("mave-lin", b), spread(CLAIMS["2"], runs, env, "mave-lin", b)))
        for b in ("mave-lin", "mave", "sac", "brac", "mbpo"):
            found.append((("td3", b), compare(CLAIMS["4"], runs, env, "td3", b, -1, b=b)))
        found.append((("mave-offline-mid",), offline_keep(CLAIMS["5"], runs, env, "mave-offline-mid", "sac-offline-mid")))
        for suffix in ("r", "p", "q"):
            found.append(((f"mave-lin-{suffix}", "mave-lin"),
                          compare(CLAIMS["6"], runs, env, f"mave-lin-{suffix}", "mave-lin", -1,
                                  b=f"MAVE-{suffix.upper()} (mave-lin-{suffix})")))
        for a, b in (("mave-lin", "sac"), ("mave-lin-squashed", "sac-squashed")):
            found.append(((a, b), q_bias_claim(CLAIMS["7"], runs, env, a, b)))
        found.append((("mave-lin",), model_claim(CLAIMS["8"], runs, env, "mave-lin")))
        for probe, words in PROBES.items():
            found.append(((probe, "mave-lin"), compare(CLAIMS["H"], runs, env, probe, "mave-lin", +1, b=words)))
        for arm, base in (("sac-noise-var", "sac"), ("mave-lin-noise-var", "mave-lin")):
            found.append(((arm, base), compare(CLAIMS["N"], runs, env, arm, base, +1, b=base)))
        for planned in (plan or {}).get("secondary", []):
            if planned["task"] == env:
                a, b = planned["arms"]
                if elsewhere(planned) and planned["profile"] not in (other or {}):
                    continue  # no run of that profile in the record yet
                found.append(((() if elsewhere(planned) else (a, b)),
                              planned_row(CLAIMS[str(planned["claim"])], runs, planned, other)))
        rows += [{**r, "_arms": arms} for arms, r in found if ran is None or all((a, env) in ran for a in arms)]
    for env, target in PAPER_NUMBERS.items():
        rows.append(level(CLAIMS["3"], runs, env, "mave-lin", target))
    rows.append(level(CLAIMS["5b"], runs, "Hopper-v5", "mave-offline-mid", 3500))
    rows += cost_claim(CLAIMS["9"], bench)
    order = {n: i for i, n in enumerate(CLAIMS)}
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["_order"] = table["claim"].str.split(".").str[0].map(order)
    table = table.sort_values("_order", kind="stable").drop(columns="_order").reset_index(drop=True)
    if plan:
        table.insert(0, "family", "secondary (exploratory)")
    for key in families(plan):
        table = mark_family(table, primary_family(runs, plan, key), FAMILY_LABELS[key])
    table["verdict"] = [with_budget(v, b) for v, b in zip(table["verdict"], table["budget"])]
    return table.drop(columns=[c for c in table if c.startswith("_")])


DECIDED = ("reproduced", "contradicted")


def with_budget(verdict: str, budget: str) -> str:
    """A decided verdict names the run budget that decided it ("contradicted at 100k steps"): what
    100k steps contradicts is the claim at 100k steps, not the paper's claim about late training."""
    word = verdict.split(" (")[0]
    if word in DECIDED and budget.endswith("steps"):
        return verdict.replace(word, f"{word} at {budget}", 1)
    return verdict


def is_decided(verdicts: pd.Series) -> pd.Series:
    """Which verdicts reproduce or contradict their claim, whatever particulars follow the word."""
    return verdicts.map(verdict_kind).isin(DECIDED)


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


def verdict_kind(v: str) -> str:
    """A verdict without its particulars, for the page's count."""
    v = v.split(" (")[0].split(";")[0]
    v = v.split(" at ")[0] if v.startswith(DECIDED) else v  # "contradicted at 100k steps"
    return v.replace("undecided: ", "").split(":")[0].strip()


def shown_family(family: pd.DataFrame) -> pd.DataFrame:
    """A family's table as the page prints it."""
    shown = family.copy()
    if not shown.empty:
        shown["Welch 95%"] = shown["Welch 95%"].map(lambda t: "" if np.isnan(t[0]) else f"[{t[0]:.0f}, {t[1]:.0f}]")
        for col in ("MAVE's mean", "SAC's mean", "difference"):
            shown[col] = shown[col].map(lambda v: "" if np.isnan(v) else f"{v:,.0f}")
        for col in ("p", "Holm p"):
            shown[col] = shown[col].map(lambda v: "" if np.isnan(v) else f"{v:.3g}")
    return shown


def family_words(key: str, spec: dict, family: pd.DataFrame) -> str:
    """A primary family's heading: what it tests, when it was fixed and what the record held then
    (the grid's `fixed`), and, where the grid states it, what it can detect."""
    tasks = list(dict.fromkeys(c["task"] for c in spec.get("comparisons", [])))
    fixed = f", fixed {spec['fixed']}" if spec.get("fixed") else ""
    level = float(spec.get("level", 0.05))
    head = ("**Does MAVE beat SAC?** The primary comparison" if key == FAMILIES[0] else
            f"**And on {', '.join(tasks[:-1])} and {tasks[-1]}?** The second primary comparison" if len(tasks) > 1 else
            f"**And on {tasks[0]}?** The second primary comparison")
    words = (f"{head}{fixed}: MAVE's final return against SAC's per task and policy at 100k steps, Welch's test, "
             f"Holm-corrected over its {len(family)} tests at a family-wise {level:.0%}")
    if spec.get("detectable_sd"):
        words += (f"; at {spec['runs_per_arm']} runs an arm it finds, with 80% power at Holm's smallest level, a "
                  f"difference of {spec['detectable_sd']} times the arms' standard deviation (Welch's test by "
                  "Monte Carlo, normal final returns with a common sd)")
    return words + "."


def answer_section(fams: dict[str, pd.DataFrame], table: pd.DataFrame, plan: dict) -> str:
    """The page's first screen: each primary family's verdicts, what else is decided, what would
    decide the rest."""
    decided = table[(table["family"] == "secondary (exploratory)")
                    & is_decided(table["verdict"])] if not table.empty else table
    lines = [ANSWER_BEGIN, ""]
    for key, family in fams.items():
        shown = shown_family(family)
        lines += [family_words(key, plan.get(key) or {}, family), "",
                  markdown(shown) if not shown.empty else "(no primary comparison has runs yet)", ""]
    lines += ["**What else is decided** (secondary rows, each at an uncorrected 5%: exploratory; a row whose arms "
              "truly do not differ is decided by chance one time in twenty, and rows that share an arm err together, "
              "so these count as leads, not findings):", ""]
    if decided is None or decided.empty:
        lines.append("- nothing")
    for _, r in (decided.iterrows() if decided is not None else []):
        # the interval that fixes the verdict first; the bootstrap's after it, labelled, since it decides nothing
        test = f"{r['test (fixes the verdict)']} (fixes the verdict); " if r["test (fixes the verdict)"] else ""
        shown = f"final return {r['final return']} (bootstrap, decides nothing)" if test else r["final return"]
        lines.append(f"- {r['claim']}, {r['task']}: {r['arms (complete runs)']}: {test}{shown}: {r['verdict']}")
    lines += ["", "**What would decide the rest**: the primary rows' last column; a claim about late training that "
              "stays open here needs the paper's budget (1M-3M steps), which no run of this record has.", "",
              ANSWER_END]
    return "\n".join(lines)


def section(results: Path, bench_path: Path | None, command: str, plan: dict | None = None) -> tuple[dict, pd.DataFrame]:
    """The page's three generated parts (answer, tables, runs), by marker, and the claims table."""
    plan = read_plan() if plan is None else plan
    df = load_runs(results, PROFILE, strict=True)
    bench = json.loads(Path(bench_path).read_text()) if bench_path and Path(bench_path).exists() else None
    done = complete_runs(df)
    runs = per_run(done)  # once: the claims, the arm summary and the bound table share it
    ran = set(zip(df["algo"], df["env"])) if not df.empty else set()
    other = {}  # the runs of another profile that a planned comparison names (evidence-300k)
    other_tables = []  # and their per-run tables, below the record's own
    for planned in plan.get("secondary", []):
        name = planned.get("profile", PROFILE)
        if elsewhere(planned) and name not in other and (Path(results) / name).is_dir():
            longer = complete_runs(load_runs(results, name, strict=True))
            other[name] = per_run(longer) if not longer.empty else runs.iloc[0:0]
            if not longer.empty:
                other_tables += ["", f"Every complete run of profile `{name}`:", "",
                                 markdown(run_table(longer, other[name], results, name))]
    table = claims_table(runs, bench, ran, plan, other)
    fams = {key: primary_family(runs, plan, key) for key in families(plan)} if not runs.empty else {}
    states = (df.drop_duplicates(["algo", "env", "seed"]).groupby("status").size().to_dict()
              if not df.empty else {})
    counts = arm_summary(runs) if not runs.empty else pd.DataFrame()
    bounds = forces.bound_table(forces.read_forces(results, PROFILE), runs)
    verdicts = table["verdict"].map(verdict_kind).value_counts().to_dict() if not table.empty else {}
    per_run_rows = run_table(done, runs, results) if not runs.empty else pd.DataFrame()
    tested = int((table["test (fixes the verdict)"] != "").sum()) if not table.empty else 0
    text = [BEGIN, "", f"Made by `{command}` from {results} (profile `{PROFILE}`) and {bench_path}. "
            f"Runs found: {', '.join(f'{n} {s}' for s, n in sorted(states.items())) or 'none'}; only complete "
            f"runs count. Final return: the mean of a run's last 10% of evaluations; AUC: {stats.AUC_WORDS} "
            f"Intervals in the final return and AUC columns: 95% percentile bootstrap of the difference "
            f"(claim 2: of the spreads; claim 5: of the paired change), {REPS:,} resamples, runs resampled "
            "within each arm; with 3-5 runs an arm they are too narrow to decide by. The verdict is fixed by "
            "the test column instead: Welch's 95% t interval of the difference of means (claim 2: "
            "Brown-Forsythe's, Welch's on the mean absolute deviations from each arm's median; claim 5: "
            "Student's, on the paired change; claim 7: Welch's on the size of the bias, the absolute q_bias). A level "
            "(claims 3, 5b) gets Student's 95% t interval of the mean; a model error (claim 8), its runs' range. "
            f"Fewer than {MIN_RUNS_VERDICT} complete runs in an arm leave a row undecided, and so does an "
            "interval of zero width; a row appears only on a task where each of its arms has a run in the "
            f"record. {tested} rows have a test: the primary rows take the family's Holm-corrected verdict; "
            "the rest are secondary, each at an uncorrected 5%, and exploratory.", "",
            f"Versions the runs of profile `{PROFILE}` recorded (config.json, every run folder of the profile; "
            f"the other profiles' runs are in their own tables below): {versions_words(Path(results) / PROFILE)}.", "",
            f"Commits: {commits_words(list(per_run_rows['commit'])) if not runs.empty else 'no runs'}.", "",
            "Verdicts: " + (", ".join(f"{n} {v}" for v, n in sorted(verdicts.items())) or "none") + ".", "",
            markdown(table) if not table.empty else "(no claim could be computed: no runs)", "",
            "Complete runs per task and arm, with their mean final return, the k their target ended at "
            "and the mean over runs of the largest policy std each logged:", "",
            markdown(counts) if not counts.empty else "(none)", "",
            f"Where the policy's means sit, per complete run with a {forces.FILE} (the paper's clipped "
            "Normal only; `record_std_forces` writes one at every checkpoint, `mave std-forces` at one): "
            "the action whose mean is at a bound (|tanh| > 0.99) at the largest share of the buffer "
            "states it sampled (2,000 by default) at the last checkpoint read, the share of all state-action means at a bound there, "
            f"and at how many checkpoints one action's mean is at a bound at {forces.PINNED:.0%} of "
            "states or more:", "",
            markdown(bounds) if not bounds.empty else "(none)", "", END]
    runs_text = [RUNS_BEGIN, "", f"Every complete run of profile `{PROFILE}` ({PLATEAU_WORDS}; the curves are in the figures):", "",
                 markdown(per_run_rows) if not per_run_rows.empty else "(none)", *other_tables, "", RUNS_END]
    return {"answer": answer_section(fams, table, plan), "claims": "\n".join(text),
            "runs": "\n".join(runs_text), "readme": readme_section(fams, table)}, table


MARKERS = {"answer": (ANSWER_BEGIN, ANSWER_END), "claims": (BEGIN, END), "runs": (RUNS_BEGIN, RUNS_END)}
README_BEGIN, README_END = "<!-- evidence:begin -->", "<!-- evidence:end -->"


def decided_words(r: pd.Series) -> str:
    """One decided row for the README: its claim, task, arms and verdict, which names the budget
    that decided it, so that two rows of one claim on one task read apart."""
    arms = r["arms (complete runs)"].split(" (")[0]  # without the run counts
    return f"claim {r['claim'].split('.')[0]} on {r['task']} ({arms}): {r['verdict']}"


def readme_section(fams: dict[str, pd.DataFrame], table: pd.DataFrame) -> str:
    """The README's evidence bullets, from the same tables as the claims page's first screen."""
    lines = [README_BEGIN]
    for key, family in fams.items():
        which = "the primary comparison" if key == FAMILIES[0] else "the second primary comparison"
        lines.append(("**Does MAVE beat SAC?** At 100k steps, " if key == FAMILIES[0] else "At 100k steps, ")
                     + f"{which} of [docs/CLAIMS.md](docs/CLAIMS.md) (Welch's test, Holm-corrected over its "
                     f"{len(family)} rows):")
        for _, r in family.iterrows():
            mave, sac = r["MAVE's mean"], r["SAC's mean"]
            lines.append(f"- {r['task']}, {r['policy']}: not run yet." if np.isnan(mave) or np.isnan(sac) else
                         f"- {r['task']}, {r['policy']}: `{r['MAVE']}` {mave:,.0f} against `{r['SAC']}` {sac:,.0f} "
                         f"({r['runs']} runs): {r['verdict']}.")
    decided = table[(table["family"] == "secondary (exploratory)") & is_decided(table["verdict"])]
    words = [decided_words(r) for _, r in decided.iterrows()]
    lines.append(f"- Secondary rows decided (exploratory, uncorrected): {len(decided)}"
                 + (": " + "; ".join(words) if words else "") + ".")
    lines.append(README_END)
    return "\n".join(lines)


def write(results: Path, doc: Path, bench: Path | None, command: str = "make claims", plan: dict | None = None,
          readme: Path | None = None) -> pd.DataFrame:
    """Replace the generated sections of `doc` (the hand-written text around them is kept), and the
    evidence bullets of `readme` where it has their markers."""
    if not Path(results).is_dir():
        raise ValueError(f"RESULTS folder '{results}' does not exist; nothing written")
    parts, table = section(results, bench, command, plan)
    doc = Path(doc)
    page = doc.read_text() if doc.exists() else "# The paper's claims, and what we measured\n"
    # a page without a part gets it where it belongs: the answer under the title, the runs after the tables
    if ANSWER_BEGIN not in page:
        title, _, rest = page.partition("\n")
        page = f"{title}\n\n{ANSWER_BEGIN}\n{ANSWER_END}\n" + rest
    if RUNS_BEGIN not in page and END in page:
        page = page.replace(END, f"{END}\n\n{RUNS_BEGIN}\n{RUNS_END}", 1)
    for name, (begin, end) in MARKERS.items():
        page = put_marked(page, begin, end, parts[name])
    write_atomic(doc, page)
    update_marked(readme, README_BEGIN, README_END, parts["readme"])
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m analysis.claims", description=__doc__.split("\n")[0])
    parser.add_argument("--results", default="docs/evidence")
    parser.add_argument("--doc", default="docs/CLAIMS.md")
    parser.add_argument("--bench", default="docs/BENCHMARKS.json")
    parser.add_argument("--readme", default="README.md", help="whose evidence bullets to rewrite")
    args = parser.parse_args(argv)
    table = exit_on_bad_input(write, Path(args.results), Path(args.doc), Path(args.bench), "make claims", None,
                              Path(args.readme))
    print(f"wrote {args.doc}: {len(table)} rows")


if __name__ == "__main__":
    main()

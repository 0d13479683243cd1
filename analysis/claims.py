"""docs/CLAIMS.md: the paper's claims, one row each, with our numbers and a verdict (`make claims`).

From the evidence profile's CSVs (docs/evidence/, sweeps/grids/evidence.yaml) and, for the cost
claim, make bench's record (docs/BENCHMARKS.json); no torch. Complete runs only (DONE). Each row
compares two arms on one task by the difference of their means, shown with a 95% percentile
bootstrap interval (runs resampled within each arm), and gives a verdict fixed by a test that keeps
its level with 3-5 runs an arm, which the bootstrap does not (stats.welch_ci): Welch's 95% t
interval of the difference (claim 2: Brown-Forsythe's, on the spread; claim 5: Student's, on the
paired change):
- reproduced: the interval lies on the side of 0 the paper claims;
- contradicted: it lies on the other side;
- undecided at this budget: it covers 0 and the claim is about late training (1M-3M steps);
- not reproduced: it covers 0 and the claim is one this budget can test (the mechanism, the cost);
- too few runs: an arm has fewer than MIN_RUNS_VERDICT complete runs (named in the verdict).
The generated section sits between markers; the text around it is written by hand and kept.
"""
from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from . import forces, stats
from .load import complete_runs, load_runs, versions_words
from .pages import markdown, replace_marked
from .report import exit_on_bad_input

PROFILE = "evidence"
BEGIN, END = "<!-- claims:begin -->", "<!-- claims:end -->"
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


CLAIMS = {
    "1": Claim("1", "MAVE's return is above {b}'s late in training", "Figure 2, Section 6.1", True),
    "2": Claim("2", "MAVE's seed-to-seed spread is smaller than {b}'s late in training", "Section 6.1", True),
    "3": Claim("3", "MAVE reaches {n} on {task}", "Figure 2, Section 6.1", True),
    "4": Claim("4", "TD3 is the worst: below {b}", "Section 6.1", True),
    "5": Claim("5", "MAVE-P keeps its T1 performance off-line", "Figure 2, Appendix H", True),
    "5b": Claim("5b", "MAVE-P reaches 3,500 off-line on Hopper", "Appendix H", True),
    "6": Claim("6", "{b} is below MAVE", "Figure 4, Appendix I", True),
    "7": Claim("7", "the model-based target avoids overestimation: MAVE's q_bias below SAC's",
               "abstract, Theorem 2", False),
    "8": Claim("8", "the learned models are accurate where the target queries them",
               "Theorem 2 (delta, xi)", False),
    "9": Claim("9", "the model term costs tiny computation next to MBPO's rollouts", "Section 4.3", False),
    "H": Claim("H", "MAVE's plateau at k = 1 goes away with {b}", "the harness's own finding", False),
}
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
        n = max(1, int(np.ceil(0.1 * len(online)))) if len(online) else 0
        late = run[run["step"] > run["step"].max() / 2]
        last = lambda col: run[col].dropna().iloc[-1] if run[col].notna().any() else np.nan  # noqa: E731
        rows.append({"algo": algo, "env": env, "seed": seed,
                     "final_return": finals.loc[(algo, env, seed), "final_return"],
                     "auc": areas.loc[(algo, env, seed), "auc"],
                     "at_t1": online["return_mean"].iloc[-n:].mean() if n else np.nan,
                     "offline": bool((run["phase"] == "offline").any()),
                     "q_bias": late["q_bias"].dropna().mean() if late["q_bias"].notna().any() else np.nan,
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
    if direction * lo > 0 and direction * hi > 0:
        return "reproduced"
    if direction * lo < 0 and direction * hi < 0:
        return "contradicted"
    return "undecided at this budget" if claim.late else "not reproduced"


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
    return {"claim": f"{claim.number}. {claim.text.format(**words)}", "where": claim.where, "task": env,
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


def spread(claim: Claim, runs: pd.DataFrame, env: str, a: str, b: str) -> dict:
    """sd of the final returns across seeds, a minus b (claim 2); the verdict from Brown-Forsythe's
    interval (mean absolute deviations from the medians)."""
    x, y = values(runs, a, env, "final_return"), values(runs, b, env, "final_return")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{a: len(x), b: len(y)})
    if short:
        return row(claim, env, f"sd {a} - sd {b}", f"{len(x)} / {len(y)}", budget, "", "", short,
                   decided_by(claim, short), b=b)
    sd_diff = lambda s: s[0].std(-1, ddof=1) - s[1].std(-1, ddof=1)  # noqa: E731
    final = interval(x, y, sd_diff)
    lo, hi = stats.spread_ci(x, y)
    result = verdict(claim, -1, lo, hi)
    return row(claim, env, f"sd {a} - sd {b}", f"{len(x)} / {len(y)}", budget,
               f"sd {x.std(ddof=1):.0f} vs {y.std(ddof=1):.0f}: " + fmt(*final), "",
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


def offline_keep(claim: Claim, runs: pd.DataFrame, env: str, algo: str) -> dict:
    """Claim 5: the final (off-line) return minus the return at the end of the on-line phase, paired
    per seed; kept if Student's interval's low end is above -10% of the return at T1."""
    here = runs[(runs["algo"] == algo) & (runs["env"] == env) & runs["offline"]]
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{algo: len(here)})
    if short:
        return row(claim, env, f"{algo}: final - at T1", str(len(here)), budget, "", "", short,
                   decided_by(claim, short))
    change = (here["final_return"] - here["at_t1"]).to_numpy(float)
    margin = -OFFLINE_TOLERANCE * here["at_t1"].mean()
    lo, hi = stats.t_ci(change)
    result = ("reproduced" if lo > margin else "contradicted" if hi < margin else "undecided at this budget")
    return row(claim, env, f"{algo}: final - at T1", str(len(here)), budget,
               f"{here['at_t1'].mean():.0f} -> {here['final_return'].mean():.0f}: " + fmt(*interval(change)), "",
               result, decided_by(claim, result), named_interval("Student", lo, hi) + f"; kept if the low end > {margin:.0f}")


def q_bias_claim(claim: Claim, runs: pd.DataFrame, env: str, a: str, b: str) -> dict:
    """Claim 7: mean q_bias over the second half of each run, a minus b."""
    x, y = values(runs, a, env, "q_bias"), values(runs, b, env, "q_bias")
    budget = budget_words(runs[runs["env"] == env])
    short = too_few(**{a: len(x), b: len(y)})
    if short:
        return row(claim, env, f"q_bias {a} - {b}", f"{len(x)} / {len(y)}", budget, "", "", short, "this budget")
    lo, hi = stats.welch_ci(x, y)
    return row(claim, env, f"q_bias {a} - {b}", f"{len(x)} / {len(y)}", budget,
               f"q_bias {x.mean():.1f} vs {y.mean():.1f}: " + fmt(*interval(x, y)), "",
               verdict(claim, -1, lo, hi), "this budget", named_interval("Welch", lo, hi))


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


def claims_table(runs: pd.DataFrame, bench: dict | None,
                 ran: set[tuple[str, str]] | None = None) -> pd.DataFrame:
    """Every claim on every task with runs; `runs` is per_run of the complete runs. With `ran`, the
    (algo, env) pairs with a run in the record, complete or not, a row appears only on a task where
    each of its arms ran: a task the grid runs with a few arms (tier 3) gets their rows alone."""
    rows = []
    tasks = sorted(runs["env"].unique()) if not runs.empty else []
    for env in tasks:
        found = []  # (the row's arms, the row)
        for b in BASELINES:
            found.append((("mave-lin", b), compare(CLAIMS["1"], runs, env, "mave-lin", b, +1, b=b)))
            found.append((("mave", b), compare(CLAIMS["1"], runs, env, "mave", b, +1, b=b)))
        for b in BASELINES:
            found.append((("mave-lin", b), spread(CLAIMS["2"], runs, env, "mave-lin", b)))
        for b in ("mave-lin", "mave", "sac", "brac", "mbpo"):
            found.append((("td3", b), compare(CLAIMS["4"], runs, env, "td3", b, -1, b=b)))
        for algo in ("mave-offline-mid", "sac-offline-mid"):
            found.append(((algo,), offline_keep(CLAIMS["5"], runs, env, algo)))
        for suffix in ("r", "p", "q"):
            found.append(((f"mave-lin-{suffix}", "mave-lin"),
                          compare(CLAIMS["6"], runs, env, f"mave-lin-{suffix}", "mave-lin", -1,
                                  b=f"MAVE-{suffix.upper()} (mave-lin-{suffix})")))
        for a, b in (("mave-lin", "sac"), ("mave-lin-squashed", "sac-squashed")):
            found.append(((a, b), q_bias_claim(CLAIMS["7"], runs, env, a, b)))
        found.append((("mave-lin",), model_claim(CLAIMS["8"], runs, env, "mave-lin")))
        for probe, words in PROBES.items():
            found.append(((probe, "mave-lin"), compare(CLAIMS["H"], runs, env, probe, "mave-lin", +1, b=words)))
        found.append((("mave-lin-squashed", "sac-squashed"),
                      compare(CLAIMS["H"], runs, env, "mave-lin-squashed", "sac-squashed", +1,
                              b="the squashed policy, against SAC under it")))
        rows += [r for arms, r in found if ran is None or all((a, env) in ran for a in arms)]
    for env, target in PAPER_NUMBERS.items():
        rows.append(level(CLAIMS["3"], runs, env, "mave-lin", target))
    rows.append(level(CLAIMS["5b"], runs, "Hopper-v5", "mave-offline-mid", 3500))
    rows += cost_claim(CLAIMS["9"], bench)
    order = {n: i for i, n in enumerate(CLAIMS)}
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["_order"] = table["claim"].str.split(".").str[0].map(order)
    return table.sort_values("_order", kind="stable").drop(columns="_order").reset_index(drop=True)


def arm_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per task and arm: complete runs, their mean final return, their mean k at the last
    evaluation (`mave`'s literal k is near 0 at this budget), and the mean over runs of the
    largest policy std a run logged (a std that runs away leaves nearly every action clipped);
    blank for an arm without k or std. `runs` is per_run of the complete runs."""
    out = runs.groupby(["env", "algo"]).agg(**{"complete runs": ("seed", "nunique"),
                                               "mean final return": ("final_return", "mean"),
                                               "k at the end": ("k_end", "mean"),
                                               "largest policy std": ("std_max", "mean")}).reset_index()
    out["mean final return"] = out["mean final return"].map(lambda v: f"{v:,.0f}")
    for col, spec in (("k at the end", ".2g"), ("largest policy std", ".3g")):
        out[col] = out[col].map(lambda v, spec=spec: "" if np.isnan(v) else format(v, spec))
    return out


def section(results: Path, bench_path: Path | None, command: str) -> tuple[str, pd.DataFrame]:
    df = load_runs(results, PROFILE, strict=True)
    bench = json.loads(Path(bench_path).read_text()) if bench_path and Path(bench_path).exists() else None
    runs = per_run(complete_runs(df))  # once: the claims, the arm summary and the bound table share it
    ran = set(zip(df["algo"], df["env"])) if not df.empty else set()
    table = claims_table(runs, bench, ran)
    states = (df.drop_duplicates(["algo", "env", "seed"]).groupby("status").size().to_dict()
              if not df.empty else {})
    counts = arm_summary(runs) if not runs.empty else pd.DataFrame()
    bounds = forces.bound_table(forces.read_forces(results, PROFILE), runs)
    kinds = table["verdict"].str.split(" \\(").str[0].str.replace("undecided: ", "", regex=False) if not table.empty else []
    verdicts = pd.Series(kinds).value_counts().to_dict() if len(kinds) else {}
    tested = int((table["test (fixes the verdict)"] != "").sum()) if not table.empty else 0
    text = [BEGIN, "", f"Made by `{command}` from {results} (profile `{PROFILE}`) and {bench_path}. "
            f"Runs found: {', '.join(f'{n} {s}' for s, n in sorted(states.items())) or 'none'}; only complete "
            f"runs count. Final return: the mean of a run's last 10% of evaluations; AUC: {stats.AUC_WORDS} "
            f"Intervals in the final return and AUC columns: 95% percentile bootstrap of the difference of "
            f"means (claim 2: of the sds; claim 5: of the paired change), {REPS:,} resamples, runs resampled "
            "within each arm; with 3-5 runs an arm they are too narrow to decide by (about 20% false verdicts "
            "at 3 against 3 runs of one algorithm). The verdict is fixed by the test column instead: Welch's "
            "95% t interval of the difference of means (claim 2: Brown-Forsythe's, Welch's on the mean "
            "absolute deviations from each arm's median; claim 5: Student's, on the paired change), which "
            "keep near 5% there. A level (claims 3, 5b) gets Student's 95% t interval of the mean; a "
            "model error (claim 8), its runs' range. "
            f"Fewer than {MIN_RUNS_VERDICT} complete runs in an arm leave a row undecided; a row appears only on a "
            "task where each of its arms has a run in the record, complete or not. "
            f"{tested} rows have a test; no correction is made for their number, so where no arm differed "
            "about one in twenty of them would still be decided by chance.", "",
            f"Versions the runs recorded (config.json): {versions_words(results)}.", "",
            "Verdicts: " + (", ".join(f"{n} {v}" for v, n in sorted(verdicts.items())) or "none") + ".", "",
            markdown(table) if not table.empty else "(no claim could be computed: no runs)", "",
            "Complete runs per task and arm, with their mean final return, the k their target ended at "
            "and the largest policy std they logged (a single run's number is a curve, not evidence):", "",
            markdown(counts) if not counts.empty else "(none)", "",
            f"Where the policy's means sit, per complete run with a {forces.FILE} (the paper's clipped "
            "Normal only; `record_std_forces` writes one at every checkpoint, `mave std-forces` at one): "
            "the action whose mean is at a bound (|tanh| > 0.99) at the largest share of the buffer "
            "states it sampled (2,000 by default) at the last checkpoint read, the share of all state-action means at a bound there, "
            f"and at how many checkpoints one action's mean is at a bound at {forces.PINNED:.0%} of "
            "states or more:", "",
            markdown(bounds) if not bounds.empty else "(none)", "", END]
    return "\n".join(text), table


def write(results: Path, doc: Path, bench: Path | None, command: str = "make claims") -> pd.DataFrame:
    """Replace the generated section of `doc` (the hand-written text around it is kept)."""
    if not Path(results).is_dir():
        raise ValueError(f"RESULTS folder '{results}' does not exist; nothing written")
    new, table = section(results, bench, command)
    replace_marked(doc, BEGIN, END, new, head="# The paper's claims, and what we measured\n")
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m analysis.claims", description=__doc__.split("\n")[0])
    parser.add_argument("--results", default="docs/evidence")
    parser.add_argument("--doc", default="docs/CLAIMS.md")
    parser.add_argument("--bench", default="docs/BENCHMARKS.json")
    args = parser.parse_args(argv)
    table = exit_on_bad_input(write, Path(args.results), Path(args.doc), Path(args.bench))
    print(f"wrote {args.doc}: {len(table)} rows")


if __name__ == "__main__":
    main()

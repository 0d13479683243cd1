"""The primary families fixed before their runs (Holm's correction), their rows on the page, and how a
verdict is worded with its budget."""
from __future__ import annotations

import numpy as np
import pandas as pd

from sweeps.seeds import parse_seeds  # the grid file's spelling of seeds (torch-free)

from . import stats
from .claims_plan import FAMILY_LABELS
from .claims_registry import DECIDED, MIN_RUNS_VERDICT, POLICIES, Verdict
from .claims_rows import budget_words, too_few, values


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
        budget = r["_budget"]  # kept (hidden) for the family's heading
        r["Holm p"] = p
        if min(len(x), len(y)) < MIN_RUNS_VERDICT:
            r["verdict kind"] = Verdict.TOO_FEW
            r["verdict"] = too_few(**{r["MAVE"]: len(x), r["SAC"]: len(y)})
            r["what would decide it"] = f"{MIN_RUNS_VERDICT} complete runs an arm, then the grid's seeds"
        elif p < level:
            r["verdict kind"] = Verdict.REPRODUCED if r["difference"] > 0 else Verdict.CONTRADICTED
            r["verdict"] = with_budget(str(r["verdict kind"]), budget)
            r["what would decide it"] = "this budget"
        else:
            r["verdict kind"] = Verdict.UNDECIDED
            r["verdict"] = str(Verdict.UNDECIDED)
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


def mark_family(table: pd.DataFrame, family: pd.DataFrame, key: str = "primary") -> pd.DataFrame:
    """The rows of the primary family `key` take its label and its Holm-corrected verdicts. Rows are
    matched by their keys (claims_plan's `_family`, `_arms`), never by their words."""
    table = table.copy()
    primary = f"{FAMILY_LABELS[key]} (Holm, {len(family)} tests)"
    for _, f in family.iterrows():
        hit = ((table["_family"] == key) & (table["task"] == f["task"])
               & table["_arms"].map(lambda arms: arms == (f["MAVE"], f["SAC"])))
        table.loc[hit, "family"] = primary
        table.loc[hit, "verdict"] = f["verdict"]
        table.loc[hit, "verdict kind"] = f["verdict kind"]
        if not np.isnan(f["Holm p"]):
            table.loc[hit, "test (fixes the verdict)"] += f"; p {f['p']:.3g}, Holm p {f['Holm p']:.3g}"
        table.loc[hit, "decided by"] = f["what would decide it"]
    return table


def with_budget(verdict: str, budget: str) -> str:
    """A decided verdict names the run budget that decided it ("contradicted at 100k steps"): what
    100k steps contradicts is the claim at 100k steps, not the paper's claim about late training."""
    word = verdict.split(" (")[0]
    if word in DECIDED and budget.endswith("steps"):
        return verdict.replace(word, f"{word} at {budget}", 1)
    return verdict


def family_budget(family: pd.DataFrame) -> str:
    """The budget a family's runs were trained to ("100k steps"), from its rows that have runs; ""
    before any has, and every budget named where its rows differ."""
    budgets = [b for b in dict.fromkeys(family.get("_budget", [])) if b != "no runs"]
    return " and ".join(budgets)


def is_decided(table: pd.DataFrame) -> pd.Series:
    """Which rows reproduce or contradict their claim: their verdict's kind, as the test set it."""
    return table["verdict kind"].isin(DECIDED)


def shown_family(family: pd.DataFrame) -> pd.DataFrame:
    """A family's table as the page prints it (its verdicts in words)."""
    shown = family.drop(columns=["verdict kind", *(c for c in family if c.startswith("_"))], errors="ignore")
    if not shown.empty:
        shown["Welch 95%"] = shown["Welch 95%"].map(lambda t: "" if np.isnan(t[0]) else f"[{t[0]:.0f}, {t[1]:.0f}]")
        for col in ("MAVE's mean", "SAC's mean", "difference"):
            shown[col] = shown[col].map(lambda v: "" if np.isnan(v) else f"{v:,.0f}")
        for col in ("p", "Holm p"):
            shown[col] = shown[col].map(lambda v: "" if np.isnan(v) else f"{v:.3g}")
    return shown



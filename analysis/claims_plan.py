"""The comparisons docs/CLAIMS.md makes, as the grid file declares them (sweeps/grids/evidence.yaml),
and the row each makes: one comparison is a claim, its arms, and where the grid says so its task,
seeds, profile and the words its claim names the second arm by. No comparison lives in code."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from sweeps.seeds import parse_seeds, planned_runs  # the grid file's spelling of seeds (torch-free)

from .claims_registry import CLAIMS, GRID, PROFILE, Claim
from .claims_rows import compare, cost_claim, level, model_claim, offline_keep, q_bias_claim, spread

# the primary families, each Holm-corrected on its own: the grid's keys and the label of their rows
FAMILIES = ("primary", "primary_2")
FAMILY_LABELS = {"primary": "primary", "primary_2": "primary 2"}
FIXED = " (fixed before its runs)"  # a `secondary:` row's words
STANDING = ("level", "cost")  # a number the paper gives, the bench's cost: one row each, whether or not its task ran


def read_plan(path: Path = GRID) -> dict:
    """The grid's comparisons: the primary families (`primary`, `primary_2`: each one level, Holm over
    its own comparisons), `secondary` (fixed before their runs, each with its own seeds or profile
    where it names them) and `exploratory` (every other row); and the runs it plans per arm and task."""
    grid = yaml.safe_load(Path(path).read_text()) or {}
    plan = {"primary": grid.get("primary") or {"level": 0.05, "comparisons": []},
            **{key: grid[key] for key in FAMILIES[1:] if grid.get(key)},
            "secondary": grid.get("secondary") or [], "exploratory": grid.get("exploratory") or [],
            "planned": planned_runs(grid)}
    for _, c in declared(plan):
        check(c, grid, path)
    return plan


NEEDS = {"level": ("task", "target")}  # what a test reads beyond the claim and the arms


def check(comparison: dict, grid: dict, path: Path) -> None:
    """A comparison the registry can make: a known claim, the grid's arms and tasks, what its test reads."""
    where = f"{path}: comparison {comparison}"
    if str(comparison.get("claim", "1")) not in CLAIMS:
        raise ValueError(f"{where}: claim '{comparison['claim']}' is not one of {', '.join(CLAIMS)}")
    for arm in list(comparison.get("arms") or []) + ([comparison["control"]] if comparison.get("control") else []):
        if arm not in (grid.get("algos") or []):
            raise ValueError(f"{where}: arm '{arm}' is not in the grid's algos")
    if comparison.get("task") and comparison["task"] not in (grid.get("tasks") or []):
        raise ValueError(f"{where}: task '{comparison['task']}' is not in the grid's tasks")
    for key in NEEDS.get(claim_of(comparison).test, ()):
        if key not in comparison:
            raise ValueError(f"{where}: claim {comparison['claim']}'s test needs '{key}'")


def families(plan: dict | None) -> list[str]:
    """The keys of `plan`'s primary families that name comparisons, in the grid's order."""
    return [key for key in FAMILIES if ((plan or {}).get(key) or {}).get("comparisons")]


def declared(plan: dict) -> list[tuple[str | None, dict]]:
    """Every comparison of `plan` with the family it is in (a primary family's key, "secondary", or
    None for an exploratory one), in the order of the page's rows within a claim and task."""
    out = [(key, c) for key in families(plan) for c in plan[key]["comparisons"]]
    return out + [(None, c) for c in plan.get("exploratory", [])] + [("secondary", c) for c in plan.get("secondary", [])]


def elsewhere(comparison: dict) -> bool:
    """Whether a comparison names another profile's runs than the record's own."""
    return comparison.get("profile", PROFILE) != PROFILE


def its_runs(runs: pd.DataFrame, comparison: dict, other: dict | None) -> pd.DataFrame:
    """The runs a comparison is judged on: its profile's (`other`: profile -> per_run of its complete
    runs), and of its arms only the seeds it names (a lead is tested on runs that did not suggest it)."""
    if elsewhere(comparison):
        runs = (other or {}).get(comparison["profile"], runs.iloc[0:0])
    if comparison.get("seeds"):
        arms = comparison["arms"]
        keep = ~runs["algo"].isin(arms)
        for arm, seeds in zip(arms, comparison["seeds"]):
            keep |= (runs["algo"] == arm) & runs["seed"].isin(parse_seeds(str(seeds)))
        runs = runs[keep]
    return runs


# each claim's test (Claim.test) on one comparison's runs and task
TESTS = {
    "compare": lambda claim, runs, env, c: compare(claim, runs, env, *c["arms"], b=c.get("says", c["arms"][-1])),
    "spread": lambda claim, runs, env, c: spread(claim, runs, env, *c["arms"]),
    "offline": lambda claim, runs, env, c: offline_keep(claim, runs, env, c["arms"][0], c.get("control")),
    "q_bias": lambda claim, runs, env, c: q_bias_claim(claim, runs, env, *c["arms"]),
    "model": lambda claim, runs, env, c: model_claim(claim, runs, env, c["arms"][0]),
    "level": lambda claim, runs, env, c: level(claim, runs, env, c["arms"][0], float(c["target"])),
}


def claim_of(comparison: dict) -> Claim:
    """A comparison's claim; a primary family's comparisons are claim 1's unless they say otherwise."""
    return CLAIMS[str(comparison.get("claim", "1"))]


def comparison_row(comparison: dict, family: str | None, runs: pd.DataFrame, env: str,
                   other: dict | None = None) -> dict:
    """One comparison's row on task `env`, its claim's test on its runs, keyed for its family
    (`_family`) and for the record's arms (`_arms`: those that must have run on the task; none for
    another profile's runs)."""
    claim = claim_of(comparison)
    out = TESTS[claim.test](claim, its_runs(runs, comparison, other), env, comparison)
    if comparison.get("seeds"):
        out["arms (complete runs)"] += f", seeds {' / '.join(map(str, comparison['seeds']))}"
    if family == "secondary":
        out["claim"] += FIXED
    if elsewhere(comparison):
        out["claim"] += f", profile {comparison['profile']}"
    return {**out, "_family": family, "_arms": () if elsewhere(comparison) else tuple(comparison["arms"])}


def standing_rows(plan: dict, runs: pd.DataFrame, bench: dict | None) -> list[dict]:
    """The rows made once rather than per task: the paper's numbers (on their own task, run or not)
    and the cost from make bench's record."""
    out = []
    for family, c in declared(plan):
        claim = claim_of(c)
        if claim.test == "cost":
            out += [{**r, "_family": family, "_arms": ()} for r in cost_claim(claim, bench)]
        elif claim.test in STANDING:
            out.append(comparison_row(c, family, runs, c["task"]))
    return out


def task_rows(plan: dict, runs: pd.DataFrame, env: str, ran: set[tuple[str, str]] | None,
              other: dict | None) -> list[dict]:
    """Every declared comparison's row on task `env` (those that name a task, on theirs alone), where
    each of its arms ran there: a task the grid runs with a few arms gets their rows alone. A
    comparison of another profile waits for a run of it."""
    out = []
    for family, c in declared(plan):
        if claim_of(c).test in STANDING or c.get("task", env) != env:
            continue
        if elsewhere(c) and c["profile"] not in (other or {}):
            continue
        r = comparison_row(c, family, runs, env, other)
        if ran is None or all((a, env) in ran for a in r["_arms"]):
            out.append(r)
    return out

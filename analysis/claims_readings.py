"""docs/REPRODUCTION.md's exploration-noise block: what each policy's runs show under each reading of
Table 1's "var 0.2", from the claims table's rows (claim 1 under each reading, claim N per arm)."""
from __future__ import annotations

import functools

import pandas as pd

BEGIN, END = "<!-- noise-readings:begin -->", "<!-- noise-readings:end -->"


def reading_pairs(plan: dict) -> list[tuple[str, tuple[str, str], tuple[str, str]]]:
    """(task, (mave, sac) read as a variance, (mave, sac) read as a std) for every claim-1 comparison
    of the grid whose two arms each have a claim-N comparison against their std-0.2 arm."""
    moved = {c["arms"][0]: c["arms"][1] for c in plan.get("secondary", []) + plan.get("exploratory", [])
             if str(c.get("claim")) == "N"}
    pairs = []
    for c in plan.get("secondary", []):
        if str(c.get("claim")) != "1" or not c.get("task") or c.get("profile"):
            continue
        mave, sac = c["arms"]
        if mave in moved and sac in moved:
            pairs.append((c["task"], (mave, sac), (moved[mave], moved[sac])))
    return pairs


def row_words(table: pd.DataFrame, claim: str, task: str, arms: tuple[str, str], budget: str) -> str:
    """A row's final return, test and verdict, or "not run yet" where the table has no such row."""
    if table.empty:
        return "not run yet"
    rows = table[table["claim"].str.startswith(f"{claim}.") & (table["task"] == task) & (table["budget"] == budget)
                 & table["arms (complete runs)"].str.startswith(f"{arms[0]} - {arms[1]} (")]
    if rows.empty:
        return "not run yet"
    r = rows.iloc[0]
    measured = f"{r['final return']}; {r['test (fixes the verdict)'].split(';')[0]}: " if r["final return"] else ""
    return f"{measured}{r['verdict']} ({r['arms (complete runs)'].split(' (')[1].rstrip(')')} runs)"


def noise_readings(table: pd.DataFrame, plan: dict) -> str:
    """The block: one bullet per task and policy, claim 1 under each reading, then what the
    variance reading does to each arm; final returns at the record's budget."""
    primary = table[table["family"].str.startswith("primary")] if not table.empty else table
    budget = primary["budget"].iloc[0] if not primary.empty else ""
    lines = [BEGIN, f"What the runs show under each reading (`make claims` writes this from docs/CLAIMS.md's rows: "
             f"final return at {budget or 'the record budget'}, MAVE - SAC or variance - std, the bootstrap "
             "interval, then Welch's test, which fixes the verdict):"]
    words = functools.partial(row_words, table, budget=budget)
    for task, (mave_v, sac_v), (mave, sac) in reading_pairs(plan):
        lines.append(f"- {task}, `{mave}` against `{sac}`: as a std, {words('1', task, (mave, sac))}; as a variance "
                     f"(`{mave_v}` against `{sac_v}`), {words('1', task, (mave_v, sac_v))}. The variance reading "
                     f"moves `{sac}`: {words('N', task, (sac_v, sac))}; `{mave}`: {words('N', task, (mave_v, mave))}.")
    lines.append(END)
    return "\n".join(lines)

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
from pathlib import Path

import numpy as np
import pandas as pd

from . import forces, stats
from .claims_families import family_budget, is_decided, mark_family, primary_family, shown_family, with_budget
from .claims_plan import FAMILIES, declared, elsewhere, families, read_plan, standing_rows, task_rows
from .claims_readings import BEGIN as NOISE_BEGIN, END as NOISE_END, noise_readings
from .claims_registry import CLAIMS, GRID, MIN_RUNS_VERDICT, PROFILE, REPS
from .claims_rows import budget_words, per_run, values
from .claims_runs import PLATEAU_WORDS, arm_summary, commits_words, run_table
from .load import complete_runs, load_runs, versions_words
from .pages import markdown, plural, put_marked, steps_words, update_marked, write_atomic
from .report import exit_on_bad_input


BEGIN, END = "<!-- claims:begin -->", "<!-- claims:end -->"
ANSWER_BEGIN, ANSWER_END = "<!-- answer:begin -->", "<!-- answer:end -->"
RUNS_BEGIN, RUNS_END = "<!-- runs:begin -->", "<!-- runs:end -->"

def claims_table(runs: pd.DataFrame, bench: dict | None, ran: set[tuple[str, str]] | None, plan: dict,
                 other: dict | None = None) -> pd.DataFrame:
    """One row a comparison the grid declares (`plan`, read_plan), on every task with complete runs
    where each of its arms ran (`ran`: the (algo, env) pairs with a run in the record, complete or
    not); the paper's numbers and the cost once each. The primary families' rows take their
    Holm-corrected verdicts; every row says which family it is in. `runs` is per_run of the
    complete runs; `other`, of another profile's that a comparison names."""
    tasks = sorted(runs["env"].unique()) if not runs.empty else []
    rows = [r for env in tasks for r in task_rows(plan, runs, env, ran, other)] + standing_rows(plan, runs, bench)
    order = {n: i for i, n in enumerate(CLAIMS)}
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["_order"] = table["_claim"].map(order)
    table = table.sort_values("_order", kind="stable").drop(columns="_order").reset_index(drop=True)
    table.insert(0, "family", "secondary (exploratory)")
    for key in families(plan):
        table = mark_family(table, primary_family(runs, plan, key), key)
    table["verdict"] = [with_budget(v, b) for v, b in zip(table["verdict"], table["budget"])]
    return table.drop(columns=[c for c in table if c.startswith("_")])


def family_words(key: str, spec: dict, family: pd.DataFrame) -> str:
    """A primary family's heading: what it tests, when it was fixed and what the record held then
    (the grid's `fixed`), and, where the grid states it, what it can detect."""
    tasks = list(dict.fromkeys(c["task"] for c in spec.get("comparisons", [])))
    fixed = f", fixed {spec['fixed']}" if spec.get("fixed") else ""
    level = float(spec.get("level", 0.05))
    head = ("**Does MAVE beat SAC?** The primary comparison" if key == FAMILIES[0] else
            f"**And on {', '.join(tasks[:-1])} and {tasks[-1]}?** The second primary comparison" if len(tasks) > 1 else
            f"**And on {tasks[0]}?** The second primary comparison")
    budget = family_budget(family)
    words = (f"{head}{fixed}: MAVE's final return against SAC's per task and policy{' at ' + budget if budget else ''}, "
             "Welch's test, "
             f"Holm-corrected over its {len(family)} tests at a family-wise {level:.0%}")
    if spec.get("detectable_sd"):
        words += (f"; at {spec['runs_per_arm']} runs an arm it finds, with 80% power at Holm's smallest level, a "
                  f"difference of {spec['detectable_sd']} times the arms' standard deviation (Welch's test by "
                  "Monte Carlo, normal final returns with a common sd)")
    return words + "."


def longest_words(profiles: dict[str, pd.DataFrame]) -> str:
    """How far the record's longest complete runs went, which profile holds them and how many there
    are (`profiles`: per_run of each profile's complete runs), for the page's last word on late training."""
    reach = {name: runs["last_step"].max() for name, runs in profiles.items() if not runs.empty}
    if not reach:
        return "no run of this record has it"
    name = max(reach, key=reach.get)
    runs = profiles[name]
    return (f"the record's longest runs reach {steps_words(reach[name])} (profile `{name}`: {len(runs)} complete "
            f"{plural(len(runs), 'run')} on {', '.join(sorted(runs['env'].unique()))}; its rows say what they lack)")


def answer_section(fams: dict[str, pd.DataFrame], table: pd.DataFrame, plan: dict, longest: str) -> str:
    """The page's first screen: each primary family's verdicts, what else is decided, what would
    decide the rest."""
    decided = table[(table["family"] == "secondary (exploratory)")
                    & is_decided(table)] if not table.empty else table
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
              f"stays open here needs the paper's budget (1M-3M steps): {longest}.", "",
              ANSWER_END]
    return "\n".join(lines)


def record(results: Path, bench_path: Path | None, plan: dict) -> dict:
    """What the page is made from: the record's runs (all, complete, per run), the bench record,
    which arms ran where, and the runs of the other profiles a planned comparison names."""
    df = load_runs(results, PROFILE, strict=True)
    done = complete_runs(df)
    runs = per_run(done)  # once: the claims, the arm summary and the bound table share it
    other = {}  # the runs of another profile that a planned comparison names (evidence-300k)
    other_done = {}
    for _, planned in declared(plan):
        name = planned.get("profile", PROFILE)
        if elsewhere(planned) and name not in other and (Path(results) / name).is_dir():
            other_done[name] = complete_runs(load_runs(results, name, strict=True))
            other[name] = per_run(other_done[name]) if not other_done[name].empty else runs.iloc[0:0]
    return {"df": df, "done": done, "runs": runs, "other": other, "other_done": other_done,
            "bench": json.loads(Path(bench_path).read_text()) if bench_path and Path(bench_path).exists() else None,
            "ran": set(zip(df["algo"], df["env"])) if not df.empty else set()}


def tidy(results: str | Path | None = None, bench_path: str | Path | None = None,
         plan: dict | None = None) -> pd.DataFrame:
    """docs/CLAIMS.md's claims table as a DataFrame, one row a comparison (its family, claim, task,
    arms, intervals and verdict): the rows the page renders, for a notebook or a script, with
    `verdict kind`, a `Verdict` the row's test set (filter on it, not on the verdict's words). By
    default from the committed record and bench record, wherever it is called from."""
    root = GRID.parents[2]
    plan = read_plan() if plan is None else plan
    got = record(Path(results or root / "docs" / "evidence"), Path(bench_path or root / "docs" / "BENCHMARKS.json"), plan)
    return claims_table(got["runs"], got["bench"], got["ran"], plan, got["other"])


def section(results: Path, bench_path: Path | None, command: str, plan: dict | None = None) -> tuple[dict, pd.DataFrame]:
    """The page's three generated parts (answer, tables, runs), by marker, and the claims table."""
    plan = read_plan() if plan is None else plan
    got = record(results, bench_path, plan)
    df, done, runs, other = got["df"], got["done"], got["runs"], got["other"]
    other_tables = []  # the other profiles' per-run tables, below the record's own
    for name, longer in got["other_done"].items():
        if not longer.empty:
            other_tables += ["", f"Every complete run of profile `{name}`:", "",
                             markdown(run_table(longer, other[name], results, name))]
    table = claims_table(runs, got["bench"], got["ran"], plan, other)
    fams = {key: primary_family(runs, plan, key) for key in families(plan)} if not runs.empty else {}
    states = (df.drop_duplicates(["algo", "env", "seed"]).groupby("status").size().to_dict()
              if not df.empty else {})
    counts = arm_summary(runs) if not runs.empty else pd.DataFrame()
    bounds = forces.bound_table(forces.read_forces(results, PROFILE), runs)
    verdicts = table["verdict kind"].map(str).value_counts().to_dict() if not table.empty else {}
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
            markdown(table.drop(columns="verdict kind")) if not table.empty else "(no claim could be computed: no runs)", "",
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
    longest = longest_words({PROFILE: runs, **other})
    return {"answer": answer_section(fams, table, plan, longest), "claims": "\n".join(text),
            "runs": "\n".join(runs_text), "readme": readme_section(fams, table, plan, other),
            "noise": noise_readings(table, plan)}, table


MARKERS = {"answer": (ANSWER_BEGIN, ANSWER_END), "claims": (BEGIN, END), "runs": (RUNS_BEGIN, RUNS_END)}
README_BEGIN, README_END = "<!-- evidence:begin -->", "<!-- evidence:end -->"


def decided_words(r: pd.Series) -> str:
    """One decided row for the README: its claim, task, arms and verdict, which names the budget
    that decided it, so that two rows of one claim on one task read apart."""
    arms = r["arms (complete runs)"].split(" (")[0]  # without the run counts
    return f"claim {r['claim'].split('.')[0]} on {r['task']} ({arms}): {r['verdict']}"


def longer_rows(table: pd.DataFrame, plan: dict, other: dict[str, pd.DataFrame]) -> list[tuple[int, str]]:
    """The planned comparisons at another profile's budget (300k, 1M) that have runs of both arms:
    each table row's index and its README words, the arms' means beside the verdict, decided or not."""
    out = []
    for _, c in declared(plan):
        if not elsewhere(c) or c["profile"] not in other:
            continue
        runs, (a, b), env = other[c["profile"]], c["arms"], c["task"]
        x, y = values(runs, a, env, "final_return"), values(runs, b, env, "final_return")
        mine = runs[runs["algo"].isin((a, b)) & (runs["env"] == env)]
        if not (len(x) and len(y)):
            continue
        budget = budget_words(mine)  # the row's key with its task and arms: the budget its runs reached
        hit = table[(table["task"] == env) & (table["budget"] == budget)
                    & table["arms (complete runs)"].str.startswith(f"{a} - {b} (")]
        for i, r in hit.iterrows():
            out.append((i, f"{env} at {budget}: `{a}` {x.mean():,.0f} against `{b}` {y.mean():,.0f} "
                           f"({len(x)} / {len(y)} runs): {r['verdict']}"))
    return out


def readme_section(fams: dict[str, pd.DataFrame], table: pd.DataFrame, plan: dict,
                   other: dict[str, pd.DataFrame]) -> str:
    """The README's evidence bullets, from the same tables as the claims page's first screen: both
    primary families, the longer runs' rows whatever their verdict, then the other decided rows."""
    lines = [README_BEGIN]
    for key, family in fams.items():
        which = "the primary comparison" if key == FAMILIES[0] else "the second primary comparison"
        budget = family_budget(family)
        head = (f"At {budget}, " if budget else "") + which
        lines.append(("**Does MAVE beat SAC?** " if key == FAMILIES[0] else "") + head[:1].upper() + head[1:]
                     + " of [docs/CLAIMS.md](docs/CLAIMS.md) (Welch's test, Holm-corrected over its "
                     f"{len(family)} rows):")
        for _, r in family.iterrows():
            mave, sac = r["MAVE's mean"], r["SAC's mean"]
            lines.append(f"- {r['task']}, {r['policy']}: not run yet." if np.isnan(mave) or np.isnan(sac) else
                         f"- {r['task']}, {r['policy']}: `{r['MAVE']}` {mave:,.0f} against `{r['SAC']}` {sac:,.0f} "
                         f"({r['runs']} runs): {r['verdict']}.")
    longer = longer_rows(table, plan, other) if not table.empty else []
    if longer:
        lines.append("- Longer runs, MAVE against SAC (secondary, exploratory, uncorrected): "
                     + "; ".join(words for _, words in longer) + ".")
    decided = table[(table["family"] == "secondary (exploratory)") & is_decided(table)
                    & ~table.index.isin([i for i, _ in longer])]
    words = [decided_words(r) for _, r in decided.iterrows()]
    other_word = "other " if longer else ""
    lines.append(f"- {len(decided)} {other_word}secondary {plural(len(decided), 'row')} decided "
                 "(exploratory, uncorrected)" + (": " + "; ".join(words) if words else "") + ".")
    lines.append(README_END)
    return "\n".join(lines)


def write(results: Path, doc: Path, bench: Path | None, command: str = "make claims", plan: dict | None = None,
          readme: Path | None = None, reproduction: Path | None = None) -> pd.DataFrame:
    """Replace the generated sections of `doc` (the hand-written text around them is kept), the
    evidence bullets of `readme` and the noise readings of `reproduction` where they have their markers."""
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
    update_marked(reproduction, NOISE_BEGIN, NOISE_END, parts["noise"])
    return table


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m analysis.claims", description=__doc__.split("\n")[0])
    parser.add_argument("--results", default="docs/evidence")
    parser.add_argument("--doc", default="docs/CLAIMS.md")
    parser.add_argument("--bench", default="docs/BENCHMARKS.json")
    parser.add_argument("--readme", default="README.md", help="whose evidence bullets to rewrite")
    parser.add_argument("--reproduction", default="docs/REPRODUCTION.md", help="whose noise readings to rewrite")
    args = parser.parse_args(argv)
    table = exit_on_bad_input(write, Path(args.results), Path(args.doc), Path(args.bench), "make claims", None,
                              Path(args.readme), Path(args.reproduction))
    print(f"wrote {args.doc}: {len(table)} rows")


if __name__ == "__main__":
    main()

"""`make figures`: every figure and the statistics, from the CSVs that exist; trains nothing."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from . import figures, stats
from .load import complete_runs, load_runs, profiles_present, read_costs
from .pages import markdown


def choose_profile(results: Path, profile: str | None) -> str:
    """The profile to draw: the one asked for, else the only one there is; ValueError otherwise."""
    results = Path(results)
    if not results.is_dir():
        raise ValueError(f"RESULTS folder '{results}' does not exist; nothing drawn")
    present = profiles_present(results)
    if profile:
        if profile not in present:
            raise ValueError(f"no runs of profile '{profile}' under {results} "
                             f"(it holds: {', '.join(present) or 'no runs'}); nothing drawn")
        return profile
    if not present:
        raise ValueError(f"no runs under {results}; nothing drawn")
    if len(present) > 1:
        raise ValueError(f"{results} holds the profiles {', '.join(present)}; choose one with PROFILE=")
    return present[0]


def exit_on_bad_input(fn, *args) -> object:
    """fn(*args), or one `error:` line and exit 2 where it raises ValueError (docs/DESIGN.md "Reliability")."""
    try:
        return fn(*args)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)


def write_stats(df: pd.DataFrame, out: Path, profile: str) -> list[Path]:
    """stats.md and its CSVs, from complete runs only; unfinished runs are counted, not used."""
    finals = stats.final_returns(complete_runs(df))
    summary = stats.summary_table(finals)
    improvement = stats.improvement_table(finals)
    aggregate, tasks = stats.aggregate_table(finals)
    refs = stats.reference_scores()
    unfinished = df[df["status"] != "complete"].drop_duplicates(["algo", "env", "seed"]) if "status" in df else df.iloc[:0]
    out.mkdir(parents=True, exist_ok=True)
    summary.to_csv(out / "stats.csv", index=False)
    improvement.to_csv(out / "stats_improvement.csv", index=False)
    text = [f"# Final-return statistics ({profile or 'all'} profile)", "",
            "Final return: a run's mean evaluation return over its last 10% of evaluations; only "
            "complete runs (those with DONE) count"
            + (f", and {len(unfinished)} unfinished or failed runs are left out" if len(unfinished) else "")
            + f". Intervals: a task's mean, Student's 95% t interval; the IQM, the probability of "
            f"improvement and the aggregates, 95% percentile bootstrap (rliable's), {stats.BOOTSTRAP_REPS:,} "
            "resamples, stratified by task, which with 5-10 runs an arm covers less than its 95% (a "
            f"mean's covered 85-91% in simulation); all left blank below {stats.MIN_RUNS_INTERVAL} runs. IQM: "
            "mean of the middle 50% of runs (rliable's estimators).", "",
            "## Per task and algorithm", "", markdown(summary), "",
            "## Probability that MAVE's final return beats each baseline's", "",
            markdown(improvement, 3) if not improvement.empty else "(no task where both ran)", "",
            "## Aggregate over tasks", "",
            "Scores are normalised per task by fixed reference scores (analysis/reference_scores.csv): "
            "0 is a uniform-random policy's return, 1 a named reference's ("
            + ", ".join(f"{env}: {r['reference_name']} {r['reference']:.0f}, random {r['random']:.0f}"
                        for env, r in refs.iterrows())
            + "). The aggregate mean is the mean of per-task means; the IQM pools every run's score. "
            f"Every algorithm is aggregated over the same tasks, those all of them ran: "
            f"{', '.join(tasks) or 'none'}.", "",
            markdown(aggregate, 3) if not aggregate.empty else "(no task that every algorithm ran)", ""]
    (out / "stats.md").write_text("\n".join(text))
    return [out / "stats.md", out / "stats.csv", out / "stats_improvement.csv"]


def render_all(results: Path, out: Path, profile: str | None = None,
               smooth: int = 1) -> tuple[pd.DataFrame, list[Path]]:
    """Load the runs of one profile, then write every figure and table; returns both.

    Every check comes before the first file is written: a missing RESULTS, a profile with no
    runs or an unreadable eval.csv raises ValueError and leaves FIGURES as it was.
    """
    results, out = Path(results), Path(out)
    profile = choose_profile(results, profile)
    df = load_runs(results, profile, strict=True)
    if profile.startswith("evidence"):  # its own arms (sweeps/grids/evidence.yaml), at 100k or 300k
        written = figures.evidence_figures(df, out, profile, smooth, read_costs(results, profile))
    else:
        costs = read_costs(results, profile)  # where `mave plan --costs` priced the curves not run
        written = figures.figure2(df, out, profile or "", smooth, costs)
        if df["algo"].isin([a for a in figures.FIGURE2_REF if a.endswith("-ref")]).any():
            written += figures.figure2_ref(df, out, profile or "", smooth)
        written += figures.figure4(df, out, profile or "", smooth, costs=costs)
        written += figures.mechanism(df, out, profile or "", smooth)
    if profile in ("validate", "validate-100k"):  # the validation grid's pairs, one figure per task
        from . import validation
        grid = validation.GRID.parent / f"{profile}.yaml"
        written += validation.pair_figures(complete_runs(df), out / "validate", *validation.read_grid(grid), profile)
    written += write_stats(df, out, profile or "")
    return df, written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__)
    parser.add_argument("--results", default="results")
    parser.add_argument("--figures", default=None,
                        help="where to draw (default: <results>/<profile>/figures, beside the runs)")
    parser.add_argument("--profile", default=None)
    parser.add_argument("--smooth", type=int, default=1,
                        help="moving average over this many evaluations per seed (1: none)")
    args = parser.parse_args(argv)
    try:
        if args.smooth < 1:
            raise ValueError(f"SMOOTH takes a whole number of at least 1, got {args.smooth}")
        results = Path(args.results)
        profile = choose_profile(results, args.profile)
        figures_dir = Path(args.figures) if args.figures else results / profile / "figures"
        df, written = render_all(results, figures_dir, profile, args.smooth)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    n = 0 if df.empty else df.groupby(["algo", "env", "seed"]).ngroups
    print(f"drew {n} runs from {args.results} into {figures_dir}: " + ", ".join(p.name for p in written))


if __name__ == "__main__":
    main()

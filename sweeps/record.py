"""The verbs that train into the committed record and regenerate its pages: `mave evidence`,
`claims`, `validate`, `validate-100k`, `fidelity`, and the benchmarks, `bench` and `bench-plan`.

Each does what its make target does (the Makefile calls these); a verb's training part keeps
going past a failed run, as make's `-` does, and its exit status says whether one failed.
"""
from __future__ import annotations

import sys
from pathlib import Path

from . import spec
from .verbs import train, train_readings


def figures(args) -> None:
    """`mave figures`: every figure and table from the CSVs there are; trains nothing."""
    from analysis.report import main as render
    render(["--results", args.results] + (["--figures", args.figures] if args.figures else [])
           + (["--profile", args.profile] if args.profile else []) + (["--smooth", args.smooth] if args.smooth else []))


def claims_page(record: str) -> None:
    from analysis.claims import main as claims
    claims(["--results", record, "--doc", "docs/CLAIMS.md", "--bench", "docs/BENCHMARKS.json"])


def claims(args) -> None:
    """`mave claims`: docs/CLAIMS.md from the committed evidence record; trains nothing."""
    claims_page(args.record)


def price_unrun_curves(record: str, profile: str) -> None:
    """<record>/<profile>/plan_costs.csv: one run's core-hours per (algorithm, task) of Figures 2
    and 4 and the evidence grid, from make bench's record, for the figures' notes on the curves they
    have no run of: every algorithm on every task of its grid, an arm the grid keeps to some tasks
    (`seeds_of`) included, since its panel on the others names it too."""
    from . import cost

    rates, known = cost.recorded_rates(), spec.algorithms()
    for grid in ("figure2", "ablations", "evidence"):
        table = spec.load_grid(grid)
        configs = [spec.build_config(a, t, 0, profile) for a in table["algos"] if a in known for t in table["tasks"]]
        cost.write_costs(Path(record) / profile / "plan_costs.csv", cost.run_costs(configs, rates))


def evidence(args) -> None:
    """`mave evidence`: train the evidence grid's missing runs, copy the finished ones into the
    record (never a checkpoint), price the runs the figures lack, redraw the figures and CLAIMS.md."""
    from analysis.load import copy_record
    from analysis.report import main as render

    status = train("evidence", args)
    print(copy_record(args.results, args.record, args.profile, done_only=True), f"finished runs in {args.record}")
    price_unrun_curves(args.record, args.profile)
    render(["--results", args.record, "--figures", f"{args.record_figures}/{args.profile}", "--profile", args.profile])
    claims_page(args.record)
    sys.exit(status)


def validate(args) -> None:
    """`mave validate` (30k steps) and `mave validate-100k`: train the pairs, then their verdicts
    into docs/VALIDATION.md; the runs' record files go to docs/validation/."""
    from analysis.validation import main as report

    status = train(args.verb, args)
    report(["--profile", args.verb, "--results", args.results, "--out", "docs/VALIDATION.md",
            "--figures", f"{args.record_figures}/validate", "--record", "docs/validation"])
    sys.exit(status)


def fidelity(args) -> None:
    """`mave fidelity`: docs/REPRODUCTION.md's fidelity measurements, then their report."""
    from analysis.fidelity import main as report
    from mave.diagnostics import measure_run

    status = train_readings("fidelity", args)
    for run in sorted(Path(args.results).glob("fidelity/*/fidelity/mave-lin/*/seed_*")):
        try:
            measure_run(run)  # its model_terminals.csv, which the report reads
        except (ValueError, OSError) as err:  # a run without a checkpoint: the report says it lacks the numbers
            print(f"warning: {err}", file=sys.stderr)
    report(["--results", f"{args.results}/fidelity", "--figures", f"{args.record_figures}/fidelity",
            "--biased", "docs/fidelity-biased"])
    sys.exit(status)


def bench(args) -> None:
    """`mave bench`: steps/s against SB3 and SBX, into docs/BENCHMARKS.md (`make bench` installs SBX first)."""
    from bench.__main__ import main as measure
    measure([arg for name in ("tasks", "repeats", "algos") if getattr(args, name)
             for arg in (f"--{name}", getattr(args, name))])


def bench_plan(args) -> None:
    """`mave bench-plan`: the rates `mave plan` needs beyond the pairs, and one model fit per task."""
    from bench.model_fit import main as fits
    from bench.plan_rates import main as rates
    rates([])
    fits([])

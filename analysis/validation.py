"""docs/VALIDATION.md: pairs of implementations at a budget where agents learn, each with a verdict.

The pairs, each task's learning threshold, and (sweeps/grids/validate-100k.yaml) an equivalence
margin and a published curve are data in the grid file. For each task and pair, over complete runs
only: the final return (mean of a run's last 10% of evaluations), the area under its learning
curve, the difference of each between the two arms with Welch's 95% t interval (stats.welch_ci),
and a verdict (`verdict`):
- "did not learn": every run of both arms ends below the task's threshold ("<arm> did not learn":
  every run of that arm does, and not of the other);
- "not one algorithm" (a grid with `one_algorithm: true`): the two arms' runs recorded other settings
  in config.json than the code that trains them (`differs_in` names them), so nothing is judged;
- "too few runs": an arm has fewer than MIN_RUNS_PAIR runs; "no spread": no interval to judge by;
- "equivalent" (a grid with a margin): the 90% Welch interval lies inside +-margin x the reference
  arm's mean final return (two one-sided tests at 5%);
- "ours worse" / "ours better": the 95% interval excludes 0;
- otherwise "not shown equal with n runs" (a margin: with the runs an arm the measured spread would
  need) or "not shown different with n runs" (no margin).
A verdict that judges, read before both arms have the grid's planned runs, ends in "(interim: ...)".
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sweeps.seeds import planned_runs  # the grid file's spelling of seeds (torch-free)

from . import stats
from .load import complete_runs, copy_record, load_runs, recorded_settings, run_configs, versions_words
from .model_fits import internals_table, read_fits
from .pages import markdown, replace_marked, update_marked

GRID = Path(__file__).resolve().parent.parent / "sweeps" / "grids" / "validate.yaml"
# the generated part of docs/VALIDATION.md; text outside the markers is hand-written and kept
BEGIN, END = "<!-- validation:begin -->", "<!-- validation:end -->"


MIN_RUNS_PAIR = 3  # an arm's complete runs below which a pair is not judged
TOO_FEW = f"too few runs ({MIN_RUNS_PAIR} an arm needed)"


def read_grid(path: Path = GRID) -> tuple[list[tuple[str, str]], dict[str, float]]:
    """(ours, reference) pairs and {task: learning threshold} of a validation grid."""
    grid = yaml.safe_load(Path(path).read_text())
    return [tuple(p) for p in grid["pairs"]], {k: float(v) for k, v in grid["learning_threshold"].items()}


def runs_needed(x: np.ndarray, y: np.ndarray, bound: float, level: float = 0.90, most: int = 1000) -> int | None:
    """Runs an arm at which the `level` Welch interval of the difference fits inside +-bound with 80%
    power, at the measured difference and variances; None where the measured difference is itself
    outside it (stats.runs_for_equivalence)."""
    return stats.runs_for_equivalence(x, y, bound, level, 0.8, most)


def verdict(x: np.ndarray, y: np.ndarray, threshold: float, ours: str, theirs: str,
            margin: float | None = None) -> str:
    """The pair's verdict; learning is judged before any difference (the module's docstring)."""
    ours_learned, theirs_learned = bool((x >= threshold).any()), bool((y >= threshold).any())
    if not ours_learned and not theirs_learned:
        return "did not learn"
    if not ours_learned:
        return f"{ours} did not learn"
    if not theirs_learned:
        return f"{theirs} did not learn"
    n = min(len(x), len(y))
    if n < MIN_RUNS_PAIR:
        return TOO_FEW
    lo, hi = stats.welch_ci(x, y)
    if np.isnan(lo):
        return "no spread: undecided"
    if margin is not None:
        bound = margin * abs(y.mean())
        lo90, hi90 = stats.welch_ci(x, y, 0.90)
        if -bound < lo90 and hi90 < bound:
            return f"equivalent (within +-{bound:.0f})"
    if hi < 0:
        return "ours worse"
    if lo > 0:
        return "ours better"
    runs = f"{n} runs" if len(x) == len(y) else f"{len(x)} and {len(y)} runs"
    if margin is None:
        return f"not shown different with {runs}"
    bound = margin * abs(y.mean())
    need = runs_needed(x, y, bound)
    if need:
        return f"not shown equal with {runs} (about {need} an arm for 80% power, if the difference and spread are as measured)"
    return (f"not shown equal with {runs} (the measured difference, {x.mean() - y.mean():.0f}, lies outside the "
            f"margin of +-{bound:.0f}: more runs would move this toward a difference, not toward equal)")


def settings_differ(ours: list[dict], theirs: list[dict]) -> str:
    """"warmup_steps 25000 / 5000": each setting (load.NOT_SETTINGS aside) in which the two arms' runs
    recorded other values, with each arm's values; "" where every setting agrees. A key that only
    some runs recorded (added to the config after they ran) is compared where present."""
    a, b = recorded_settings(ours), recorded_settings(theirs)
    return "; ".join(f"{key} {','.join(sorted(a[key]))} / {','.join(sorted(b[key]))}"
                     for key in sorted(a.keys() & b.keys()) if a[key] != b[key])


def arm_configs(configs: dict, algo: str, env: str, seeds) -> list[dict]:
    """The recorded configs of an arm's runs ({} for a run without config.json)."""
    return [configs.get((algo, env, int(seed)), {}) for seed in seeds]


def comparison(finals: pd.DataFrame, areas: pd.DataFrame, pairs, thresholds: dict,
               margin: float | None = None, configs: dict | None = None,
               planned: dict | None = None) -> pd.DataFrame:
    """One row per task and pair. With `configs` ({(algo, env, seed): config}) the pair's runs are
    held to one algorithm: a row whose arms recorded other settings says so and is not judged. With
    `planned` ({(algo, env): runs}) a verdict read before both arms have their planned runs says
    it is interim."""
    rows = []
    for env in sorted(finals["env"].unique()):
        threshold = thresholds.get(env)
        for ours, theirs in pairs:
            pick = lambda t, a, col: t[(t["env"] == env) & (t["algo"] == a)][col].to_numpy(float)  # noqa: E731
            x, y = pick(finals, ours, "final_return"), pick(finals, theirs, "final_return")
            if len(x) == 0 or len(y) == 0 or threshold is None:
                continue
            lo, hi = stats.welch_ci(x, y)
            ax, ay = pick(areas, ours, "auc"), pick(areas, theirs, "auc")
            auc_lo, auc_hi = stats.welch_ci(ax, ay)
            differ = "" if configs is None else settings_differ(
                *(arm_configs(configs, a, env, pick(finals, a, "seed")) for a in (ours, theirs)))
            judged = ("not one algorithm (see differs_in)" if differ
                      else verdict(x, y, threshold, ours, theirs, margin))
            if not differ and judged != TOO_FEW:  # a pair that is not judged has nothing provisional
                judged += stats.interim(min(len(x), len(y)),
                                        min((planned or {}).get((a, env), 0) for a in (ours, theirs)))
            rows.append({"env": env, "ours": ours, "reference": theirs, "runs": f"{len(x)} / {len(y)}",
                         "learned": f"{int((x >= threshold).sum())} / {int((y >= threshold).sum())}",
                         "threshold": threshold, "ours_final": x.mean(), "ref_final": y.mean(),
                         "final_diff": x.mean() - y.mean(), "final_ci": f"[{lo:.0f}, {hi:.0f}]",
                         "final_ci90": "[{:.0f}, {:.0f}]".format(*stats.welch_ci(x, y, 0.90)),
                         "ours_auc": ax.mean(), "ref_auc": ay.mean(),
                         "auc_diff": ax.mean() - ay.mean(), "auc_ci": f"[{auc_lo:.0f}, {auc_hi:.0f}]",
                         "differs_in": differ, "verdict": judged})
    return pd.DataFrame(rows)


def published_points(df: pd.DataFrame, published: dict, window: float, offset: float = 0) -> pd.DataFrame:
    """Each run of an arm with a published curve (finished or not), at each published step: the
    mean of its evaluations within +-window steps, and where that lies against the published band;
    with an `offset`, the same at step + offset (`ours_late`, `where_late`: the published curve's
    step counter read as leaving out the first `offset` steps)."""
    rows = []
    for algo, tasks in (published or {}).items():
        for env, points in tasks.items():
            runs = df[(df["algo"] == algo) & (df["env"] == env)]
            for seed, run in runs.groupby("seed"):
                row = {"algo": algo, "env": env, "seed": int(seed), "status": run["status"].iloc[0],
                       "last_step": int(run["step"].max())}
                for p in points:
                    got, where = band_at(run, p, p["step"], window)
                    out = {**row, "step": int(p["step"]),
                           "published": f"{p['mean']:.0f} [{p['low']:.0f}, {p['high']:.0f}]", "ours": got, "where": where}
                    if offset:
                        out["ours_late"], out["where_late"] = band_at(run, p, p["step"] + offset, window)
                    rows.append(out)
    return pd.DataFrame(rows)


def band_at(run: pd.DataFrame, point: dict, step: float, window: float) -> tuple[float, str]:
    """A run's mean return over its evaluations within +-window of `step`, and where it lies against
    the published band of `point` (nan and "not reached" until the run is past the window's end, or
    finished past `step`: a part of the window is not the mean the rule names)."""
    last = run["step"].max()
    covered = last >= step + window or (last >= step and run["status"].iloc[0] == "complete")
    near = run[(run["step"] - step).abs() <= window]["return_mean"]
    got = near.mean() if covered and len(near) else np.nan
    return got, ("not reached" if np.isnan(got) else "below" if got < point["low"]
                 else "above" if got > point["high"] else "inside")


def pair_figures(df: pd.DataFrame, out: Path, pairs, thresholds, profile: str = "validate",
                 published: dict | None = None) -> list[Path]:
    """One learning-curve figure per task: a panel per pair, mean +/- one sd over seeds, and the
    task's learning threshold as a dotted line; an arm with a published curve gets a panel of its own
    with the published means and their band."""
    from . import figures as fig_lib
    plt = fig_lib.plt
    written = []
    for env in sorted(df["env"].unique()):
        panels = [(ours, theirs) for ours, theirs in pairs]
        curves = [(algo, tasks[env]) for algo, tasks in (published or {}).items() if env in tasks]
        fig, axes = plt.subplots(1, len(panels) + len(curves), figsize=(3.6 * (len(panels) + len(curves)) + 0.6, 3.4),
                                 squeeze=False)
        handles = []
        for ax, (ours, theirs) in zip(axes[0], panels):
            handles += fig_lib.draw_panel(ax, df, env, [ours, theirs])
            if env in thresholds:
                ax.axhline(thresholds[env], color="gray", ls=":", lw=1)
            ax.set_title(f"{ours} against {theirs}", fontsize=9)
        for ax, (algo, points) in zip(axes[0][len(panels):], curves):
            handles += fig_lib.draw_panel(ax, df, env, [algo])
            steps = [p["step"] for p in points]
            ax.errorbar(steps, [p["mean"] for p in points],
                        yerr=[[p["mean"] - p["low"] for p in points], [p["high"] - p["mean"] for p in points]],
                        fmt="ks", ms=4, capsize=3, lw=1)
            ax.set_title(f"{algo} against the published curve (squares, +-1 sd)", fontsize=9)
        axes[0][0].set_ylabel("average return")
        bottom = fig_lib.shared_legend(fig, handles, ncol=3)
        fig.suptitle(f"Validation, {env} ({profile} profile): {fig_lib.band_words(df[df['env'] == env], 1)}\n"
                     "dotted horizontal: the learning threshold", fontsize=10)
        fig.tight_layout(rect=(0, bottom, 1, 1))
        written += fig_lib.save(fig, Path(out), f"{profile}-{env}")
    return written


# what each validation profile's pairs are, for the generated section's opening line
ABOUT = {
    "validate": "Each pair is run at 30k steps on Hopper-v5 and HalfCheetah-v5 with the two-net actor and the "
                "profile's warm-up. `sac-ref` and `sb3-sac` are one algorithm (squashed policy, alpha tuned "
                "toward -|A|, no added noise), as are `td3-ref` and `sb3-td3` (target actor at tau 0.005, noise "
                "0.1); `sac` against `sac-ref` measures what the paper's settings change, and `mave-lin` against "
                "`sac` what MAVE adds.",
    "validate-100k": "Each pair is run at 100k steps on Hopper-v5 and HalfCheetah-v5, `sac-ref` and `sb3-sac` with "
                     "SB3's actor and rl-zoo's learning_starts of 10,000, `td3-ref` and `sb3-td3` with sfujim/TD3's "
                     "25,000 uniformly random start steps; `mbpo-ref` is held against MBPO's "
                     "published Hopper curve.",
}


def markers(profile: str) -> tuple[str, str]:
    """The generated section of one validation profile in docs/VALIDATION.md."""
    if profile == "validate":
        return BEGIN, END
    return f"<!-- validation:{profile}:begin -->", f"<!-- validation:{profile}:end -->"


# the README's bullet on the 100k validation, generated from the same tables as the page
README_BEGIN, README_END = "<!-- validation-100k:begin -->", "<!-- validation-100k:end -->"


def readme_bullet(table: pd.DataFrame, points: pd.DataFrame) -> str:
    """What the 100k validation shows, one bullet: each pair's verdict per task, then each run held
    against a published curve, where it is at each published step (or how far it has got)."""
    pairs = [f"`{r.ours}` against `{r.reference}` on {r.env} ({r.runs} runs): {r.verdict}"
             for r in table.itertuples()] if not table.empty else ["no pair has complete runs on both sides yet"]
    curves = []
    for (algo, env, seed), run in (points.groupby(["algo", "env", "seed"]) if not points.empty else []):
        at = [f"{r.step // 1000}k {r.where} ({r.ours:,.0f} against {r.published})" for r in run.itertuples()
              if r.where != "not reached"]
        going = "" if run["status"].iloc[0] == "complete" else f" (at {run['last_step'].iloc[0]:,} steps so far)"
        curves.append(f"`{algo}` {env} seed {seed}: " + ("; ".join(at) if at else "no published step reached yet") + going)
    return "\n".join([README_BEGIN, "- **Implementations at 100k steps** ([docs/VALIDATION.md](docs/VALIDATION.md), "
                      "an equivalence margin fixed before the runs): " + "; ".join(pairs) + ". Against MBPO's "
                      "published Hopper curve: " + ("; ".join(curves) if curves else "no run yet") + ".", README_END])


def write(results: Path, out: Path, command: str, figures_dir: Path | None = None,
          profile: str = "validate", grid: Path = GRID, readme: Path | None = None) -> str:
    spec = yaml.safe_load(Path(grid).read_text())
    pairs, thresholds = read_grid(grid)
    margin, published = spec.get("margin"), spec.get("published") or {}
    df = load_runs(results, profile)
    done = complete_runs(df)
    finals = stats.final_returns(done)
    one_algorithm = bool(spec.get("one_algorithm"))
    table = comparison(finals, stats.curve_areas(done), pairs, thresholds, margin,
                       run_configs(results, profile) if one_algorithm else None, planned_runs(spec))
    offset = float(spec.get("published_offset", 0))
    points = published_points(df, published, float(spec.get("published_window", 2500)), offset)
    internals = internals_table(read_fits(results, profile), df) if published else pd.DataFrame()
    states = df.drop_duplicates(["algo", "env", "seed"]).groupby("status").size().to_dict()
    if figures_dir is not None and not df.empty:
        pair_figures(df if published else done, figures_dir, pairs, thresholds, profile, published)
    shown = ["env", "ours", "reference", "runs", "learned", "ours_final", "ref_final", "final_diff",
             "final_ci"] + (["final_ci90"] if margin is not None else []) + [
             "ours_auc", "ref_auc", "auc_diff", "auc_ci"] + (["differs_in"] if one_algorithm else []) + ["verdict"]
    rule = (f"Verdicts: the rule above, margin +-{margin:.0%} of the reference arm's mean final return."
            if margin is not None else
            "Intervals: Welch's 95% t interval of the difference of means; with 3 runs an arm it is wide, so "
            "\"not shown different\" says the runs cannot tell the two apart, not that they are alike.")
    if one_algorithm:
        rule += (" `differs_in`: the settings in which the pair's runs recorded other values in config.json than "
                 "the code that trains them (empty for one algorithm); a pair with any is not judged.")
    begin, end = markers(profile)
    text = "\n".join([
        begin, "",
        f"Made by `{command}` from the runs of profile `{profile}` (sweeps/grids/{Path(grid).name}, "
        f"sweeps/profiles/{profile}.yaml). Versions (from the runs' config.json): "
        + versions_words(results / profile) + ".", "",
        ABOUT.get(profile, ""), "",
        "Final: the mean return of a run's last 10% of evaluations. AUC: " + stats.AUC_WORDS + " " + rule +
        " `learned`: runs at or above the task's learning threshold (" +
        ", ".join(f"{env} {v:.0f}" for env, v in sorted(thresholds.items())) +
        "), fixed in the grid file before the runs. Only complete runs count in a pair.", "",
        markdown(table[shown], 1) if not table.empty else "(no pair has complete runs on both sides yet)", "",
        *(["Against the published curve (every run, finished or not)" + (
            f"; `ours_late` and `where_late`, exploratory, at the published step + {offset:,.0f} (the "
            "published counter read as leaving out the authors' initial exploration steps, which ours counts; "
            "the verdict is `where`)" if offset else "") + ":", "",
           markdown(points, 0) if not points.empty else "(no run yet)", ""] if published else []),
        *(["What the model-based runs' models and rollouts did, per 10k env steps (every run, finished or "
           "not; each fit's row of the run's model_fits.csv, and its evaluations in the same steps): the "
           "elites' mean holdout MSE at each fit, the rollout lengths of the task's schedule, the share of "
           "rollouts the termination rule let run their full length, the imagined transitions a fit added, "
           "the model buffer after the window's last fit, and from eval.csv the return, q_bias and the "
           "model's one-step state error on evaluation episodes (states it was not trained on):", "",
           markdown(internals), ""] if not internals.empty else []),
        f"Runs found: {', '.join(f'{n} {s}' for s, n in sorted(states.items())) or 'none'}.", "",
        "Per algorithm (complete runs):", "", markdown(stats.summary_table(finals), 1) if not finals.empty else "(none)", "",
        end])
    replace_marked(out, begin, end, text, head="# Validation: our implementations against outside references\n")
    if published:
        update_marked(readme, README_BEGIN, README_END, readme_bullet(table, points))
    return text


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m analysis.validation")
    p.add_argument("--results", default="results")
    p.add_argument("--profile", default="validate", help="validate (30k steps) or validate-100k")
    p.add_argument("--out", default="docs/VALIDATION.md")
    p.add_argument("--command", default=None)
    p.add_argument("--figures", default="paper_figures/validate")
    p.add_argument("--record", default=None, help="copy the runs' record files here, then draw from them")
    p.add_argument("--readme", default="README.md", help="whose validation bullet to rewrite (validate-100k)")
    args = p.parse_args(argv)
    results = Path(args.results)
    grid = GRID.parent / f"{args.profile}.yaml"
    if not grid.exists():
        raise SystemExit(f"error: no validation grid {grid.name}; choose --profile validate or validate-100k")
    if not (results / args.profile).is_dir():
        raise SystemExit(f"error: no {args.profile} runs under {results}; run make {args.profile} first")
    command = args.command or f"make {args.profile}"
    if args.record:  # the page is drawn from the record, so it shows what is committed
        print(f"copied {copy_record(results, Path(args.record), args.profile)} runs into {args.record}")
        results = Path(args.record)
    print(write(results, Path(args.out), command, Path(args.figures), args.profile, grid, Path(args.readme)))


if __name__ == "__main__":
    main()

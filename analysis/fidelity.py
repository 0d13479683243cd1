"""docs/REPRODUCTION.md's fidelity measurements, from the runs `make fidelity` trained.

RESULTS/<reading>/fidelity/<algo>/<env>/seed_<n>/ holds one reading's runs (sweeps/readings/
fidelity.yaml). Only complete runs (with DONE) count; the others are listed as unfinished.
`--biased DIR` adds a record measured before the exact entropy gradient (docs/fidelity-biased/):
its arms are shown beside the new ones, each reading prefixed `biased:`, never pooled with them.
"""
from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from . import figures, stats
from .load import load_runs, versions_words
from .pages import markdown, replace_marked
from .report import exit_on_bad_input

PROFILE = "fidelity"
BEGIN, END = "<!-- fidelity:begin -->", "<!-- fidelity:end -->"
# (reading, algo) of each arm, and the pairs compared: (arm, against, what the pair asks)
BASE, MAVE_BASE = ("default", "sac"), ("default", "mave-lin")
BIASED = "biased:"  # the reading prefix of the record measured with the old entropy gradient
PAIRS = [(("squashed", "sac"), BASE, "the paper's policy against standard SAC's squashed one"),
         (("sigmoid", "sac"), BASE, "the two trainable-std readings (sigmoid against clip_logprob)"),
         (("default", "mave-lin"), BASE, "mave-lin (Eq. 12 as written, a' at s') against sac"),
         (("squashed", "mave-lin"), ("squashed", "sac"), "mave-lin against sac, both with the squashed policy"),
         (("squashed", "mave-lin"), MAVE_BASE, "mave-lin: the squashed policy against the paper's"),
         (("model-terminal-buffer", "mave-lin"), MAVE_BASE,
          "mave-lin: the model half masked by the buffer's flag, not the rule on s'_p"),
         (("transition-sample", "mave-lin"), MAVE_BASE, "mave-lin: s'_p sampled from the transition's Gaussian"),
         (("blend", "mave-lin"), BASE, "mave-lin, blend of squared losses, a' at s'"),
         (("a-at-pred", "mave-lin"), BASE, "mave-lin, Eq. 12 as written, a' at s'_p"),
         (("blend-a-at-pred", "mave-lin"), BASE, "mave-lin, blend, a' at s'_p")]
STD_STEPS = [1000, 5000, 10000, 20000, 30000]


def load(results: Path, prefix: str = "") -> tuple[pd.DataFrame, list[str]]:
    """Every complete run of every reading, with a `reading` column (prefixed), and with
    `falls_alive` / `falls_alive_abar` from the run's model_terminals.csv where `mave terminals`
    wrote one; and the unfinished runs."""
    frames, unfinished = [], []
    for folder in sorted(p for p in Path(results).iterdir() if p.is_dir()) if Path(results).is_dir() else []:
        df = load_runs(folder, PROFILE)
        for (algo, env, seed), run in df.groupby(["algo", "env", "seed"]):
            run_dir = folder / PROFILE / algo / env / f"seed_{seed}"
            if (run_dir / "DONE").exists():
                frames.append(run.assign(reading=prefix + folder.name, **terminal_calls(run_dir)))
            else:
                unfinished.append(f"{prefix}{folder.name}/{algo}/{env}/seed_{seed} (last step {run['step'].max()})")
    return (pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()), unfinished


def terminal_calls(run_dir: Path) -> dict:
    """The share of the buffer's falls whose s'_p the rule calls alive (mave.diagnostics), or NaN."""
    path = run_dir / "model_terminals.csv"
    if not path.exists():
        return {"falls_alive": np.nan, "falls_alive_abar": np.nan, "live_terminal_abar": np.nan}
    row = pd.read_csv(path).iloc[0]
    return {"falls_alive": row["alive_at_buffer_action"], "falls_alive_abar": row["alive_at_a_bar"],
            "live_terminal_abar": row.get("terminal_at_a_bar", np.nan)}


def load_all(results: Path, biased: Path | None) -> tuple[pd.DataFrame, list[str]]:
    """The record, and beside it the biased-gradient record, if given."""
    df, unfinished = load(results)
    if biased is not None:
        old, old_unfinished = load(biased, BIASED)
        df, unfinished = pd.concat([df, old], ignore_index=True), unfinished + old_unfinished
    return df, unfinished


def finals(df: pd.DataFrame) -> pd.DataFrame:
    """Per run: final return (last 10% of evaluations), mean return over all (area under the
    curve over steps), and the last q_bias, model errors and policy std measured."""
    rows = []
    for (reading, algo, env, seed), run in df.groupby(["reading", "algo", "env", "seed"]):
        run = run.sort_values("step")
        last = lambda col: run[col].dropna().iloc[-1] if run[col].notna().any() else np.nan  # noqa: E731
        f = stats.final_returns(run.assign(profile=PROFILE)).iloc[0]
        rows.append({"reading": reading, "algo": algo, "env": env, "seed": seed,
                     "final_return": f["final_return"], "auc": stats.curve_areas(run)["auc"].iloc[0],
                     "q_bias": last("q_bias"), "model_state_mse": last("model_state_mse"),
                     "model_reward_mse": last("model_reward_mse"), "policy_std": last("policy_std"),
                     "falls_alive": run["falls_alive"].iloc[0], "falls_alive_abar": run["falls_alive_abar"].iloc[0],
                     "live_terminal_abar": run["live_terminal_abar"].iloc[0]})
    return pd.DataFrame(rows)


def arm(f: pd.DataFrame, env: str, key: tuple[str, str]) -> pd.DataFrame:
    return f[(f["env"] == env) & (f["reading"] == key[0]) & (f["algo"] == key[1])]


def arms_table(f: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for (env, reading, algo), g in f.groupby(["env", "reading", "algo"]):
        rows.append({"env": env, "reading": reading, "algo": algo, "runs": len(g),
                     "final return, per seed": ", ".join(f"{x:.0f}" for x in g["final_return"]),
                     "final mean": g["final_return"].mean(), "AUC": g["auc"].mean(),
                     "q_bias": g["q_bias"].mean(), "state MSE": g["model_state_mse"].mean(),
                     "reward MSE": g["model_reward_mse"].mean(), "policy std": g["policy_std"].mean(),
                     "falls called alive (a / a_bar)": falls(g),
                     "live called terminal at a_bar": share(g["live_terminal_abar"])})
    return pd.DataFrame(rows)


def share(x: pd.Series) -> str:
    """A mean share as a percentage, or empty where no run measured it."""
    return "" if x.isna().all() else f"{100 * x.mean():.1f}%"


def falls(g: pd.DataFrame) -> str:
    """Mean share of the buffer's falls the rule calls alive, at the buffer's action and at a_bar."""
    if g["falls_alive"].isna().all():
        return ""
    return f"{share(g['falls_alive'])} / {share(g['falls_alive_abar'])}"


def pairs_table(f: pd.DataFrame) -> pd.DataFrame:
    """Each pair of PAIRS within the record, and within the biased record where it holds both arms."""
    rows = []
    both = [(a, b, what) for a, b, what in PAIRS]
    both += [((BIASED + a[0], a[1]), (BIASED + b[0], b[1]), what + " (biased gradient)") for a, b, what in PAIRS]
    for env in sorted(f["env"].unique()):
        for a, b, what in both:
            x, y = arm(f, env, a)["final_return"].to_numpy(), arm(f, env, b)["final_return"].to_numpy()
            if len(x) == 0 or len(y) == 0:
                continue
            lo, hi = stats.welch_ci(x, y)
            sign = ("too few runs" if np.isnan(lo) else "lower" if hi < 0 else
                    "higher" if lo > 0 else "interval covers 0")
            xa, ya = arm(f, env, a)["auc"].to_numpy(), arm(f, env, b)["auc"].to_numpy()
            rows.append({"env": env, "arm": f"{a[1]} [{a[0]}]", "against": f"{b[1]} [{b[0]}]", "asks": what,
                         "runs": f"{len(x)} / {len(y)}", "final diff": x.mean() - y.mean(),
                         "95% Welch": (lo, hi), "verdict": sign, "AUC diff": xa.mean() - ya.mean()})
    return pd.DataFrame(rows)


def std_table(df: pd.DataFrame) -> pd.DataFrame:
    """The default policy's std over training, in sac and mave-lin, in each record: mean over
    seeds [min, max] at a few steps."""
    rows = []
    default = df["reading"].str.replace(BIASED, "", regex=False).str.startswith("default")
    here = df[default & df["algo"].isin(["sac", "mave-lin"])]
    for (reading, algo, env), g in here.groupby(["reading", "algo", "env"]):
        row = {"reading": reading, "algo": algo, "env": env, "seeds": g["seed"].nunique()}
        for step in STD_STEPS:
            v = g[g["step"] == step]["policy_std"].dropna()
            row[f"step {step}"] = f"{v.mean():.3f} [{v.min():.3f}, {v.max():.3f}]" if len(v) else ""
        rows.append(row)
    return pd.DataFrame(rows)


def curves(df: pd.DataFrame, out: Path) -> list[Path]:
    """Return and policy std against step, one line per arm, for each task."""
    import matplotlib.pyplot as plt

    envs = sorted(df["env"].unique())
    fig, axes = plt.subplots(2, len(envs), figsize=(6 * len(envs), 7), squeeze=False)
    for col, env in enumerate(envs):
        here = df[df["env"] == env]
        for (reading, algo), runs in here.groupby(["reading", "algo"]):
            for row, value in enumerate(("return_mean", "policy_std")):
                band = figures.seed_band(runs, value)
                if band.empty:
                    continue
                ax = axes[row][col]
                line, = ax.plot(band["step"], band["mean"], lw=1.4, ls="-" if algo == "sac" else "--",
                                label=f"{algo} [{reading}] (n={runs['seed'].nunique()})")
                # the std on a log scale with the seeds' min-max (mean - sd can fall below zero)
                lo, hi = ((band["mean"] - band["sd"], band["mean"] + band["sd"]) if row == 0
                          else (band["lo"], band["hi"]))
                ax.fill_between(band["step"], lo, hi, color=line.get_color(), alpha=0.12, lw=0)
        axes[0][col].set_title(env)
        axes[0][col].set_ylabel("average return")
        axes[1][col].set_ylabel("policy std (mean over states)")
        axes[1][col].set_yscale("log")
        axes[1][col].set_xlabel("time step")
        axes[0][col].legend(fontsize=7)
    fig.suptitle("Fidelity measurements (fidelity profile): mean over seeds; "
                 "bands: returns +/- 1 sd, std the seeds' min-max")
    fig.tight_layout()
    return figures.save(fig, out, "fidelity")


def section(results: Path, command: str, biased: Path | None = None) -> str:
    df, unfinished = load_all(results, biased)
    if df.empty:
        raise ValueError(f"no complete fidelity runs under {results}; run `make fidelity` first")
    f = finals(df)
    versions = versions_words(results)
    text = [BEGIN, "", f"Made by `{command}` on {platform.node() or 'this machine'} "
            f"({platform.machine()}, {os.cpu_count()} cores; {versions}). Profile `fidelity` "
            "(sweeps/profiles/fidelity.yaml): 30k steps, Table 1's nets, warm-up 1k, T1 = 5k on Hopper, "
            "5 deterministic evaluation episodes every 1k steps; final return = mean over the last 10% "
            "of evaluations; AUC: " + stats.AUC_WORDS + " Intervals: Welch's 95% t interval of the difference of means (a percentile "
            "bootstrap gives about 20% false verdicts at 3 seeds an arm; Welch's keeps near 5%). With 3 "
            "seeds an arm it is wide: one that covers 0 says little.", "",
            "Readings prefixed `biased:` are the record measured before the exact entropy gradient "
            "(docs/fidelity-biased/): the actor then followed the pathwise gradient of the sampled "
            "clipped log-prob. `squashed` sac and `sigmoid` sac never used that log-prob, so their "
            "runs are unchanged by the fix and carried over.", "",
            "### The default policy's std over training (std_bound=clip_logprob)", "",
            markdown(std_table(df)), "",
            "### Every arm", "",
            "q_bias, the model errors and the std are each run's last measured values, averaged over "
            "seeds; model errors are on stochastic-policy transitions (per state element for the state). "
            "Falls called alive: of the buffer's terminal transitions at the run's last checkpoint, the "
            "share whose s'_p = s + p(s, a) the termination rule calls alive, at the buffer's action a "
            "and at a_bar ~ pi (`mave terminals`); live called terminal: of the live transitions, the "
            "share whose s'_p at a_bar the rule calls terminal.", "",
            markdown(arms_table(f), 3), "",
            "### Pairs", "", markdown(pairs_table(f)), ""]
    if unfinished:
        text += ["Unfinished runs, left out: " + "; ".join(unfinished), ""]
    text += [END]
    return "\n".join(text)


def write(results: Path, doc: Path, figures_out: Path, command: str, biased: Path | None = None) -> None:
    """Replace the marked section of `doc` (appended if absent) and draw the curves (the record's own)."""
    new = section(results, command, biased)
    df, _ = load(results)
    curves(df, figures_out)
    replace_marked(doc, BEGIN, END, new)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m analysis.fidelity", description=__doc__)
    parser.add_argument("--results", default="results/fidelity")
    parser.add_argument("--doc", default="docs/REPRODUCTION.md")
    parser.add_argument("--figures", default="paper_figures/fidelity")
    parser.add_argument("--biased", default=None, help="the record measured with the biased entropy gradient")
    args = parser.parse_args(argv)
    exit_on_bad_input(write, Path(args.results), Path(args.doc), Path(args.figures), "make fidelity",
                      Path(args.biased) if args.biased else None)
    print(f"wrote {args.doc} (fidelity section) and {args.figures}/fidelity.png")


if __name__ == "__main__":
    main()

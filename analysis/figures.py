"""Figures 2 and 4 of the paper, and the mechanism figure, from the tidy DataFrame of load.py."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

TASKS = ["Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5"]
# both readings of k (DESIGN 6.1): k = t/T1 (mave-lin*) solid, the literal 1 - eta^t (mave*) dashed
FIGURE2 = ["mave-lin", "mave", "mave-lin-offline", "mave-offline", "sac", "td3", "brac", "mbpo"]
FIGURE4 = ["mave-lin", "mave-lin-r", "mave-lin-p", "mave-lin-q", "mave", "mave-r", "mave-p", "mave-q"]
FIGURE2_REF = ["mave-lin", "mave", "sac-ref", "td3-ref", "brac", "mbpo-ref"]
MECHANISM = ["mave-lin", "mave", "sac"]
READINGS = "solid: k = t/T1 (mave-lin); dashed: k = 1 - eta^t, the literal Table 1 reading (mave)"
# one colour per algorithm in every figure; the two readings of one MAVE variant share it
COLORS = {"mave": "#d62728", "mave-offline": "#ff7f0e", "sac": "#1f77b4", "td3": "#2ca02c",
          "brac": "#9467bd", "mbpo": "#8c564b", "mave-r": "#17becf", "mave-p": "#bcbd22",
          "mave-q": "#e377c2", "sb3-sac": "#7f7f7f", "sb3-td3": "#aec7e8", "sac-ref": "#0b3d91",
          "td3-ref": "#145a14", "mbpo-ref": "#4a2b1f"}
COLORS.update({f"mave-lin{name[4:]}": COLORS[name] for name in list(COLORS) if name.startswith("mave")})
LABELS = {"mave": "MAVE", "mave-offline": "MAVE-P (off-line after T1)", "sac": "SAC", "td3": "TD3",
          "brac": "BRAC", "mbpo": "MBPO", "mave-r": "MAVE-R", "mave-p": "MAVE-P", "mave-q": "MAVE-Q",
          "sb3-sac": "SB3 SAC", "sb3-td3": "SB3 TD3", "sac-ref": "SAC (authors' settings)",
          "td3-ref": "TD3 (authors' settings)", "mbpo-ref": "MBPO (authors' settings)"}
for _name in [n for n in LABELS if n.startswith("mave")]:
    LABELS[f"mave-lin{_name[4:]}"] = LABELS[_name] + ", k=t/T1"
    LABELS[_name] += ", k=1-eta^t"


def line_style(algo: str) -> str:
    """Dashed for the literal k reading, solid for everything else."""
    return "--" if algo.startswith("mave") and not algo.startswith("mave-lin") else "-"


def seed_band(runs: pd.DataFrame, value: str = "return_mean") -> pd.DataFrame:
    """Mean, sd, min and max across seeds on the union of their evaluation steps.

    Each seed is interpolated linearly onto the grid within its own range and never
    extrapolated, so a step's statistics use the seeds that reached it (column `n`).
    """
    runs = runs.dropna(subset=[value])
    if runs.empty:
        return pd.DataFrame(columns=["step", "mean", "sd", "lo", "hi", "n"])
    grid = np.unique(runs["step"].to_numpy())
    curves = []
    for _, r in runs.groupby("seed"):
        r = r.sort_values("step")
        curves.append(np.interp(grid, r["step"], r[value], left=np.nan, right=np.nan))
    m = np.vstack(curves)
    n = (~np.isnan(m)).sum(0)
    mean = np.nanmean(m, 0)
    sd = np.array([np.nanstd(col, ddof=1) if k > 1 else 0.0 for col, k in zip(m.T, n)])
    return pd.DataFrame({"step": grid, "mean": mean, "sd": sd, "lo": np.nanmin(m, 0), "hi": np.nanmax(m, 0),
                         "n": n})


def panel_tasks(df: pd.DataFrame) -> list[str]:
    """The paper's five tasks, then any other task the results hold."""
    return TASKS + sorted(set(df["env"]) - set(TASKS))


def offline_part(runs: pd.DataFrame) -> tuple[pd.DataFrame, float | None]:
    """The off-line phase of mave-offline runs, from T1 on, and T1 (their last on-line step)."""
    online = runs[runs["phase"] == "online"]
    t1 = float(online["step"].max()) if not online.empty else None
    if t1 is None:
        return runs, None
    return runs[runs["step"] >= t1], t1


def draw_panel(ax, df: pd.DataFrame, env: str, algos: list[str], value: str = "return_mean",
               spread: str = "sd") -> None:
    """One task's curves; the band is +/- one sd, or with spread="range" the seeds' min-max
    (for log scales, where mean - sd can fall below zero)."""
    ax.set_title(env)
    ax.set_xlabel("time step")
    ax.xaxis.set_major_locator(MaxNLocator(4))
    here = df[df["env"] == env]
    drawn = False
    for algo in algos:
        runs = here[here["algo"] == algo]
        if runs.empty:
            continue
        t1 = None
        if algo.endswith("-offline"):
            runs, t1 = offline_part(runs)
        band = seed_band(runs, value)
        if band.empty:
            continue
        color = COLORS.get(algo, "black")
        seeds = runs["seed"].nunique()
        ax.plot(band["step"], band["mean"], color=color, lw=1.5, ls=line_style(algo),
                label=f"{LABELS.get(algo, algo)} (n={seeds})")
        lo, hi = ((band["mean"] - band["sd"], band["mean"] + band["sd"]) if spread == "sd"
                  else (band["lo"], band["hi"]))
        ax.fill_between(band["step"], lo, hi, color=color, alpha=0.2, lw=0)
        if t1 is not None:
            ax.axvline(t1, color=color, ls=":", lw=1)
            ax.annotate("T1", (t1, 1.0), xycoords=("data", "axes fraction"), ha="left", va="top",
                        color=color, fontsize=8)
        drawn = True
    if drawn:
        ax.legend(fontsize=7, loc="best")
    else:
        ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center", va="center", color="gray")


def save(fig, out: Path, name: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    for p in paths:
        fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return paths


def return_figure(df: pd.DataFrame, algos: list[str], title: str, out: Path, name: str) -> list[Path]:
    """Average return against time step per task, mean +/- one sd across seeds (the paper's CI)."""
    tasks = panel_tasks(df)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4 * len(tasks), 3.6), squeeze=False)
    for i, (ax, env) in enumerate(zip(axes[0], tasks)):
        draw_panel(ax, df, env, algos)
        ax.set_title(f"({chr(97 + i)}) {env}")
    axes[0][0].set_ylabel("average return")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, out, name)


def figure2(df: pd.DataFrame, out: Path, profile: str = "") -> list[Path]:
    return return_figure(df, FIGURE2, f"Figure 2: MAVE against the baselines ({profile or 'all'} profile)\n"
                         + READINGS, out, "figure2")


def figure2_ref(df: pd.DataFrame, out: Path, profile: str = "") -> list[Path]:
    return return_figure(df, FIGURE2_REF, f"MAVE against the baselines as published ({profile or 'all'} profile)\n"
                         + READINGS, out, "figure2-ref")


def figure4(df: pd.DataFrame, out: Path, profile: str = "") -> list[Path]:
    return return_figure(df, FIGURE4, f"Figure 4: ablations ({profile or 'all'} profile)\n" + READINGS,
                         out, "figure4")


def mechanism(df: pd.DataFrame, out: Path, profile: str = "") -> list[Path]:
    """q_bias, the model's one-step errors, k and the policy's std over time: does MAVE lower
    overestimation, and does the std train or sit on a bound?"""
    quantities = [("q_bias", "Q bias (Q - MC return)", False),
                  ("model_state_mse", "model state MSE\n(per element)", True),
                  ("model_reward_mse", "model reward MSE", True),
                  ("k", "k", False),
                  ("policy_std", "policy std (mean)", False)]
    tasks = [t for t in panel_tasks(df) if not df[(df["env"] == t) & df["algo"].isin(MECHANISM)].empty] or TASKS[:1]
    fig, axes = plt.subplots(len(quantities), len(tasks), figsize=(4 * len(tasks), 2.6 * len(quantities)),
                             squeeze=False)
    for col, env in enumerate(tasks):
        for row, (value, label, log) in enumerate(quantities):
            ax = axes[row][col]
            draw_panel(ax, df, env, MECHANISM, value, spread="range" if log else "sd")
            if row:
                ax.set_title("")
            if col == 0:
                ax.set_ylabel(label)
            if log and ax.get_lines():
                ax.set_yscale("log")
            if value == "q_bias":
                ax.axhline(0.0, color="gray", lw=0.8)  # above zero: overestimation
    fig.suptitle(f"Mechanism: overestimation, model error and policy std, MAVE against SAC "
                 f"({profile or 'all'} profile)\n{READINGS}\n"
                 "bands: +/- one sd; on log scales, the seeds' min-max range")
    fig.tight_layout()
    return save(fig, out, "mechanism")

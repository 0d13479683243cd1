"""Figures 2 and 4 of the paper, and the mechanism figure, from the tidy DataFrame of load.py.

Layout for the paper's density (5 tasks, up to 8 algorithms, 10 seeds, 6,000 evaluations a
run): one legend below the panels; mean +/- one sd over the seeds that reached a step, with no
band where fewer than 2 did; an optional moving average per seed; T1 from the runs' config as a
labelled dotted line; x ticks as 0, 0.5M, 1M; the Okabe-Ito colour-blind-safe palette, one colour
per algorithm in every figure. An incomplete run is drawn as far as it got and ends in an x.
"""
from __future__ import annotations

import textwrap
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .pages import hours_words, plural, steps_words  # noqa: E402

TASKS = ["Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5"]
# both readings of k (docs/REPRODUCTION.md 1): k = t/T1 (mave-lin*) solid, the literal 1 - eta^t (mave*) dashed
FIGURE2 = ["mave-lin", "mave", "mave-lin-offline", "mave-offline", "sac", "td3", "brac", "mbpo"]
FIGURE2_REF = ["mave-lin", "mave", "sac-ref", "td3-ref", "brac", "mbpo-ref"]
FIGURE4 = ["mave-lin", "mave-lin-r", "mave-lin-p", "mave-lin-q", "mave", "mave-r", "mave-p", "mave-q"]
MECHANISM = ["mave-lin", "mave", "sac"]
# the evidence profile's arms (sweeps/grids/evidence.yaml): Figure 2's layout, the probes of
# MAVE's plateau, and the mechanism with both policies
EVIDENCE_FIGURE2 = ["mave-lin", "mave", "mave-offline-mid", "sac", "sac-offline-mid", "td3", "brac", "mbpo", "sac-ref"]
EVIDENCE_PROBES = ["sac", "mave-lin", "sac-squashed", "mave-lin-squashed", "mave-lin-slow", "mave-lin-abar-noise",
                   "sac-noise-var", "mave-lin-noise-var"]
EVIDENCE_MECHANISM = ["mave-lin", "mave-lin-squashed", "mave", "sac", "sac-squashed"]
EVIDENCE_FIGURE4 = ["mave-lin", "mave-lin-r", "mave-lin-p", "mave-lin-q", "mave"]  # the ablations of the mave-lin family (6.1)
READINGS = "solid: k = t/T1 (mave-lin); dashed: k = 1 - eta^t, the literal Table 1 reading (mave)"
# Okabe & Ito (2008); algorithms that never share a figure may share a colour
OKABE_ITO = {"vermillion": "#D55E00", "orange": "#E69F00", "blue": "#0072B2", "green": "#009E73",
             "purple": "#CC79A7", "black": "#000000", "sky": "#56B4E9", "yellow": "#F0E442", "grey": "#999999"}
COLORS = {"mave": OKABE_ITO["vermillion"], "mave-offline": OKABE_ITO["orange"], "sac": OKABE_ITO["blue"],
          "td3": OKABE_ITO["green"], "brac": OKABE_ITO["purple"], "mbpo": OKABE_ITO["black"],
          "mave-r": OKABE_ITO["sky"], "mave-p": OKABE_ITO["green"], "mave-q": OKABE_ITO["purple"],
          "sac-ref": OKABE_ITO["sky"], "td3-ref": OKABE_ITO["green"], "mbpo-ref": OKABE_ITO["black"],
          "sb3-sac": OKABE_ITO["grey"], "sb3-td3": OKABE_ITO["grey"]}
COLORS.update({f"mave-lin{name[4:]}": COLORS[name] for name in list(COLORS) if name.startswith("mave")})
COLORS.update({"sac-squashed": COLORS["sac"], "mave-lin-squashed": COLORS["mave"], "mave-lin-slow": OKABE_ITO["orange"],
               "mave-lin-abar-noise": OKABE_ITO["green"], "mave-offline-mid": OKABE_ITO["orange"],
               "sac-offline-mid": OKABE_ITO["grey"], "sac-noise-var": OKABE_ITO["sky"],
               "mave-lin-noise-var": OKABE_ITO["yellow"]})
LABELS = {"mave": "MAVE", "mave-offline": "MAVE-P (off-line after T1)", "sac": "SAC", "td3": "TD3",
          "brac": "BRAC", "mbpo": "MBPO", "mave-r": "MAVE-R", "mave-p": "MAVE-P", "mave-q": "MAVE-Q",
          "sb3-sac": "SB3 SAC", "sb3-td3": "SB3 TD3", "sac-ref": "SAC (authors' settings)",
          "td3-ref": "TD3 (authors' settings)", "mbpo-ref": "MBPO (authors' settings)"}
for _name in [n for n in LABELS if n.startswith("mave")]:
    LABELS[f"mave-lin{_name[4:]}"] = LABELS[_name] + ", k=t/T1"
    LABELS[_name] += ", k=1-eta^t"
LABELS.update({"sac-squashed": "SAC, squashed policy", "mave-lin-squashed": "MAVE, k=t/T1, squashed policy",
               "mave-lin-slow": "MAVE, k=t/T1, T1 = T", "mave-lin-abar-noise": "MAVE, k=t/T1, noise 0.2 on a_bar",
               "mave-offline-mid": "MAVE-P, k=1-eta^t, off-line after T/2", "sac-offline-mid": "SAC, off-line after T/2",
               "sac-noise-var": "SAC, exploration noise std 0.447", "mave-lin-noise-var": "MAVE, k=t/T1, noise std 0.447"})
BAND_ALPHA = 0.12


def line_style(algo: str) -> str:
    """Dotted for the squashed-policy arms (their base's colour), dashed for the literal k reading,
    dash-dot for SB3's implementations, solid otherwise."""
    if algo.endswith("-squashed"):
        return ":"
    if algo.startswith("mave") and not algo.startswith("mave-lin"):
        return "--"
    return "-." if algo.startswith("sb3-") else "-"


def step_label(x: float, _pos=None) -> str:
    """0, 500, 10k, 0.5M, 1M: the x axis in steps without an offset label."""
    if x == 0:
        return "0"
    if abs(x) >= 1e5:
        return f"{x / 1e6:g}M"
    if abs(x) >= 1e3:
        return f"{x / 1e3:g}k"
    return f"{x:g}"


def smoothed(runs: pd.DataFrame, value: str, window: int) -> pd.DataFrame:
    """Each seed's `value` as a trailing moving average over `window` evaluations (1: as is)."""
    if window <= 1:
        return runs
    runs = runs.sort_values(["seed", "step"]).copy()
    runs[value] = runs.groupby("seed")[value].transform(lambda v: v.rolling(window, min_periods=1).mean())
    return runs


def seed_band(runs: pd.DataFrame, value: str = "return_mean") -> pd.DataFrame:
    """Mean, sd, min and max across seeds on the union of their evaluation steps.

    Each seed is interpolated linearly onto the grid within its own range and never
    extrapolated, so a step's statistics use the seeds that reached it (column `n`); the sd is
    NaN where fewer than 2 did, so no band is drawn from one seed.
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
    with warnings.catch_warnings():  # nanstd warns where one seed leaves no degree of freedom
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(m, 0)
        sd = np.where(n > 1, np.nanstd(m, 0, ddof=1), np.nan)
    return pd.DataFrame({"step": grid, "mean": mean, "sd": sd, "lo": np.nanmin(m, 0), "hi": np.nanmax(m, 0),
                         "n": n})


def panel_tasks(df: pd.DataFrame, algos: list[str] | None = None, profile: str = "",
                five: bool = False) -> list[str]:
    """The paper's five tasks in its order, then any other task with runs of `algos`. With `five`
    (Figures 2 and 4) or in the paper profile, all five, a task without runs an empty panel that
    says so; else only the tasks with runs."""
    present = set(df["env"]) if algos is None else set(df[df["algo"].isin(algos)]["env"])
    shown = TASKS if five or profile == "paper" else [t for t in TASKS if t in present]
    return shown + sorted(present - set(TASKS))


def panel_letter(env: str, tasks: list[str]) -> str:
    """The paper's lettering: (a) Ant ... (e) Humanoid whatever else is shown; other tasks after (e)."""
    others = [t for t in tasks if t not in TASKS]
    return chr(97 + (TASKS.index(env) if env in TASKS else len(TASKS) + others.index(env)))


def not_run_words(algos: list[str], env: str, costs: dict[tuple[str, str], float] | None = None,
                  width: int = 40) -> str:
    """The panel's note of its curves that have no run on `env`, with one run's core-hours by make
    plan where the record has them: "not run (core-hours a run by make plan): mbpo 7, td3 0.13, sac-ref",
    wrapped to the panel."""
    costs = costs or {}
    names = [a + (f" {hours_words(costs[(a, env)])}" if (a, env) in costs else "") for a in algos]
    head = "not run (core-hours a run by make plan): " if any((a, env) in costs for a in algos) else "not run: "
    return textwrap.fill(head + ", ".join(names), width) if names else ""


def run_t1(runs: pd.DataFrame) -> float | None:
    """T1 from the runs' config.json (load.py's t1 column), when they agree on one."""
    if "t1" not in runs:
        return None
    values = pd.to_numeric(runs["t1"], errors="coerce").dropna().unique()
    return float(values[0]) if len(values) == 1 else None


def offline_part(runs: pd.DataFrame) -> tuple[pd.DataFrame, float | None]:
    """The off-line phase of mave-offline runs, from T1 (their config's) on, and T1."""
    t1 = run_t1(runs)
    if t1 is None:
        return runs, None
    return runs[runs["step"] >= t1], t1


def draw_panel(ax, df: pd.DataFrame, env: str, algos: list[str], value: str = "return_mean",
               spread: str = "sd", smooth: int = 1, costs: dict[tuple[str, str], float] | None = None,
               name_missing: bool = False) -> list[tuple[Line2D, str, str, str]]:
    """One task's curves; returns (handle, name, n words, env) for the shared legend. The band is +/- one sd,
    or with spread="range" the seeds' min-max (for log scales, where mean - sd can fall below 0). With
    `name_missing`, the curves without a run on this task are named in the panel (with their `costs`)."""
    ax.set_title(env)
    ax.set_xlabel("time step")
    ax.xaxis.set_major_locator(MaxNLocator(4, steps=[1, 2, 2.5, 5, 10]))
    ax.xaxis.set_major_formatter(FuncFormatter(step_label))
    here = df[df["env"] == env]
    handles, t1_marked, missing = [], False, []
    for algo in algos:
        runs = here[here["algo"] == algo]
        if runs.empty:
            missing.append(algo)
            continue
        t1 = run_t1(runs) if algo.startswith("mave") else None
        if algo.endswith("-offline"):
            runs, _ = offline_part(runs)
        band = seed_band(smoothed(runs, value, smooth), value)
        if band.empty:
            continue
        color = COLORS.get(algo, "black")
        seeds = runs["seed"].nunique()
        unfinished = runs[runs["status"] != "complete"] if "status" in runs else runs.iloc[:0]
        n_unfinished = unfinished["seed"].nunique()
        counts = f"{seeds}" + (f", {n_unfinished} unfinished" if n_unfinished else "")
        full = band["n"] == seeds
        line, = ax.plot(band["step"].where(full), band["mean"].where(full), color=color, lw=1.4, ls=line_style(algo))
        if not full.all():  # where seeds have dropped out (or not yet arrived), a thinner line
            ax.plot(band["step"], band["mean"], color=color, lw=0.6, ls=line_style(algo))
        lo, hi = ((band["mean"] - band["sd"], band["mean"] + band["sd"]) if spread == "sd"
                  else (band["lo"], band["hi"]))
        ax.fill_between(band["step"], lo, hi, where=band["n"] > 1, color=color, alpha=BAND_ALPHA, lw=0)
        for _, run in unfinished.groupby("seed"):  # where an unfinished run got to
            last = run.sort_values("step").dropna(subset=[value]).tail(1)
            ax.plot(last["step"], last[value], marker="x", color=color, ms=5, ls="none")
        if t1 is not None and not t1_marked and t1 <= band["step"].max():
            ax.axvline(t1, color="gray", ls=":", lw=1)
            ax.annotate("T1", (t1, 1.0), xycoords=("data", "axes fraction"), ha="left", va="top",
                        color="gray", fontsize=8)
            t1_marked = True
        handles.append((line, LABELS.get(algo, algo), counts, env))
    if not handles:
        ax.text(0.5, 0.3, "no runs", transform=ax.transAxes, ha="center", va="center", color="gray")
    if name_missing and missing:  # never silently absent: the panel names what it has no run of,
        # under its axis, where no curve runs
        ax.annotate(not_run_words(missing, env, costs), (0.0, 0.0), xycoords="axes fraction",
                    xytext=(0, -30), textcoords="offset points", ha="left", va="top", color="dimgray", fontsize=6.5)
    return handles


def shared_legend(fig, handles: list[tuple[Line2D, str, str, str]], ncol: int = 4) -> float:
    """One legend below the panels, an entry per algorithm with its n, per task where the tasks'
    differ ("SAC (HalfCheetah n=1, Hopper n=5)"). The figure grows by the legend's height, so the
    panels keep theirs; returns the fraction of the (new) height the legend takes."""
    seen: dict[str, tuple[Line2D, dict[str, str]]] = {}
    for line, name, counts, env in handles:
        seen.setdefault(name, (line, {}))[1].setdefault(env, counts)
    entries = []
    for name, (line, counts) in seen.items():
        if len(set(counts.values())) == 1:
            entries.append((line, f"{name} (n={next(iter(counts.values()))})"))
        else:
            entries.append((line, f"{name} (" + ", ".join(f"{env.split('-')[0]} n={n}" for env, n in counts.items())
                            + ")"))
    if not entries:
        return 0.0
    # no more columns than fit the figure's width (labels with per-task n run long): about 0.07 in a
    # character at size 8, plus the line and its gap
    entry_width = 0.8 + 0.07 * max(len(e[1]) for e in entries)
    ncol = max(1, min(ncol, len(entries), int(fig.get_figwidth() // entry_width)))
    rows = -(-len(entries) // ncol)
    fig.legend([e[0] for e in entries], [e[1] for e in entries], loc="lower center", ncol=ncol,
               fontsize=8, frameon=False)
    legend_height = 0.25 + 0.17 * rows  # inches: a row of size-8 text, and a margin above it
    fig.set_figheight(fig.get_figheight() + legend_height)
    return legend_height / fig.get_figheight()


def save(fig, out: Path, name: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    for p in paths:
        fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return paths


def band_words(df: pd.DataFrame, smooth: int) -> str:
    """What a curve and its band are, for a title."""
    seeds = df.groupby(["algo", "env"])["seed"].nunique()
    lo, hi = (seeds.min(), seeds.max()) if len(seeds) else (0, 0)
    n = f"{lo}" if lo == hi else f"{lo}-{hi}"
    words = f"mean ± 1 sd over n = {n} {plural(hi, 'seed')} (no band where fewer than 2 reached a step)"
    return words + (f"; moving average over {smooth} evaluations per seed" if smooth > 1 else "")


def panel_size(tasks: list[str]) -> tuple[float, float]:
    """A return panel's (width, height) in inches: 3.6 square in a row of three or more, larger with
    one or two tasks, so a single task's curves are not drawn smaller than the legend below them."""
    return (3.6, 3.6) if len(tasks) >= 3 else (7.2 / len(tasks), 4.8)


def return_figure(df: pd.DataFrame, algos: list[str], title: str, out: Path, name: str,
                  profile: str = "", smooth: int = 1, five: bool = False,
                  costs: dict[tuple[str, str], float] | None = None) -> list[Path]:
    """Average return against time step per task, in one row of panels with a shared legend. With
    `five` (Figures 2 and 4): the paper's five panels, each naming the curves it has no run of."""
    tasks = panel_tasks(df, algos, profile, five) or TASKS[:1]
    width, height = panel_size(tasks)
    fig, axes = plt.subplots(1, len(tasks), figsize=(width * len(tasks) + 0.6, height), squeeze=False)
    handles = []
    for ax, env in zip(axes[0], tasks):
        handles += draw_panel(ax, df, env, algos, smooth=smooth, costs=costs, name_missing=five)
        ax.set_title(f"({panel_letter(env, tasks)}) {env}")
    axes[0][0].set_ylabel("average return")
    bottom = shared_legend(fig, handles)
    fig.suptitle(f"{title}\n{band_words(df[df['algo'].isin(algos)], smooth)}", fontsize=10)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    return save(fig, out, name)


def figure2(df: pd.DataFrame, out: Path, profile: str = "", smooth: int = 1,
            costs: dict[tuple[str, str], float] | None = None) -> list[Path]:
    return return_figure(df, FIGURE2, f"Figure 2: MAVE against the baselines ({profile or 'all'} profile)\n"
                         + READINGS, out, "figure2", profile, smooth, five=True, costs=costs)


def figure2_ref(df: pd.DataFrame, out: Path, profile: str = "", smooth: int = 1) -> list[Path]:
    return return_figure(df, FIGURE2_REF, f"MAVE against the baselines as published ({profile or 'all'} profile)\n"
                         + READINGS, out, "figure2-ref", profile, smooth)


def figure4(df: pd.DataFrame, out: Path, profile: str = "", smooth: int = 1,
            algos: list[str] = FIGURE4, costs: dict[tuple[str, str], float] | None = None) -> list[Path]:
    return return_figure(df, algos, f"Figure 4: ablations ({profile or 'all'} profile)\n" + READINGS,
                         out, "figure4", profile, smooth, five=True, costs=costs)


def fraction_words(runs: pd.DataFrame) -> str:
    """T1 as a fraction of the budget, from one row per run with its config's t1 and total_steps:
    per task the fraction most of its arms run (an arm with its own T1 says so in its label), the
    one with the most runs plainly and any other with its tasks ("T/3, T/6 on Hopper-v5")."""
    def fraction(t1: float, total: float) -> str:
        n = total / t1
        return f"T/{round(n)}" if abs(n - round(n)) < 0.01 else f"{t1 / 1000:.3g}k"
    per_task, count = {}, {}  # count: runs per fraction, which picks the plain one
    for env, g in runs.dropna(subset=["t1", "total_steps"]).groupby("env", observed=True):
        arms = g.drop_duplicates("algo")
        per_task[env] = pd.Series([fraction(t, n) for t, n in zip(arms["t1"], arms["total_steps"])]).mode().iloc[0]
        count[per_task[env]] = count.get(per_task[env], 0) + len(g)
    if not per_task:
        return ""
    common = max(count, key=count.get)
    others = {}
    for env, w in per_task.items():
        if w != common:
            others.setdefault(w, []).append(env)
    return ", ".join([common] + [f"{w} on {', '.join(sorted(envs))}" for w, envs in others.items()])


def t1_words(df: pd.DataFrame) -> str:
    """The subtitle's account of T1, from the runs' configs: mave-lin's k reaches 1 at T1, and the
    off-line arms (runs with an off-line phase, as claims.per_run tells them) stop interacting at theirs."""
    offline = (df["phase"] == "offline").groupby([df["algo"], df["env"], df["seed"]], observed=True).transform("any")
    runs = df.assign(offline=offline).drop_duplicates(["algo", "env", "seed"])
    online, stopped = fraction_words(runs[~runs["offline"]]), fraction_words(runs[runs["offline"]])
    words = f"T1 = {online} (k = t/T1 reaches 1 at T1)" if online else "k = t/T1 reaches 1 at T1"
    return words + (f"; the off-line arms stop interacting at {stopped}" if stopped else "")


def evidence_figures(df: pd.DataFrame, out: Path, profile: str = "evidence", smooth: int = 1,
                     costs: dict[tuple[str, str], float] | None = None) -> list[Path]:
    """The evidence profile's figures: Figure 2's layout over its arms, the probes of MAVE's
    plateau, Figure 4 and the mechanism with both policies; `costs` words the curves not run."""
    words = t1_words(df)
    budget = steps_words(df["step"].max()) if not df.empty else "its budget"
    return (return_figure(df, EVIDENCE_FIGURE2, f"Figure 2's layout at {budget} ({profile} profile)\n{words}",
                          out, "figure2", profile, smooth, five=True, costs=costs)
            + return_figure(df, EVIDENCE_PROBES, f"MAVE's plateau at k = 1: the policy, a slow k, noise on a_bar, the noise's reading "
                            f"({profile} profile)\ndotted: standard SAC's squashed policy", out, "probes", profile, smooth)
            + figure4(df, out, profile, smooth, EVIDENCE_FIGURE4, costs)
            + mechanism(df, out, profile, smooth, EVIDENCE_MECHANISM))


def mechanism(df: pd.DataFrame, out: Path, profile: str = "", smooth: int = 1,
              algos: list[str] = MECHANISM) -> list[Path]:
    """q_bias, the model's one-step errors, k and the policy's std over time: does MAVE lower
    overestimation, and does the std train or sit on a bound?"""
    quantities = [("q_bias", "Q bias (Q - MC return)", False),
                  ("model_state_mse", "model state MSE\n(per element)", True),
                  ("model_reward_mse", "model reward MSE", True),
                  ("k", "k", False),
                  ("policy_std", "policy std (mean)", True)]  # a std spans 0.01-50 here; mean - sd would go below 0
    tasks = panel_tasks(df, algos, profile) or TASKS[:1]
    fig, axes = plt.subplots(len(quantities), len(tasks), figsize=(panel_size(tasks)[0] * len(tasks) + 0.6,
                                                                   2.6 * len(quantities)),
                             squeeze=False)
    handles = []
    for col, env in enumerate(tasks):
        for row, (value, label, log) in enumerate(quantities):
            ax = axes[row][col]
            handles += draw_panel(ax, df, env, algos, value, spread="range" if log else "sd", smooth=smooth)
            if row:
                ax.set_title("")
            if col == 0:
                ax.set_ylabel(label)
            if log and ax.get_lines():
                ax.set_yscale("log")
            if value == "q_bias":
                ax.axhline(0.0, color="gray", lw=0.8)  # above zero: overestimation
    bottom = shared_legend(fig, handles, ncol=3)
    fig.suptitle(f"Mechanism: overestimation, model error and policy std, MAVE against SAC "
                 f"({profile or 'all'} profile)\n{READINGS}\n"
                 f"{band_words(df[df['algo'].isin(algos)], smooth)}; on log scales the band is "
                 "the seeds' min-max", fontsize=10)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    return save(fig, out, "mechanism")

"""docs/BENCHMARKS.md's measured section: the machine, the throughput pairs, evaluation cost."""
from __future__ import annotations

import datetime
import math
import os
import platform
import re
import statistics
from importlib import metadata
from pathlib import Path

# (ours, reference, the least ours / reference in steps/s the project asks for, on every task and
# CPU kind, how it is put). The goals against SBX and SB3 are asked of `sac-ref`, which builds their
# actor (one trunk, two heads) at their settings: like with like. The paper's `sac` has Appendix F's
# two-net actor, about 1.25x the arithmetic of theirs, so its rows against them carry no goal.
PAIRS = [("sac", "sac-eager", None, ""), ("sac", "sbx-sac", None, ""), ("sac", "sb3-sac", None, ""),
         ("sac-ref", "sbx-sac-ref", 1.1, ">= {}"), ("sac-ref", "sb3-sac-ref", 1.5, ">= {}"),
         ("td3", "sb3-td3", 1.3, ">= {}"), ("mave", "sac", 1 / 1.9, "time <= 1.9x"),
         ("mbpo", "sac", None, ""), ("mbpo-ref", "sac", None, "")]


# what a row's name runs: the algorithm and the settings over its paper profile (every row's warm-up
# the same, bench.throughput.bench_config). Ours run the paper profile as it is (the whole update
# compiled); sac-eager is the same sac with compile off; SB3's SAC runs at Table 1's entropy
# settings, as the sac it is timed against (its preset is sac-ref's); sb3-sac-ref is SB3's own at
# sac-ref's preset (SB3's actor, alpha tuned, no added noise)
RUNS = {"sac-eager": ("sac", {"compile": "off"}),
        "sb3-sac": ("sb3-sac", {"alpha_tuning": "fixed", "explore_noise": 0.2}),
        "sb3-sac-ref": ("sb3-sac", None)}


def what_runs(name: str) -> tuple[str, dict | None]:
    return RUNS.get(name, (name, None))


START, END = "<!-- bench:start -->", "<!-- bench:end -->"
# the page's answer: every row that carries a goal, generated from the same record as the table
GOALS_START, GOALS_END = "<!-- bench-goals:start -->", "<!-- bench-goals:end -->"


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        names = re.findall(r"model name\s*:\s*(.*)", Path("/proc/cpuinfo").read_text())
        cpu = names[0] if names else cpu
    except OSError:
        pass
    versions = ", ".join(f"{p} {metadata.version(p)}" for p in ("torch", "stable-baselines3", "gymnasium", "mujoco"))
    return f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}; {versions}"


def runs(m: dict) -> str:
    each = m.get("runs", [])
    return f"{m['sps']:.1f}" + (f" ({', '.join(f'{x:.1f}' for x in each)})" if len(each) > 1 else "")


def render(pairs: list[tuple[dict, dict]], evals: list[dict], args, loading: dict | None = None,
           skipped: list[str] | None = None, controls: list[dict] | None = None) -> str:
    lines = [START, "", f"Last run {datetime.date.today()} by `make bench` on: {machine()}. A run of some rows "
             "or tasks keeps the others from earlier runs: each row says when it was measured.", "",
             f"Training throughput: {args.warmup} warm-up steps, then twice {args.steps} steps, timed over "
             "the second (the first pays for compiling), one run at a time, each in a fresh process pinned to one "
             "core (one torch thread; SBX's XLA single-threaded); each "
             "algorithm of a row ran several times, alternating with the other, and steps/s is their "
             f"mean (the runs in brackets: {args.repeats} a side in the last run, as many as it had in a row kept "
             "from an earlier one). Ours run the paper profile, whose update is compiled whole "
             "(`compile=default`); `sac-eager` is the same sac with `compile=off`.", "",
             "| task | ours | steps/s | against | steps/s | ratio | asked | | CPU kind | measured |",
             "|---|---|---:|---|---:|---:|---:|---|---|---|"]
    sps = {}
    for ours, ref in pairs:
        ratio, need, put, verdict = judged(ours, ref)
        lines.append(f"| {ours['env']} | {ours['algo']} | {runs(ours)} | {ref['algo']} | {runs(ref)} "
                     f"| {ratio:.2f} | {put.format(need) if need is not None else ''} | {verdict} "
                     f"| {ours.get('cpu_kind', '')} | {ours.get('date', 'before 2026-12-16')} |")
        sps.setdefault((ours["env"], ours["algo"]), ours["sps"])
        sps.setdefault((ref["env"], ref["algo"]), ref["sps"])
    if skipped:
        lines += ["", "Skipped, no SBX environment (`make bench` builds .venv-sbx): " + "; ".join(skipped) + "."]
    lines += reference_lines(pairs, controls or [])
    lines += ["", "A ratio is ours / against in steps/s; mave's time per step is 1 / ratio times sac's. "
              f"A goal is met where the ratio's interval, ratio / (1 + m) to ratio x (1 + m) with m twice its "
              f"standard error from the runs' spread (at least {FLOOR:.0%}), lies at or above it, not met where "
              "it lies below, and unsettled (the interval given) where it holds the goal. "
              "sbx-sac is SBX's SAC at the same settings, timed over the second block of steps after "
              "warm-up (XLA compiles during the first).", "",
              "Evaluation at the paper's settings: 10 deterministic rollouts, run to 1000 steps (early "
              "termination off), against a replay of the same actions from the same seeds timing "
              "`env.step` alone. `evaluate()` adds the 2 stochastic q_bias episodes and the model errors.",
              "", "| task | env steps | bare steps/s | rollouts s | bare s | ratio (asked <= 1.25) "
              "| evaluate() s | share of training: mave | sac |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for ev in evals:
        shares = []
        for algo in ("mave", "sac"):
            rate = sps.get((ev["env"], algo))
            # one evaluation per 500 training steps (Table 1's interval)
            shares.append("-" if rate is None else f"{ev['evaluate_s'] / (ev['evaluate_s'] + 500 / rate):.0%}")
        lines.append(f"| {ev['env']} | {ev['steps']} | {ev['bare_steps_per_s']:.0f} | {ev['rollout_s']:.2f} "
                     f"| {ev['bare_s']:.2f} | {ev['ratio']:.2f} | {ev['evaluate_s']:.2f} | {shares[0]} | {shares[1]} |")
    if loading is not None:
        verdict = "met" if loading["seconds"] < 5.0 else "**not met**"
        lines += ["", f"Loading the paper grid's CSVs (`analysis.load.load_runs`, synthetic: {loading['runs']} runs, "
                  f"{loading['rows']:,} rows, one evaluation every 500 steps to 3M): {loading['seconds']:.1f} s "
                  f"(asked < 5 s: {verdict})."]
    return "\n".join(lines + ["", END])


FLOOR = 0.05  # the least margin a ratio is read with: two runs a side can agree by chance


def margin(ours: dict, ref: dict, floor: float = FLOOR) -> float:
    """The relative margin of a row's ratio: twice its standard error from the runs' spread (the
    delta method: the squares of both means' relative standard errors add), at least `floor`; a
    side without several runs counts none."""
    def rel_se2(m: dict) -> float:
        xs = m.get("runs", [])
        return statistics.variance(xs) / (len(xs) * statistics.mean(xs) ** 2) if len(xs) > 1 else 0.0
    return max(floor, 2 * math.sqrt(rel_se2(ours) + rel_se2(ref)))


def interval(ratio: float, ours: dict, ref: dict) -> tuple[float, float]:
    """ratio / (1 + m) to ratio * (1 + m), m the two sides' `margin`."""
    m = margin(ours, ref)
    return ratio / (1 + m), ratio * (1 + m)


def judged(ours: dict, ref: dict) -> tuple[float, float | None, str, str]:
    """A row's ratio (ours / reference in steps/s), the least ratio asked of it (None:
    no goal), how the goal is put, and the verdict ("" without a goal): "met" where the ratio's
    `interval` lies at or above the goal, "**not met**" where it lies below, and "unsettled" with
    the interval where it holds the goal."""
    _, _, need, put = next(p for p in PAIRS if p[:2] == (ours["algo"], ref["algo"]))
    ratio = ours["sps"] / ref["sps"]
    if need is None:
        return ratio, need, put, ""
    low, high = interval(ratio, ours, ref)
    verdict = "met" if low >= need else "**not met**" if high < need else f"unsettled ({low:.2f}-{high:.2f})"
    return ratio, need, put, verdict


SAME = 0.10  # the SBX check's margin: the project's environment leaves SBX's speed alone if within +-10%


def control_check(alone: list[float], control: list[float], same: float = SAME) -> tuple[float, float, float, str]:
    """SBX in the project's environment against SBX alone: (control / alone in mean steps/s, the
    ratio's `interval`, the verdict): "equivalent" where the
    interval lies inside 1 +- `same` (as a ratio: 1 / (1 + same) to 1 + same), "**differs**"
    where it leaves out 1, "not shown" otherwise (an interval that holds 1 but reaches past the margin)."""
    ratio = statistics.mean(control) / statistics.mean(alone)
    low, high = interval(ratio, {"runs": control}, {"runs": alone})
    verdict = ("equivalent" if low >= 1 / (1 + same) and high <= 1 + same
               else "**differs**" if high < 1 or low > 1 else "not shown")
    return ratio, low, high, verdict


def goals(pairs: list[tuple[dict, dict]]) -> str:
    """The rows that carry a goal, one line each: ratio, goal, verdict and when it was measured."""
    lines = [GOALS_START]
    for ours, ref in pairs:
        ratio, need, put, verdict = judged(ours, ref)
        if need is not None:
            lines.append(f"- {ours['env']}: `{ours['algo']}` against `{ref['algo']}`: {ratio:.2f} "
                         f"({put.format(need)}: {verdict}; {ours.get('cpu_kind', 'CPU kind not recorded')}, "
                         f"measured {ours.get('date', 'before 2026-12-16')})")
    return "\n".join(lines + [GOALS_END])


def merged(record: dict, pairs: list, evals: list[dict], loading: dict | None, controls: list[dict]) -> dict:
    """The record with one bench run's numbers in place of the same rows measured before: pairs by
    (ours, reference, task), evaluations and SBX checks by task; other rows and keys (bench-plan's
    "plan") kept, so a run of some rows neither drops the rest nor the costs `make plan` reads."""
    def key(pair) -> tuple:  # a row per CPU kind: one kind's run never replaces another's
        return pair[0]["algo"], pair[1]["algo"], pair[0]["env"], pair[0].get("cpu_kind")
    def row(check) -> tuple:
        return check["env"], check.get("algo")
    new, tasks, checked = {key(p) for p in pairs}, {e["env"] for e in evals}, {row(c) for c in controls}
    return {**record,
            "pairs": [p for p in record.get("pairs", []) if key(p) not in new] + [list(p) for p in pairs],
            "evaluations": [e for e in record.get("evaluations", []) if e["env"] not in tasks] + evals,
            "loading": loading if loading is not None else record.get("loading"),
            "sbx_controls": [c for c in record.get("sbx_controls", []) if row(c) not in checked] + controls}


def reference_lines(pairs: list[tuple[dict, dict]], controls: list[dict]) -> list[str]:
    """What each reference ran on, and the check that SBX's row is SBX at its own speed."""
    seen = {}
    for _, ref in pairs:
        if ref.get("versions") and ref["algo"].startswith(("sb3-", "sbx-")):  # the outside references
            seen.setdefault(ref["algo"], ref["versions"])
    lines = []
    if seen:
        lines += ["", "References ran on: " + "; ".join(
            f"{algo}: " + ", ".join(f"{p} {v}" for p, v in found.items()) for algo, found in seen.items())
            + ". sbx-sac runs alone: bench/sbx_ref.py in a fresh interpreter of SBX's own environment "
              "(.venv-sbx), importing nothing of the project."]
    for _, ref in pairs:
        if ref.get("cores"):
            lines += ["", f"{ref['algo']} on {ref['env']} kept {', '.join(f'{x:.2f}' for x in ref['cores'])} cores "
                          "busy over its timed steps (its CPU time over the wall time; every run is pinned to one core)."]
    for c in controls:
        ratio, low, high, verdict = control_check(c["alone"], c["control"])
        lines += ["", f"Check, {c['env']}" + (f", {c['algo']}" if c.get("algo") else "") +
                  ": the same SBX script in the project's environment ran "
                      f"{', '.join(f'{x:.1f}' for x in c['control'])} steps/s against "
                      f"{', '.join(f'{x:.1f}' for x in c['alone'])} alone: {ratio:.2f}x ({low:.2f}-{high:.2f}), "
                      + {"equivalent": f"equivalent (inside +-{SAME:.0%}).",
                         "not shown": f"equivalence not shown (the interval reaches past +-{SAME:.0%}).",
                         "**differs**": "**differs**: the project's environment changes SBX's speed, and the "
                                        "row above is SBX alone."}[verdict]]
    if controls:
        lines += ["", "A check's interval is read as a goal's (below); the two agree where it lies inside "
                      f"1 +- {SAME:.0%}, the bench's resolution (its goals are 1.1x and more)."]
    return lines


def write(path: Path, *marked: tuple[str, str, str]) -> None:
    """Put each (section, start, end) of `marked` in place of its marked part of `path`, keeping the
    hand-written text around them, in one atomic write (analysis.pages.put_marked, write_atomic)."""
    from analysis.pages import put_marked, write_atomic
    text = Path(path).read_text() if Path(path).exists() else "# Benchmarks\n"
    for section, start, end in marked:
        text = put_marked(text, start, end, section)
    write_atomic(path, text)

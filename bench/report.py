"""docs/BENCHMARKS.md's measured section: the machine, the throughput pairs, evaluation cost."""
from __future__ import annotations

import datetime
import os
import platform
import re
from importlib import metadata
from pathlib import Path

# (ours, reference, the least ours / reference in steps/s the project asks for, how it was put)
PAIRS = [("sac", "sac-eager", None, ""), ("sac", "sbx-sac", 1.0, ">= 1.0"), ("sac", "sb3-sac", 1.4, ">= 1.4"),
         ("td3", "sb3-td3", 1.3, ">= 1.3"), ("mave", "sac", 1 / 1.9, "time <= 1.9x"), ("mbpo", "sac", None, ""),
         ("mbpo-ref", "sac", None, "")]
# what a row's name runs: the algorithm and the settings over its paper profile. Ours run the paper
# profile as it is (the whole update compiled); sac-eager is the same sac with compile off; SB3's
# SAC runs at Table 1's entropy settings, as the sac it is timed against (its preset is sac-ref's)
RUNS = {"sac-eager": ("sac", {"compile": "off"}),
        "sb3-sac": ("sb3-sac", {"alpha_tuning": "fixed", "explore_noise": 0.2})}


def what_runs(name: str) -> tuple[str, dict | None]:
    return RUNS.get(name, (name, None))


START, END = "<!-- bench:start -->", "<!-- bench:end -->"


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
           skipped: list[str] | None = None) -> str:
    lines = [START, "", f"Measured {datetime.date.today()} by `make bench` on: {machine()}.", "",
             f"Training throughput: {args.warmup} warm-up steps, then twice {args.steps} steps, timed over "
             "the second (the first pays for compiling), one torch thread, one run at a time; each "
             f"algorithm of a row ran {args.repeats} times, alternating with the other, and steps/s is their "
             "mean (the runs in brackets). Ours run the paper profile, whose update is compiled whole "
             "(`compile=default`); `sac-eager` is the same sac with `compile=off`.", "",
             "| task | ours | steps/s | against | steps/s | ratio | asked | |", "|---|---|---:|---|---:|---:|---:|---|"]
    sps = {}
    for ours, ref in pairs:
        _, _, need, asked = next(p for p in PAIRS if p[:2] == (ours["algo"], ref["algo"]))
        ratio = ours["sps"] / ref["sps"]
        verdict = "" if need is None else ("met" if ratio >= need else "**not met**")
        lines.append(f"| {ours['env']} | {ours['algo']} | {runs(ours)} | {ref['algo']} | {runs(ref)} "
                     f"| {ratio:.2f} | {asked} | {verdict} |")
        sps.setdefault((ours["env"], ours["algo"]), ours["sps"])
        sps.setdefault((ref["env"], ref["algo"]), ref["sps"])
    if skipped:
        lines += ["", "Skipped, SBX not installed (`pip install -e '.[bench]'`): " + "; ".join(skipped) + "."]
    lines += ["", "A ratio is ours / against in steps/s; mave's time per step is 1 / ratio times sac's. "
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


def write(path: Path, section: str, start: str = START, end: str = END) -> None:
    """Replace the measured section of `path` (between `start` and `end`), keeping the hand-written
    text around it (analysis.report.replace_marked)."""
    from analysis.report import replace_marked
    replace_marked(path, start, end, section, head="# Benchmarks\n")

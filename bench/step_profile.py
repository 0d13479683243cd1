"""Where one training step's time goes: the real Trainer, its parts timed by wrappers.

`python -m bench.step_profile` builds the run `make bench` times (paper profile, one torch thread,
`--warmup` random steps, then twice `--steps` steps), wraps the parts of one environment step in
perf_counter timers, and reports each part's mean time per step over the second block (the first
pays for compiling). "loop and the rest" is the block's time per step less every named part; the
wrappers' own cost (about a microsecond a call) falls in it.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

# (key, what it covers), in the order of one step
PARTS = [("behaviour", "behaviour action: the NumPy actor on one state"),
         ("collect", "exploration noise, clip, dtype casts, episode resets (collect less its parts)"),
         ("env", "env.step: MuJoCo and the gymnasium wrappers"),
         ("insert", "buffer insert: five row writes from NumPy"),
         ("sample", "buffer sample: randint and five gathers"),
         ("iteration", "the compiled iteration: Dynamo's guards, then the inductor kernels"),
         ("update", "update's wrapper: k into a device scalar, the step mark, the loss copies"),
         ("learn", "learn's loss sums for the CSV (learn less sample and update)"),
         ("loop", "loop and the rest (step counters, k, the phase checks, the wrappers)")]


class Clock:
    """Seconds and calls per part, summed only while `armed`."""

    def __init__(self):
        self.spent = {key: 0.0 for key, _ in PARTS}
        self.calls = {key: 0 for key, _ in PARTS}
        self.armed = False

    def timed(self, fn, key: str):
        """fn, its time added to `key` while armed."""
        def call(*args, **kwargs):
            start = time.perf_counter()
            out = fn(*args, **kwargs)
            if self.armed:
                self.spent[key] += time.perf_counter() - start
                self.calls[key] += 1
            return out
        return call


def profile(algo: str, env: str, warmup: int, steps: int, guard_calls: int = 200, sets: dict | None = None) -> dict:
    """Milliseconds per step of each of PARTS over the second `steps` steps after warm-up, and
    the compiled iteration's guard cost per call (`guards_ms`), measured after the run."""
    if warmup % steps:  # the timed block runs between two evaluations, which fall every `steps` steps
        raise ValueError(f"step profile: --warmup ({warmup}) must be a multiple of --steps ({steps}): the timed "
                         "block runs between two evaluations, which fall every --steps steps")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    from baselines.registry import make_run

    from .throughput import bench_config

    cfg = bench_config(algo, env, warmup, steps, sets)
    clock = Clock()
    block = {}
    with tempfile.TemporaryDirectory(prefix="mave-profile-") as tmp:
        trainer = make_run(cfg, Path(tmp))
        agent = trainer.agent
        evaluate_and_log = trainer.evaluate_and_log

        def evaluation():  # the block runs from the evaluation at warmup + steps to the last one
            if clock.armed:
                block["end"], clock.armed = time.perf_counter(), False
            evaluate_and_log()
            if trainer.t == warmup + steps:
                block["start"], clock.armed = time.perf_counter(), True
        trainer.evaluate_and_log = evaluation
        # the inner parts first, so the outer timers include the inner ones' wrappers
        trainer.env.step = clock.timed(trainer.env.step, "env")
        trainer.buffer.add = clock.timed(trainer.buffer.add, "insert")
        trainer.buffer.sample = clock.timed(trainer.buffer.sample, "sample")
        trainer.behaviour = clock.timed(trainer.behaviour, "behaviour")
        compile_iteration = agent.compile_iteration

        def timed_compile():
            agent.compiled_iteration = clock.timed(compile_iteration(), "iteration")
            return agent.compiled_iteration
        agent.compile_iteration = timed_compile
        agent.update = clock.timed(agent.update, "update")
        trainer.collect = clock.timed(trainer.collect, "collect")
        trainer.learn = clock.timed(trainer.learn, "learn")
        trainer.run()
        guards = guard_ms(agent, trainer, guard_calls) if agent.compiled else None
    # the wrappers replace attributes: a part the loop stopped calling through one would time nothing
    unseen = [key for key, _ in PARTS if key != "loop" and not clock.calls[key]
              and (key != "iteration" or agent.compiled)]
    if unseen:
        raise RuntimeError(f"step profile: {', '.join(unseen)} never ran in the timed block; "
                           "the Trainer no longer calls it through the attribute this profile wraps")
    ms = {key: spent / steps * 1e3 for key, spent in clock.spent.items()}
    step_ms = (block["end"] - block["start"]) / steps * 1e3
    # outer timers hold the inner ones: leave each part its own time
    ms["collect"] -= ms["behaviour"] + ms["env"] + ms["insert"]
    ms["update"] -= ms["iteration"]
    ms["learn"] -= ms["sample"] + ms["update"] + ms["iteration"]
    ms["loop"] = step_ms - sum(ms[key] for key, _ in PARTS if key != "loop")
    return {"algo": algo, "env": env, "steps": steps, "step_ms": step_ms, "ms": ms, "guards_ms": guards,
            "torch": torch.__version__}


def guard_ms(agent, trainer, calls: int) -> float:
    """Time per call of the compiled iteration less the same call with Dynamo's guards skipped."""
    import torch

    fn = agent.compiled_iteration
    batch = agent.sample_batch(trainer.buffer, agent.cfg.batch_size, trainer.sampler)
    due = (agent.actor_due(), agent.targets_due())

    def per_call() -> float:
        start = time.perf_counter()
        with torch.no_grad():
            for _ in range(calls):
                torch.compiler.cudagraph_mark_step_begin()
                fn(batch, agent.k_input, *due)
        return (time.perf_counter() - start) / calls * 1e3
    times = {True: [], False: []}
    for _ in range(3):  # alternating, so drift in the machine's speed hits both alike
        for skip in (False, True):
            with torch.compiler.set_stance("default", skip_guard_eval_unsafe=skip):
                times[skip].append(per_call())
    return min(times[False]) - min(times[True])


def render(result: dict) -> str:
    """The profile as a markdown table."""
    ms = result["ms"]
    lines = [f"One step of `{result['algo']}` on {result['env']} (torch {result['torch']}): "
             f"{result['step_ms']:.2f} ms, {1e3 / result['step_ms']:.1f} steps/s, mean over "
             f"{result['steps']} steps.", "", "| part | ms per step | share |", "|---|---:|---:|"]
    for key, what in PARTS:
        lines.append(f"| {what} | {ms[key]:.3f} | {ms[key] / result['step_ms']:.0%} |")
    if result["guards_ms"] is not None:
        lines += ["", f"Dynamo's guards, inside the compiled iteration: {result['guards_ms']:.3f} ms per call "
                      "(the call timed with and without `skip_guard_eval_unsafe`, best of three each)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.step_profile", description=__doc__.splitlines()[0])
    p.add_argument("--algo", default="sac")
    p.add_argument("--env", default="Hopper-v5")
    p.add_argument("--warmup", type=int, default=5000)
    p.add_argument("--steps", type=int, default=1000)
    args = p.parse_args(argv)
    try:
        print(render(profile(args.algo, args.env, args.warmup, args.steps)))
    except ValueError as err:  # bad arguments: one line
        p.error(str(err))


if __name__ == "__main__":
    main()

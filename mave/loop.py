"""One run: uniform warm-up, collect, update, evaluate, checkpoint (Algorithm 1 with docs/REPRODUCTION.md).

A run is a pure function of (config, seed). Checkpoints are taken at an episode boundary (or
any time in the off-line phase), where the environment's only state is its RNG, so a resumed
run continues exactly where the killed one was and writes the same rows.
"""
from __future__ import annotations

import math
import os
import random
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import torch

from . import products, runlog
from .buffer import ReplayBuffer
from .config import Config
from .envs import dims, env_of
from .errors import DivergedError, RunFolderError
from .evaluate import EpisodeRunner, evaluate
from .schedules import k_at
from .std_forces import applies, at_buffer_states, record


def read_checkpoint(path: Path, map_location: str | torch.device | None = None) -> dict:
    """A checkpoint whose every record passes its CRC-32 (torch.load alone does not check, and
    loads flipped bytes in a tensor as data), through torch's safe loader: tensors and plain types
    only, so a checkpoint in a shared RESULTS folder cannot run code when a run resumes.
    `map_location` puts its tensors on that device (a GPU run read on a CPU machine)."""
    with zipfile.ZipFile(path) as archive:
        bad = archive.testzip()
    if bad is not None:
        raise ValueError(f"{path.name}: record {bad} fails its CRC check")
    return torch.load(path, weights_only=True, map_location=map_location)


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def matmul_backend(cfg: Config, run_dir: Path, resuming: bool) -> dict:
    """The products' backend of a run (mave/products.py) and why: a resumed run keeps the one it
    started with (config.json's `matmul`; MKL for a run started before there was a choice), so it
    stays a pure function of its start; else the config's `matmul`, or, for `auto`, the faster on
    the run's own critic shape, timed now, on a CPU (a GPU takes torch's own)."""
    if resuming:
        meta = runlog.read_meta(run_dir) or {}
        return {**meta.get("matmul", {"backend": "mkl"}), "chosen_by": "the run's start"}
    if cfg.device != "cpu":
        return {"backend": "mkl", "chosen_by": "device (torch's own product on a GPU)"}
    if cfg.matmul != "auto":
        return {"backend": cfg.matmul, "chosen_by": "config key matmul"}
    name, rates = products.choose(2, cfg.batch_size, cfg.hidden)
    return {"backend": name, "gflops": rates, "chosen_by": f"timing (oneDNN taken at {products.MARGIN}x MKL or more)"}


class Trainer:
    def __init__(self, cfg: Config, run_dir: Path, agent_cls):
        torch.set_num_threads(1)
        # denormals flushed to zero: Adam's second moments of gradients that stay zero (the std
        # net under std_bound=clamp, say) decay into them, and x86 computes on them several times slower
        torch.set_flush_denormal(True)
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        self.ckpt_path = self.run_dir / "checkpoint" / "state.pt"
        seed_everything(cfg.seed)
        self.env = env_of(cfg)
        obs_dim, act_dim = dims(self.env)
        self.act_dim = act_dim
        self.runner = EpisodeRunner(cfg.env, max(cfg.eval_episodes, cfg.qbias_episodes), **cfg.env_kwargs)
        self.matmul = matmul_backend(cfg, self.run_dir, self.has_checkpoint())
        products.use(self.matmul["backend"])  # before the nets are built and the update compiled
        self.agent = agent_cls(cfg, obs_dim, act_dim)
        self.buffer = ReplayBuffer(obs_dim, act_dim, min(cfg.buffer_size, cfg.total_steps), cfg.device)
        self.rng = np.random.default_rng(cfg.seed)  # warm-up actions, policy samples, exploration noise
        self.behaviour = self.agent.behaviour_policy(self.rng)
        self.sampler = torch.Generator(device=cfg.device).manual_seed(cfg.seed)  # minibatch indices
        self.log = runlog.RunLog(self.run_dir)
        self.t = 0
        self.episodes = 0
        self.obs = None  # None: the next collected step starts an episode
        self.loss_sums: dict[str, torch.Tensor] = {}  # summed on the device: no sync per update
        self.loss_counts: dict[str, int] = {}
        self.wall_time = 0.0
        self.train_time = 0.0  # since the last evaluation, for sps
        self.steps_since_eval = 0
        self.prepared, self.resume_state = False, None  # set by prepare(): the checkpoint to resume from

    # phases ----------------------------------------------------------------------------------
    def offline(self, t: int) -> bool:
        """Algorithm 1 lines 19-22: past T1 the off-line variant stops touching the environment."""
        return self.cfg.offline_after_t1 and t >= self.cfg.t1

    def collect(self) -> None:
        """Lines 5-7: one environment step with the noisy behaviour action, stored in R."""
        if self.obs is None:
            obs, _ = self.env.reset(seed=self.cfg.seed if self.episodes == 0 else None)
            self.obs = np.asarray(obs, dtype=np.float32)
            self.episodes += 1
        if self.t < self.cfg.warmup_steps:
            action = self.rng.uniform(-1.0, 1.0, self.act_dim)
        else:
            action = self.behaviour(self.obs)
            action = action + self.rng.normal(0.0, self.cfg.explore_noise, self.act_dim)
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        nxt, r, terminated, truncated, _ = self.env.step(action)
        nxt = np.asarray(nxt, dtype=np.float32)
        self.buffer.add(self.obs, action, r, nxt, terminated)
        self.obs = None if (terminated or truncated) else nxt

    def learn(self, k: float) -> None:
        """Lines 8-14, `updates_per_step` times."""
        self.agent.prepare(self.t, self.buffer, self.sampler)
        for _ in range(self.cfg.updates_per_step):
            out = self.agent.update(self.agent.sample_batch(self.buffer, self.cfg.batch_size, self.sampler), k)
            for name, value in out.items():  # TD3's actor loss comes every other update
                self.loss_sums[name] = self.loss_sums.get(name, 0.0) + value
                self.loss_counts[name] = self.loss_counts.get(name, 0) + 1

    def run(self) -> None:
        """Algorithm 1's loops (lines 4, 9, 15-18, 20-22): a step, its updates, t + 1, until T;
        evaluations and checkpoints between steps."""
        cfg = self.cfg
        if not self.prepared:
            self.prepare()
        if self.resume_state is not None:
            self.restore(self.resume_state)
            self.resume_state = None
            changed = runlog.versions_changed(self.run_dir)
            if changed:  # config.json keeps the start's versions and CPU; the run's log says what changed
                print(f"warning: {self.run_dir} resumes under other versions than it started "
                      f"with: {changed}", file=sys.stderr, flush=True)
            runlog.record_resume(self.run_dir, self.t)
        else:
            runlog.write_config(self.run_dir, cfg.to_dict(), matmul=self.matmul)
        rates = ", ".join(f"{n} {r:.0f} GFLOP/s" for n, r in self.matmul.get("gflops", {}).items())
        print(f"matmul: {self.matmul['backend']} ({self.matmul['chosen_by']}{'; ' + rates if rates else ''})", flush=True)
        checkpoint_due = False
        self.heartbeat(None)
        tick = time.perf_counter()
        while self.t < cfg.total_steps:
            offline = self.offline(self.t)
            if checkpoint_due and (offline or self.obs is None):
                self.train_time += time.perf_counter() - tick
                self.save_checkpoint()
                self.record_std_forces()
                tick = time.perf_counter()
                checkpoint_due = False
            if not offline:
                self.collect()
            if self.t >= cfg.warmup_steps:
                self.learn(k_at(cfg, self.t, offline))
            self.t += 1
            self.steps_since_eval += 1
            if self.t % cfg.eval_interval == 0:
                self.train_time += time.perf_counter() - tick
                self.evaluate_and_log()
                tick = time.perf_counter()
            if self.t % cfg.checkpoint_every == 0:
                checkpoint_due = True
        self.train_time += time.perf_counter() - tick
        self.save_checkpoint()  # the final agent, for what is read off a finished run (mave terminals, std-forces)
        self.record_std_forces()
        runlog.mark_done(self.run_dir, {"steps": self.t, "rows": len(self.log.rows),
                                        "wall_time_s": round(self.wall_time, 3)})
        self.close()

    def evaluate_and_log(self) -> None:
        cfg = self.cfg
        losses = {n: float(v) / self.loss_counts[n] for n, v in self.loss_sums.items()}
        bad = [n for n, v in losses.items() if not math.isfinite(v)]
        if bad:
            raise DivergedError(f"non-finite {', '.join(bad)} before step {self.t}")
        start = time.perf_counter()
        eval_index = self.t // cfg.eval_interval
        row = evaluate(self.agent, self.runner, cfg, eval_index)
        self.wall_time += self.train_time + (time.perf_counter() - start)
        offline = self.offline(self.t - 1)
        row.update(algo=cfg.algo, env=cfg.env, seed=cfg.seed, step=self.t,
                   phase="offline" if offline else "online",
                   k=k_at(cfg, self.t, offline) if self.agent.has_k else None,
                   critic_loss=losses.get("critic_loss"), actor_loss=losses.get("actor_loss"),
                   wall_time_s=round(self.wall_time, 3),
                   sps=round(self.steps_since_eval / self.train_time, 2) if self.train_time > 0 else None)
        self.log.append(row)
        self.write_side_logs()
        self.heartbeat(row["sps"])
        self.loss_sums, self.loss_counts = {}, {}
        self.train_time, self.steps_since_eval = 0.0, 0

    def write_side_logs(self) -> None:
        """The agent's rows since the last call (MBPO's model fits) into their CSVs: at each
        evaluation and before each checkpoint, which does not hold them, so a kill after a
        checkpoint loses none (a resume redoes later steps, and record_by_step replaces their rows)."""
        for name, columns, rows in self.agent.take_logs():
            runlog.record_by_step(self.run_dir / name, columns, rows)

    def record_std_forces(self) -> None:
        """`record_std_forces`: the std's two forces now, out of the training time and its RNG."""
        if self.cfg.record_std_forces and applies(self.agent.actor) and self.buffer.size:
            record(self.run_dir / "std_forces.csv", at_buffer_states(self.agent, self.buffer, self.cfg.seed, self.t))

    def heartbeat(self, sps: float | None) -> None:
        phase = ("warmup" if self.t < self.cfg.warmup_steps
                 else "offline" if self.offline(max(self.t - 1, 0)) else "online")
        runlog.write_heartbeat(self.run_dir, self.t, self.cfg.total_steps, phase, sps, self.wall_time)

    # checkpoints -----------------------------------------------------------------------------
    # state.pt is the newest checkpoint, state.prev.pt the one before; a new one is written to a
    # temp file, read back with the safe loader, and only then replaces state.pt (docs/DESIGN.md "Reliability")
    @property
    def prev_path(self) -> Path:
        return self.ckpt_path.with_name("state.prev.pt")

    def save_checkpoint(self) -> None:
        self.write_side_logs()
        np_state = np.random.get_state(legacy=False)
        state = {
            "t": self.t, "episodes": self.episodes, "rows": len(self.log.rows),
            "agent": self.agent.state_dict(), "buffer": self.buffer.state_dict(),
            # plain types and tensors only, so the checkpoint loads with weights_only=True
            "rng": {"python": random.getstate(),
                    "numpy_global": {"key": np_state["state"]["key"].tolist(), "pos": np_state["state"]["pos"],
                                     "has_gauss": np_state["has_gauss"], "gauss": np_state["gauss"]},
                    "torch": torch.get_rng_state(), "sampler": self.sampler.get_state(),
                    "loop": self.rng.bit_generator.state,
                    "env": self.env.unwrapped.np_random.bit_generator.state},
            "loss_sums": self.loss_sums, "loss_counts": self.loss_counts,
            "wall_time": self.wall_time, "train_time": self.train_time,
            "steps_since_eval": self.steps_since_eval,
        }
        self.ckpt_path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.ckpt_path.with_suffix(".tmp")
        torch.save(state, tmp)
        read_checkpoint(tmp)  # verified before it replaces anything
        if self.ckpt_path.exists():
            os.replace(self.ckpt_path, self.prev_path)
        os.replace(tmp, self.ckpt_path)

    def has_checkpoint(self) -> bool:
        return self.ckpt_path.exists() or self.prev_path.exists()

    def prepare(self) -> None:
        """Read the checkpoint to resume from, if any, before anything in the run folder changes.

        An unreadable newest checkpoint falls back to the previous one with a warning naming
        both; with none readable, RunFolderError says what to remove.
        """
        self.prepared, self.resume_state = True, None
        if not self.has_checkpoint():
            return
        failures = []
        for path in (self.ckpt_path, self.prev_path):
            if not path.exists():
                continue
            try:
                self.resume_state = read_checkpoint(path)
            except Exception as err:  # truncated, corrupted, or holding objects the safe loader refuses
                failures.append(f"{path.name}: {type(err).__name__}")
                continue
            if failures:
                print(f"warning: checkpoint {self.ckpt_path} is unreadable ({failures[0]}); "
                      f"resuming from the previous one, {path}", file=sys.stderr, flush=True)
            return
        raise RunFolderError(f"no readable checkpoint in {self.ckpt_path.parent} ({'; '.join(failures)}); "
                             f"remove the run folder {self.run_dir} to train this run again from step 0")

    def restore(self, state: dict) -> None:
        self.t, self.episodes = state["t"], state["episodes"]
        self.agent.load_state_dict(state["agent"])
        self.buffer.load_state_dict(state["buffer"])
        rng = state["rng"]
        random.setstate(rng["python"])
        g = rng["numpy_global"]
        np.random.set_state(("MT19937", np.array(g["key"], dtype=np.uint32), g["pos"], g["has_gauss"], g["gauss"]))
        torch.set_rng_state(rng["torch"])
        self.sampler.set_state(rng["sampler"])
        self.rng.bit_generator.state = rng["loop"]
        if self.episodes > 0:
            # the reset that starts the next episode draws from this state, as it would have
            self.env.reset(seed=self.cfg.seed)
            self.env.unwrapped.np_random.bit_generator.state = rng["env"]
        self.loss_sums, self.loss_counts = state["loss_sums"], state["loss_counts"]
        self.wall_time, self.train_time = state["wall_time"], state["train_time"]
        self.steps_since_eval = state["steps_since_eval"]
        self.obs = None
        self.log.load(state["rows"])
        self.log.flush()

    def close(self) -> None:
        self.env.close()
        self.runner.close()

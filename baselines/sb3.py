"""Stable-Baselines3's own SAC and TD3 with the shared hyperparameters, as an outside reference.

They run SB3's loop, not ours; a callback runs our evaluation every `eval_interval` steps and
writes the same eval.csv. Their presets (sweeps/algorithms.yaml) carry the settings of our
`sac-ref` and `td3-ref`, so each pair implements one algorithm. A killed SB3 run is not resumed:
it starts again from step 0.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import torch

from mave import runlog
from mave.config import Config
from mave.envs import env_of
from mave.evaluate import EpisodeRunner, evaluate


class SB3View:
    """What our evaluation needs of an agent, read off an SB3 model."""

    has_k = False

    def __init__(self, model, soft: bool):
        self.model, self.soft = model, soft

    def act(self, obs: np.ndarray, deterministic: bool) -> np.ndarray:
        return self.model.predict(obs, deterministic=deterministic)[0]

    def evaluation_policy(self):
        return lambda obs: self.act(obs, deterministic=True)

    def tensor(self, x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(x, dtype=np.float32), device=self.model.device)

    def evaluation_sampler(self, rng: np.random.Generator):
        """(a, log pi(a|s)) with the noise drawn from rng, as ours: fixed by (run seed, evaluation
        index) and leaving torch's stream, which SB3's own training draws from, untouched."""
        if not self.soft:
            return lambda obs: (self.act(obs, deterministic=True), np.zeros(len(obs)))

        @torch.no_grad()
        def draw(obs: np.ndarray):
            mean, log_std, _ = self.model.actor.get_action_dist_params(self.tensor(obs))
            noise = self.tensor(rng.standard_normal(tuple(mean.shape), dtype=np.float32))
            u = mean + log_std.exp() * noise
            a = torch.tanh(u)
            # SB3's squashed log-prob, its epsilon included (TanhBijector.log_prob_correction)
            logp = (-0.5 * noise.pow(2) - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
            logp = logp - torch.log(1.0 - a.pow(2) + 1e-6).sum(-1)
            return a.cpu().numpy(), logp.cpu().numpy()
        return draw

    def entropy_weight(self) -> float:
        """SB3's alpha now (its log_ent_coef when tuned), 0 for TD3."""
        if not self.soft:
            return 0.0
        log_coef = getattr(self.model, "log_ent_coef", None)
        return float(log_coef.detach().exp()) if log_coef is not None else float(self.model.ent_coef_tensor)

    @torch.no_grad()
    def min_q(self, s: np.ndarray, a: np.ndarray) -> np.ndarray:
        qs = self.model.critic(self.tensor(s), self.tensor(a))
        return torch.cat(qs, dim=1).min(1).values.cpu().numpy()

    @torch.no_grad()
    def policy_std(self, obs: np.ndarray) -> float | None:
        """Mean std of SAC's Gaussian before tanh (as ours for `policy=squashed`); None for TD3."""
        if not self.soft:
            return None
        _, log_std, _ = self.model.actor.get_action_dist_params(self.tensor(obs))
        return float(log_std.exp().mean())

    def model_errors(self, s, a, r, s_next):
        return None


def ent_coef(cfg: Config) -> str | float:
    """SAC's entropy coefficient as SB3 and SBX spell it: "auto_<initial alpha>" where alpha is tuned."""
    return f"auto_{cfg.alpha_init}" if cfg.alpha_tuning == "auto" else cfg.alpha


def build_model(cfg: Config, env):
    from stable_baselines3 import SAC, TD3
    from stable_baselines3.common.noise import NormalActionNoise

    act_dim = env.action_space.shape[0]
    noise = (NormalActionNoise(np.zeros(act_dim), np.full(act_dim, cfg.explore_noise))
             if cfg.explore_noise > 0 else None)
    common = dict(learning_rate=cfg.lr_actor, buffer_size=min(cfg.buffer_size, cfg.total_steps),
                  learning_starts=cfg.warmup_steps, batch_size=cfg.batch_size, tau=cfg.tau_critic,
                  gamma=cfg.gamma, train_freq=1, gradient_steps=cfg.updates_per_step, action_noise=noise,
                  policy_kwargs={"net_arch": [cfg.hidden, cfg.hidden]}, seed=cfg.seed, device=cfg.device,
                  verbose=0)
    if cfg.agent == "sb3-sac":
        return SAC("MlpPolicy", env, ent_coef=ent_coef(cfg),
                   target_entropy="auto" if cfg.target_entropy == "auto" else float(cfg.target_entropy),
                   **common)
    return TD3("MlpPolicy", env, policy_delay=cfg.policy_delay, target_policy_noise=cfg.target_noise,
               target_noise_clip=cfg.target_noise_clip, **common)


class SB3Run:
    """One SB3 run writing the files of docs/USAGE.md "What a run writes"; the same interface as mave.loop.Trainer."""

    def __init__(self, cfg: Config, run_dir: Path):
        torch.set_num_threads(1)
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.env = env_of(cfg)
        self.model = build_model(cfg, self.env)
        self.view = SB3View(self.model, soft=cfg.agent == "sb3-sac")
        self.runner = EpisodeRunner(cfg.env, max(cfg.eval_episodes, cfg.qbias_episodes), **cfg.env_kwargs)
        self.log = runlog.RunLog(self.run_dir)

    def prepare(self) -> None:
        """Nothing to read: an SB3 run restarts from step 0."""

    def run(self) -> None:
        from stable_baselines3.common.callbacks import BaseCallback

        cfg, outer = self.cfg, self

        class EvalCallback(BaseCallback):
            def _on_training_start(self) -> None:
                self.sums, self.counts = {}, {}
                self.tick, self.wall, self.last_t = time.perf_counter(), 0.0, 0

            def _on_step(self) -> bool:
                # SB3 logs the loss of its latest update; average them over the interval
                for ours, theirs in (("critic_loss", "train/critic_loss"), ("actor_loss", "train/actor_loss")):
                    if theirs in self.model.logger.name_to_value:
                        self.sums[ours] = self.sums.get(ours, 0.0) + self.model.logger.name_to_value[theirs]
                        self.counts[ours] = self.counts.get(ours, 0) + 1
                t = self.num_timesteps
                if t % cfg.eval_interval == 0:
                    train_time = time.perf_counter() - self.tick
                    start = time.perf_counter()
                    row = evaluate(outer.view, outer.runner, cfg, t // cfg.eval_interval)
                    self.wall += train_time + time.perf_counter() - start
                    row.update(algo=cfg.algo, env=cfg.env, seed=cfg.seed, step=t, phase="online",
                               wall_time_s=round(self.wall, 3), sps=round((t - self.last_t) / train_time, 2),
                               **{k: self.sums[k] / self.counts[k] for k in self.sums})
                    outer.log.append(row)
                    runlog.write_heartbeat(outer.run_dir, t, cfg.total_steps, "online", row["sps"], self.wall)
                    self.sums, self.counts, self.last_t = {}, {}, t
                    self.tick = time.perf_counter()
                return True

        runlog.write_config(self.run_dir, cfg.to_dict())
        self.model.learn(total_timesteps=cfg.total_steps, callback=EvalCallback())
        runlog.mark_done(self.run_dir, {"steps": cfg.total_steps, "rows": len(self.log.rows)})
        self.env.close()
        self.runner.close()

"""MBPO-style baseline (Janner et al., 2019) on the shared core (docs/REPRODUCTION.md 15 and 18).

A probabilistic ensemble of Gaussian nets, retrained every `mbpo_train_every` env steps on
the replay buffer with a holdout set and early stopping; short branched rollouts from buffer
states with a random elite per step; a model buffer; SAC updates on 5% real, 95% model data.
`mbpo` keeps Table 1's shared settings; `mbpo-ref` (sweeps/algorithms.yaml) sets the keys that
make it the authors' MBPO (jannerm/mbpo): their nets, bootstrap, best snapshots, model-buffer
sizing, truncated model observations, updates per step and tuned alpha.

Its parts are apart, as mbrl-lib keeps them: the ensemble (mbpo_ensemble.py), its trainer
(mbpo_training.py: holdout, early stopping, snapshots, elites) and the model environment
(mbpo_model_env.py: schedule, imagined steps, termination, rollouts); this file is the agent
that schedules them and feeds SAC. MAVE's own models share none of them: Eq. (8) and (10)
are squared errors of one net each, not an ensemble's likelihood.
"""
from __future__ import annotations

import torch

from mave.buffer import Batch, ReplayBuffer
from mave.optim import adam

from . import mbpo_training
from .mbpo_ensemble import GaussianEnsemble
from .mbpo_model_env import branched_rollouts, rollout_length, sample_step, task_schedule
from .sac import SAC


class MBPO(SAC):
    def __init__(self, cfg, obs_dim: int, act_dim: int):
        super().__init__(cfg, obs_dim, act_dim)
        # the model sees and predicts the observation's first `model_dims` entries (MBPO's
        # truncated Ant and Humanoid); the rest of a model state is carried from where it started
        self.model_dims = cfg.mbpo_model_obs_dims or obs_dim
        decay = tuple(float(x) for x in cfg.mbpo_weight_decay.split(",")) if cfg.mbpo_weight_decay else ()
        self.ensemble = GaussianEnsemble(cfg.mbpo_ensemble, self.model_dims, act_dim, cfg.mbpo_hidden or cfg.hidden,
                                         cfg.mbpo_elites, cfg.mbpo_layers, cfg.mbpo_activation,
                                         decay, cfg.mbpo_init).to(self.device)
        self.model_opt = adam(self.ensemble.parameters(), cfg.lr_dynamics)
        self.schedule = task_schedule(cfg.env, cfg.mbpo_schedule)
        self.model_buffer = ReplayBuffer(obs_dim, act_dim, self.model_buffer_capacity(0), cfg.device)
        self.fit_rows: list[dict] = []  # one per model fit, for model_fits.csv (`take_logs`)

    def epoch(self, t: int) -> int:
        """The schedule's epoch at env step t, counted from the end of the warm-up: the authors'
        counter starts at 0 after the initial exploration steps (softlearning/algorithms/
        rl_algorithm.py: `self._epoch = 0`, `_initial_exploration_hook` before the epoch loop;
        mbpo/algorithms/mbpo.py: `for self._epoch in ...range(self._epoch, self._n_epochs)`)."""
        return max(0, t - self.cfg.warmup_steps) // self.cfg.mbpo_epoch_length

    def model_buffer_capacity(self, t: int) -> int:
        """Rollouts per epoch times the rollout length times retained epochs: at the current length
        (MBPO's _reallocate_model_pool) or at the schedule's longest; capped by mbpo_max_model_buffer."""
        if self.cfg.mbpo_model_buffer != "current":
            return self.extra_buffer_rows(self.cfg)
        return self.model_buffer_rows(self.cfg, rollout_length(self.epoch(t), self.schedule))

    @staticmethod
    def model_buffer_rows(cfg, length: int) -> int:
        capacity = cfg.mbpo_rollouts_per_step * cfg.mbpo_epoch_length * cfg.mbpo_retain_epochs * length
        return min(capacity, cfg.mbpo_max_model_buffer) if cfg.mbpo_max_model_buffer else capacity

    @staticmethod
    def extra_buffer_rows(cfg) -> int:
        """The model buffer at the schedule's longest rollouts."""
        schedule = task_schedule(cfg.env, cfg.mbpo_schedule)
        return MBPO.model_buffer_rows(cfg, max(schedule[2], schedule[3]))

    @staticmethod
    def cost_unknown(cfg) -> str:
        """Without a cap on a fit's updates (mbpo-ref), each fit retrains on the whole buffer until its
        holdout stalls, so a step's cost grows with the buffer (docs/validation's mbpo-ref
        model_fits.csv: `updates` per fit against `real_rows`): the bench's first steps do not price it."""
        if cfg.mbpo_max_updates:
            return ""
        return "its model fits have no cap on their updates and grow with its buffer; the bench times its first steps only"

    def model_data(self, s, a, r, s_next) -> tuple[torch.Tensor, torch.Tensor]:
        """The ensemble's inputs (s, a) and targets (s' - s, r), on the model's dims of s."""
        d = self.model_dims
        return torch.cat([s[:, :d], a], -1), torch.cat([s_next[:, :d] - s[:, :d], r[:, None]], -1)

    # the model ---------------------------------------------------------------------------
    @staticmethod
    def fit_seconds_per_step(cfg, update_seconds: float) -> float | None:
        """Model-fit time per env step once every fit runs its cap of updates, as it does late in a
        long run (Hopper-v5 from about 50k steps here); None without a cap (mbpo-ref)."""
        if not cfg.mbpo_max_updates:
            return None
        return cfg.mbpo_max_updates * update_seconds / cfg.mbpo_train_every

    def train_model(self, buffer: ReplayBuffer, generator: torch.Generator) -> dict:
        """Fit the ensemble on all real data (baselines/mbpo_training.py). With `mbpo_bootstrap` each
        member draws its own resample of the training rows once per fit (MBPO's bnn.py); with
        `mbpo_best_snapshot` each member ends at the weights of its best holdout epoch."""
        n = buffer.size
        x, y = self.model_data(buffer.s[:n], buffer.a[:n], buffer.r[:n], buffer.s_next[:n])
        return mbpo_training.fit(self.ensemble, self.model_opt, x, y, self.cfg, generator)

    def holdout_mse(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        return mbpo_training.holdout_mse(self.ensemble, x, y)

    def predict(self, s: torch.Tensor, a: torch.Tensor, generator: torch.Generator) -> tuple:
        """One sampled step of a random elite per row: (s', r)."""
        return sample_step(self.ensemble, self.model_dims, s, a, generator)

    def rollout(self, buffer: ReplayBuffer, t: int, generator: torch.Generator) -> dict:
        """Branched rollouts of the current policy in the model, from real states, into the model
        buffer (baselines/mbpo_model_env.py). Returns their length and count, how many imagined
        steps they added, and how many of their starts the termination rule let run the whole length."""
        cfg = self.cfg
        h = rollout_length(self.epoch(t), self.schedule)
        n = cfg.mbpo_rollouts_per_step * cfg.mbpo_train_every
        starts = buffer.s[torch.randint(0, buffer.size, (n,), generator=generator, device=self.device)]
        rolled = branched_rollouts(self.actor.sample, lambda s, a: self.predict(s, a, generator), cfg.env,
                                   starts, h, self.model_buffer)
        return {"rollout_length": h, "rollouts": n, **rolled}

    def prepare(self, t: int, buffer: ReplayBuffer, generator: torch.Generator) -> None:
        if (t - self.cfg.warmup_steps) % self.cfg.mbpo_train_every == 0:
            fit = self.train_model(buffer, generator)
            self.model_buffer.resize(self.model_buffer_capacity(t))
            rolled = self.rollout(buffer, t, generator)
            self.fit_rows.append({"step": t, "epoch": self.epoch(t), **fit, **rolled,
                                  "model_buffer": self.model_buffer.size,
                                  "model_buffer_capacity": self.model_buffer.capacity})

    FIT_COLUMNS = ["step", "epoch", "real_rows", "holdout_rows", "epochs", "updates", "elite_holdout_mse",
                   "rollout_length", "rollouts", "model_steps", "alive_at_end", "model_buffer", "model_buffer_capacity"]

    def take_logs(self) -> list[tuple[str, list[str], list[dict]]]:
        """The model fits since the last call, for the run's model_fits.csv."""
        rows, self.fit_rows = self.fit_rows, []
        return [("model_fits.csv", self.FIT_COLUMNS, rows)] if rows else []

    def sample_batch(self, buffer: ReplayBuffer, batch_size: int, generator: torch.Generator) -> Batch:
        """`mbpo_real_ratio` of the batch from the real buffer, rounded down as the authors do
        (mbpo.py _training_batch: int(batch_size * real_ratio), 12 of 256), the rest from the model buffer."""
        n_real = max(1, int(self.cfg.mbpo_real_ratio * batch_size))
        real = buffer.sample(n_real, generator)
        if self.model_buffer.size == 0:
            return buffer.sample(batch_size, generator)
        fake = self.model_buffer.sample(batch_size - n_real, generator)
        return Batch(*(torch.cat([x, y]) for x, y in zip(real, fake)))

    @torch.no_grad()
    def model_errors(self, s, a, r, s_next) -> tuple[float, float]:
        """One-step MSE of the elites' mean prediction on transitions never trained on, over the
        state dims the model predicts."""
        dev = self.device
        s, a, r, s_next = (torch.as_tensor(x, dtype=torch.float32, device=dev) for x in (s, a, r, s_next))
        x, y = self.model_data(s, a, r, s_next)
        mean, _ = self.ensemble(x)
        mean = mean[self.ensemble.elites].mean(0)
        return float((mean[:, :-1] - y[:, :-1]).pow(2).mean()), float((mean[:, -1] - r).pow(2).mean())

    def modules(self) -> dict[str, object]:
        return {**super().modules(), "ensemble": self.ensemble, "model_opt": self.model_opt,
                "model_buffer": self.model_buffer}

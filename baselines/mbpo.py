"""MBPO-style baseline (Janner et al., 2019) on the shared core (docs/REPRODUCTION.md 15 and 18).

A probabilistic ensemble of Gaussian nets, retrained every `mbpo_train_every` env steps on
the replay buffer with a holdout set and early stopping; short branched rollouts from buffer
states with a random elite per step; a model buffer; SAC updates on 5% real, 95% model data.
`mbpo` keeps Table 1's shared settings; `mbpo-ref` (sweeps/algorithms.yaml) sets the keys that
make it the authors' MBPO (jannerm/mbpo): their nets, bootstrap, best snapshots, model-buffer
sizing, truncated model observations, updates per step and tuned alpha.
"""
from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from mave.agent import step
from mave.buffer import Batch, ReplayBuffer
from mave.nets import BatchedMLP
from mave.optim import adam
from mave.terminals import alive_rule

from .sac import SAC

# [min epoch, max epoch, min length, max length], epochs of 1000 steps: MBPO's configurations
# (Humanoid: the initial release's; mbpo-ref sets examples/config/humanoid/0.py's 20,300,1,25)
ROLLOUT_SCHEDULES = {"Hopper": (20, 150, 1, 15), "Walker2d": (20, 150, 1, 1),
                     "HalfCheetah": (20, 150, 1, 1), "Ant": (20, 100, 1, 25), "Humanoid": (20, 300, 1, 20)}


def rollout_length(epoch: int, schedule: tuple[int, int, int, int]) -> int:
    """MBPO's linear schedule: min length until min epoch, rising to max length at max epoch
    (jannerm/mbpo mbpo/algorithms/mbpo.py, _set_rollout_length)."""
    lo_epoch, hi_epoch, lo_len, hi_len = schedule
    if epoch <= lo_epoch:
        return lo_len
    frac = min(1.0, (epoch - lo_epoch) / (hi_epoch - lo_epoch))
    return int(lo_len + frac * (hi_len - lo_len))


def task_schedule(env_id: str, override: str) -> tuple[int, int, int, int]:
    if override:
        return tuple(int(x) for x in override.split(","))  # type: ignore[return-value]
    return ROLLOUT_SCHEDULES.get(env_id.split("-")[0], (20, 150, 1, 1))


def not_terminated(env_id: str, s_next: torch.Tensor) -> torch.Tensor:
    """The task's own termination rule (mave.terminals) on predicted next states; a non-finite
    state counts as terminated (`MBPO.rollout` also keeps it out of the model buffer)."""
    rule = alive_rule(env_id)
    finite = torch.isfinite(s_next).all(-1)
    return finite if rule is None else finite & rule(s_next)


def mbpo_init_(net: BatchedMLP) -> None:
    """The authors' initialisation (mbpo/models/fc.py, construct_vars): weights from a normal of std
    1/(2 sqrt(fan_in)) truncated at two stds (tf.truncated_normal_initializer), biases zero."""
    with torch.no_grad():
        for layer in net.layers:
            std = 1.0 / (2.0 * math.sqrt(layer.weight.shape[1]))
            nn.init.trunc_normal_(layer.weight, std=std, a=-2.0 * std, b=2.0 * std)
            layer.bias.zero_()


def input_scale(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Mean and std of the model's inputs as the authors' scaler fits them (mbpo/models/utils.py,
    TensorStandardScaler.fit): np.std (ddof 0), a std below 1e-12 set to 1."""
    std = x.std(0, correction=0)
    return x.mean(0), torch.where(std < 1e-12, torch.ones_like(std), std)


class GaussianEnsemble(nn.Module):
    """E nets (s, a) -> N(mean, var) over (s' - s, r), with MBPO's soft-bounded log-variance."""

    def __init__(self, members: int, obs_dim: int, act_dim: int, hidden: int, elites: int,
                 depth: int = 2, activation: str = "relu", weight_decay: tuple[float, ...] = (),
                 init: str = "torch"):
        super().__init__()
        self.out_dim = obs_dim + 1
        self.net = BatchedMLP(members, obs_dim + act_dim, 2 * self.out_dim, hidden, depth, activation)
        if init == "mbpo":
            mbpo_init_(self.net)
        self.weight_decay = weight_decay  # per layer, on the weights (not biases), as MBPO's FC layers
        self.max_logvar = nn.Parameter(torch.full((self.out_dim,), 0.5))
        self.min_logvar = nn.Parameter(torch.full((self.out_dim,), -10.0))
        self.register_buffer("in_mean", torch.zeros(obs_dim + act_dim))
        self.register_buffer("in_std", torch.ones(obs_dim + act_dim))
        self.register_buffer("elites", torch.arange(elites))  # the members used for prediction

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        out = self.net((x - self.in_mean) / self.in_std)
        mean, logvar = out[..., : self.out_dim], out[..., self.out_dim:]
        logvar = self.max_logvar - F.softplus(self.max_logvar - logvar)
        logvar = self.min_logvar + F.softplus(logvar - self.min_logvar)
        return mean, logvar

    def nll(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Gaussian negative log-likelihood per member, plus MBPO's log-variance bound penalty."""
        mean, logvar = self(x)
        per_member = (((mean - y).pow(2) * torch.exp(-logvar)) + logvar).mean((-1, -2))
        return per_member.sum() + 0.01 * (self.max_logvar.sum() - self.min_logvar.sum()) + self.decay_penalty()

    def decay_penalty(self) -> torch.Tensor | float:
        """sum over layers of decay * ||W||^2 / 2 (tf.nn.l2_loss), all members together."""
        return sum(d * 0.5 * layer.weight.pow(2).sum()
                   for d, layer in zip(self.weight_decay, self.net.layers) if d)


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
        length = (rollout_length(self.epoch(t), self.schedule) if self.cfg.mbpo_model_buffer == "current"
                  else max(self.schedule[2], self.schedule[3]))
        return self.model_buffer_rows(self.cfg, length)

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
        """Fit the ensemble on all real data, early-stopped on a holdout; keep the best elites.
        Returns what the authors' code logs of a fit (mbpo.py _train_model: the holdout loss, epochs).

        With `mbpo_bootstrap` each member draws its own resample of the training rows once per
        fit (MBPO's bnn.py); with `mbpo_best_snapshot` each member ends at the weights of its best
        holdout epoch, and the first epoch counts as an improvement (MBPO's 1e10 start).
        """
        cfg = self.cfg
        n = buffer.size
        perm = torch.randperm(n, generator=generator, device=self.device)
        n_hold = min(cfg.mbpo_holdout_max, int(cfg.mbpo_holdout_frac * n))
        x, y = self.model_data(buffer.s[:n], buffer.a[:n], buffer.r[:n], buffer.s_next[:n])
        hold, train = perm[:n_hold], perm[n_hold:]
        mean, std = input_scale(x[train])  # on the training rows, as bnn.py fits its scaler
        self.ensemble.in_mean.copy_(mean)
        self.ensemble.in_std.copy_(std)
        members = cfg.mbpo_ensemble
        rows = (train[torch.randint(0, len(train), (members, len(train)), generator=generator, device=self.device)]
                if cfg.mbpo_bootstrap else train.expand(members, -1))
        layers = list(self.ensemble.net.parameters())  # per-member weights and biases
        snapshot = [p.detach().clone() for p in layers] if cfg.mbpo_best_snapshot else None
        best = (torch.full((members,), 1e10, device=self.device) if snapshot is not None
                else self.holdout_mse(x[hold], y[hold]))
        cap = cfg.mbpo_max_updates or math.inf
        stale, updates, epochs = 0, 0, 0
        while stale < cfg.mbpo_patience and updates < cap:
            epochs += 1
            # each member sees its own shuffle of its rows
            shuffle = torch.stack([torch.randperm(len(train), generator=generator, device=self.device)
                                   for _ in range(members)])
            order = rows.gather(1, shuffle)
            for i in range(0, len(train), cfg.batch_size):
                idx = order[:, i: i + cfg.batch_size]
                step(self.model_opt, self.ensemble.nll(x[idx], y[idx]))
                updates += 1
                if updates >= cap:
                    break
            mse = self.holdout_mse(x[hold], y[hold])
            improved = (best - mse) / best.clamp_min(1e-12) > 0.01
            best = torch.where(improved, mse, best)
            if snapshot is not None:
                with torch.no_grad():
                    for saved, p in zip(snapshot, layers):
                        saved[improved] = p[improved]
            stale = 0 if bool(improved.any()) else stale + 1
        if snapshot is not None:
            with torch.no_grad():
                for saved, p in zip(snapshot, layers):
                    p.copy_(saved)
        final = self.holdout_mse(x[hold], y[hold])
        self.ensemble.elites.copy_(torch.argsort(final)[: cfg.mbpo_elites])
        return {"real_rows": n, "holdout_rows": n_hold, "epochs": epochs, "updates": updates,
                "elite_holdout_mse": float(final[self.ensemble.elites].mean()) if n_hold else None}

    @torch.no_grad()
    def holdout_mse(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        if len(x) == 0:
            return torch.zeros(self.cfg.mbpo_ensemble, device=self.device)
        mean, _ = self.ensemble(x)
        return (mean - y).pow(2).mean((-1, -2))

    @torch.no_grad()
    def predict(self, s: torch.Tensor, a: torch.Tensor, generator: torch.Generator) -> tuple:
        """One sampled step of a random elite per row: (s', r)."""
        mean, logvar = self.ensemble(torch.cat([s[:, :self.model_dims], a], -1))
        elites = self.ensemble.elites
        pick = elites[torch.randint(0, len(elites), (len(s),), generator=generator, device=self.device)]
        rows = torch.arange(len(s), device=self.device)
        mean, std = mean[pick, rows], (0.5 * logvar[pick, rows]).exp()
        noise = torch.randn(mean.shape, generator=generator, device=self.device)
        out = mean + std * noise
        d = self.model_dims
        return torch.cat([s[:, :d] + out[:, :-1], s[:, d:]], -1), out[:, -1]

    @torch.no_grad()
    def rollout(self, buffer: ReplayBuffer, t: int, generator: torch.Generator) -> dict:
        """Branched rollouts of the current policy in the model, from real states, into the model buffer.
        A step whose predicted state or reward is not finite is dropped and ends its rollout: a
        diverging model cannot put NaN into the SAC targets. Returns their length, how many
        imagined steps they added, and how many of their starts the termination rule let run the
        whole length."""
        cfg = self.cfg
        h = rollout_length(self.epoch(t), self.schedule)
        n = cfg.mbpo_rollouts_per_step * cfg.mbpo_train_every
        s = buffer.s[torch.randint(0, buffer.size, (n,), generator=generator, device=self.device)]
        added = 0
        for _ in range(h):
            a = self.actor.sample(s)[0]
            s_next, r = self.predict(s, a, generator)
            finite = torch.isfinite(s_next).all(-1) & torch.isfinite(r)
            alive = not_terminated(cfg.env, s_next) & finite
            self.model_buffer.add_batch(s[finite], a[finite], r[finite], s_next[finite], ~alive[finite])
            added += int(finite.sum())
            s = s_next[alive]
            if len(s) == 0:
                break
        return {"rollout_length": h, "rollouts": n, "model_steps": added, "alive_at_end": len(s)}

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

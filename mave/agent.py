"""The shared actor-critic core and MAVE (Algorithm 1, lines 10-14).

`ActorCritic.iteration` is one iteration in the paper's order: critic (line 10), actor (line 11),
whatever model the algorithm learns (lines 12-13), target critics (line 14); mave/engine.py runs
it, eager or compiled. An algorithm changes only the pieces it differs in: `critic_terms`
(prediction and target of its critic loss), `policy_loss`, `update_model`. The critic's loss is
one job in stages: MAVE's `critic_parts` computes the inputs of Eq. (12)-(14) (the ablations
swap one each, mave/ablations.py), `critic_terms` combines them into Eq. (12)'s prediction and
target, and `critic_update_loss` is the loss of those (or the `blend` reading's, from the parts).
"""
from __future__ import annotations

import copy

import numpy as np
import torch

from . import losses
from .ablations import ABLATIONS
from .buffer import Batch, ReplayBuffer
from .config import Config, target_entropy
from .nets import RewardModel, Temperature, TransitionModel, TwinCritic
from .policies import gaussian_policy
from .engine import UpdateEngine
from .optim import adam
from .terminals import alive_rule


class ActorCritic(UpdateEngine):
    """A soft actor-critic with fixed alpha; subclasses define the critic's target."""

    has_k = False  # only MAVE's target has the weight k of Eq. (12)
    soft = True  # the critic includes the entropy bonus (for q_bias's Monte-Carlo return)

    def __init__(self, cfg: Config, obs_dim: int, act_dim: int):
        """Lines 1-3: the actor, the twin critics and their targets, and the optimizers at Table 1's rates."""
        self.cfg = cfg
        self.device = torch.device(cfg.device)
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.actor = self.make_actor().to(self.device)
        self.critic = TwinCritic(obs_dim, act_dim, cfg.hidden).to(self.device)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        # tau_a = 1 (Table 1) makes theta' = theta; a lagged copy exists only when tau_a < 1
        self.actor_target = (self.actor if cfg.tau_actor >= 1.0
                             else copy.deepcopy(self.actor).requires_grad_(False))
        self.actor_opt = adam(self.actor.parameters(), cfg.lr_actor)
        self.critic_opt = adam(self.critic.parameters(), cfg.lr_critic)
        # alpha: Table 1's constant, or learned toward a target entropy (alpha_tuning=auto)
        self.temperature = None
        if cfg.alpha_tuning == "auto":
            self.temperature = Temperature(cfg.alpha_init).to(self.device)
            self.temperature_opt = adam(self.temperature.parameters(), cfg.lr_actor)
            self.target_entropy = target_entropy(cfg, act_dim)
        self.init_engine(cfg)

    def make_actor(self) -> torch.nn.Module:
        return gaussian_policy(self.obs_dim, self.act_dim, self.cfg.hidden, self.cfg)

    # acting -------------------------------------------------------------------------------
    @torch.inference_mode()
    def act(self, obs: np.ndarray, deterministic: bool) -> np.ndarray:
        """Actions for a batch of observations, or for one."""
        s = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
        single = s.dim() == 1
        s = s.unsqueeze(0) if single else s
        a = self.actor.mode(s) if deterministic else self.actor.sample(s)[0]
        return (a[0] if single else a).cpu().numpy()

    def behaviour_policy(self, rng: np.random.Generator):
        """a ~ pi(.|s) for one state, before exploration noise (Algorithm 1 line 5).

        On CPU a NumPy function on views of the actor's weights: for a single state torch's
        per-op overhead costs more than the arithmetic. Elsewhere the torch actor.
        """
        if self.device.type == "cpu":
            draw = self.actor.numpy_sampler(rng, live=True, log_prob=False)
            return lambda obs: draw(obs)[0]
        return lambda obs: self.act(obs, deterministic=False)

    def evaluation_policy(self):
        """The deterministic policy as a NumPy function, its weights copied now (docs/REPRODUCTION.md 11)."""
        return self.actor.numpy_mode()

    def evaluation_sampler(self, rng: np.random.Generator):
        """(a, log pi(a|s)) for a batch of states, as NumPy, its weights copied now (for q_bias)."""
        return self.actor.numpy_sampler(rng)

    @torch.no_grad()
    def min_q(self, s: np.ndarray, a: np.ndarray) -> np.ndarray:
        q = self.critic(torch.as_tensor(s, dtype=torch.float32, device=self.device),
                      torch.as_tensor(a, dtype=torch.float32, device=self.device))
        return q.min(0).values.cpu().numpy()

    # data ------------------------------------------------------------------------------------
    def prepare(self, t: int, buffer: ReplayBuffer, generator: torch.Generator) -> None:
        """Called before the updates of step t; model-based baselines train and roll out here."""

    def take_logs(self) -> list[tuple[str, list[str], list[dict]]]:
        """(file name, columns, rows keyed by step) an agent logs beside eval.csv since the last call."""
        return []

    @staticmethod
    def extra_buffer_rows(cfg) -> int:
        """Transitions the agent holds beside the replay buffer at most (MBPO's model buffer), for `mave plan`."""
        return 0

    @staticmethod
    def cost_unknown(cfg) -> str:
        """Why a bench rate of the run's first steps cannot price the whole run; empty where it can."""
        return ""

    def sample_batch(self, buffer: ReplayBuffer, batch_size: int, generator: torch.Generator) -> Batch:
        return buffer.sample(batch_size, generator)

    # one iteration --------------------------------------------------------------------------
    def iteration(self, batch: Batch, k, actor_due: bool, targets_due: bool) -> dict[str, torch.Tensor]:
        """Critic (line 10), actor (line 11), alpha when learned, model (lines 12-13), targets (line 14)."""
        out = {"critic_loss": self.descend("critic_opt", self.critic_update_loss, batch, k)}
        if actor_due:
            out["actor_loss"] = self.descend("actor_opt", self.policy_loss, batch)
            if self.temperature is not None:
                out["alpha_loss"] = self.descend("temperature_opt", self.temperature_objective, batch)
        out.update(self.update_model(batch))
        if targets_due:
            self.update_targets()
        return out

    def critic_update_loss(self, batch: Batch, k) -> torch.Tensor:
        """Eq. (12)'s loss from the algorithm's critic terms."""
        return losses.critic_loss(*self.critic_terms(batch, k))

    @property
    def alpha(self):
        """The entropy weight the losses use: a float, or the learned alpha as a detached tensor."""
        return self.cfg.alpha if self.temperature is None else self.temperature().detach()

    def entropy_weight(self) -> float:
        """alpha now, as a number (q_bias's soft return); 0 for an agent whose critic is not soft."""
        return float(self.alpha) if self.soft else 0.0

    def temperature_objective(self, batch: Batch) -> torch.Tensor:
        """J(alpha) at fresh samples of the just-updated policy."""
        with torch.no_grad():
            logp = self.actor.objective_sample(batch.s)[1]
        return losses.temperature_loss(self.temperature.log_alpha, logp, self.target_entropy)

    def actor_due(self) -> bool:
        return True

    def targets_due(self) -> bool:
        return True

    def update_targets(self) -> None:
        """Line 14: w' <- tau_c w + (1 - tau_c) w'; the actor's target likewise when tau_a < 1."""
        losses.soft_update(self.critic_target, self.critic, self.cfg.tau_critic)
        if self.actor_target is not self.actor:
            losses.soft_update(self.actor_target, self.actor, self.cfg.tau_actor)

    def critic_terms(self, batch: Batch, k: float) -> tuple[torch.Tensor, torch.Tensor]:
        raise NotImplementedError

    def policy_loss(self, batch: Batch) -> torch.Tensor:
        """-J(theta), Eq. (16); the critic's weights are frozen so only the actor gets gradients."""
        a_pi, logp_pi = self.actor.objective_sample(batch.s)
        min_q_pi = self.critic(batch.s, a_pi, frozen=True).min(0).values
        return losses.actor_loss(min_q_pi, logp_pi, self.alpha)

    def update_model(self, batch: Batch) -> dict[str, torch.Tensor]:
        return {}

    @torch.no_grad()
    def next_action(self, s_next: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """a' ~ pi_theta'(.|s') and its log-prob, at the real next state (docs/REPRODUCTION.md 3)."""
        return self.actor_target.sample(s_next)

    @torch.no_grad()
    def policy_std(self, obs: np.ndarray) -> float | None:
        """Mean std of the stochastic policy over these states (policy_std of docs/USAGE.md "What a run writes")."""
        s = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
        return float(self.actor.distribution(s)[1].mean())

    # model errors for the CSV (docs/USAGE.md "What a run writes"); model-free agents have none
    def model_errors(self, s, a, r, s_next) -> tuple[float, float] | None:
        return None

    # checkpointing -------------------------------------------------------------------------
    def modules(self) -> dict[str, object]:
        mods = {"actor": self.actor, "critic": self.critic, "critic_target": self.critic_target,
                "actor_opt": self.actor_opt, "critic_opt": self.critic_opt}
        if self.actor_target is not self.actor:
            mods["actor_target"] = self.actor_target
        if self.temperature is not None:
            mods.update(temperature=self.temperature, temperature_opt=self.temperature_opt)
        return mods

    def state_dict(self) -> dict:
        return {"updates": self.updates, **{n: m.state_dict() for n, m in self.modules().items()}}

    def load_state_dict(self, state: dict) -> None:
        self.updates = state["updates"]
        for name, module in self.modules().items():
            module.load_state_dict(state[name])


class MAVE(ActorCritic):
    """MAVE: SAC whose critic target blends a one-step model prediction with weight k."""

    has_k = True

    def __init__(self, cfg: Config, obs_dim: int, act_dim: int):
        """Lines 1-3 with the transition model p_lambda and the reward model r_mu."""
        super().__init__(cfg, obs_dim, act_dim)
        self.transition = TransitionModel(obs_dim, act_dim, cfg.hidden, with_std=cfg.transition_sample,
                                          min_std=cfg.min_std).to(self.device)
        self.reward = RewardModel(obs_dim, act_dim, cfg.hidden).to(self.device)
        self.model_opt = adam(list(self.transition.parameters()) + list(self.reward.parameters()),
                              cfg.lr_dynamics)
        # the task's termination rule for s'_p, or None: the buffer's flag (docs/REPRODUCTION.md 6)
        self.alive = alive_rule(cfg.env) if cfg.model_terminal == "rule" else None
        self.pieces = ABLATIONS[cfg.ablation]  # s'_p, r_mu and a_bar, or the buffer's in their place

    def predict_next_state(self, s: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        """s'_p = s + p_lambda(s, a): the mean, or a sample when `transition_sample` is on."""
        delta, std = self.transition(s, a)
        if std is not None:
            delta = delta + std * torch.randn_like(delta)
        return losses.predicted_next_state(s, delta)

    def critic_parts(self, batch: Batch, k) -> tuple[torch.Tensor, ...]:
        """Q(s, a_bar), Q(s, a), and the model and real targets of Eq. (12)-(14).

        The ablations swap one piece each (Appendix I, mave/ablations.py); `next_action_at` and
        `model_terminal` choose the model half's a' and terminal mask (docs/REPRODUCTION.md 3 and 6).
        """
        s, a, r, s_next, not_done = batch
        cfg = self.cfg
        n = s.shape[0]
        with torch.no_grad():
            a_bar = self.actor.sample(s)[0]  # a_bar ~ pi_theta(.|s)
            if cfg.abar_noise > 0:  # the harness's probe: the critic fitted around the policy's actions
                a_bar = (a_bar + cfg.abar_noise * torch.randn_like(a_bar)).clamp(-1.0, 1.0)
            a_next, logp_next = self.next_action(s_next)
            s_pred = self.pieces.next_state(self, batch, a_bar)
            r_model = self.pieces.reward(self, batch, a_bar, s_pred)
            a_next_model = a_next if cfg.next_action_at == "real" else self.next_action(s_pred)[0]
            # both target evaluations in one batched call: rows [:n] at s', rows [n:] at s'_p
            q_next = self.critic_target(torch.cat([s_next, s_pred]), torch.cat([a_next, a_next_model]))
            min_q = q_next.min(0).values
            not_done_model = (self.alive(s_pred).to(not_done.dtype) if self.alive is not None
                              else not_done)
            alpha = self.alpha
            y_real = losses.soft_td_target(r, min_q[:n], logp_next, not_done, cfg.gamma, alpha)
            y_model = losses.soft_model_based_target(r_model, min_q[n:], logp_next, not_done_model,
                                                     not_done, cfg.gamma, alpha)
        a_current = self.pieces.current_action(batch, a_bar)
        if a_current is a:  # one call serves both halves of the prediction
            q_buffer = q_on_policy = self.critic(s, a)
        else:
            q = self.critic(torch.cat([s, s]), torch.cat([a, a_current]))
            q_buffer, q_on_policy = q[:, :n], q[:, n:]
        return q_on_policy, q_buffer, y_model, y_real

    def critic_terms(self, batch: Batch, k) -> tuple[torch.Tensor, torch.Tensor]:
        """Prediction and target of Eq. (12) as written."""
        q_on_policy, q_buffer, y_model, y_real = self.critic_parts(batch, k)
        return losses.blended_prediction(k, q_on_policy, q_buffer), losses.mave_target(k, y_model, y_real)

    def critic_update_loss(self, batch: Batch, k) -> torch.Tensor:
        """Eq. (12), or with `critic_loss_form=blend` the blend of the two squared losses."""
        if self.cfg.critic_loss_form == "blend":
            return losses.blended_critic_loss(k, *self.critic_parts(batch, k))
        return losses.critic_loss(*self.critic_terms(batch, k))

    def model_losses(self, batch: Batch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Eq. (8) and (10) and their sum (with the std head's NLL when it samples)."""
        delta, std = self.transition(batch.s, batch.a)
        loss_p = losses.transition_loss(batch.s, delta, batch.s_next)
        loss_r = losses.reward_loss(self.reward(batch.s, batch.a, batch.s_next), batch.r)
        total = loss_p + loss_r
        if std is not None:
            total = total + losses.transition_std_loss(batch.s, delta, std, batch.s_next)
        return total, loss_p, loss_r

    def update_model(self, batch: Batch) -> dict[str, torch.Tensor]:
        """Eq. (9) and (11): one Adam step on the transition and reward nets."""
        _, loss_p, loss_r = self.descend("model_opt", self.model_losses, batch)
        return {"transition_loss": loss_p, "reward_loss": loss_r}

    @torch.no_grad()
    def model_errors(self, s, a, r, s_next) -> tuple[float, float]:
        """What the target uses, on transitions never trained on: the mean one-step state error of
        s'_p = s + p_lambda(s, a) per state element, and of r_mu(s, a, s'_p) at that predicted s'_p;
        squared errors that stand in for Eq. (15)'s delta and xi, which are not computable here."""
        dev = self.device
        s, a, r, s_next = (torch.as_tensor(x, dtype=torch.float32, device=dev) for x in (s, a, r, s_next))
        s_pred = losses.predicted_next_state(s, self.transition(s, a)[0])
        state_mse = (s_pred - s_next).pow(2).mean()
        reward_mse = (self.reward(s, a, s_pred) - r).pow(2).mean()
        return float(state_mse), float(reward_mse)

    def modules(self) -> dict[str, object]:
        return {**super().modules(), "transition": self.transition, "reward": self.reward,
                "model_opt": self.model_opt}

"""The paper's equations, one function each. Tensors are batches; `not_done` is 1 - terminated.

Eq. (12)-(14) are written in the finite combined form of docs/REPRODUCTION.md 2: the (1-k) that Eq. (12)
puts in front of Eq. (13) cancels the singular alpha/(1-k), leaving one entropy term.
"""
from __future__ import annotations

import torch
from torch import nn


def predicted_next_state(s: torch.Tensor, delta: torch.Tensor) -> torch.Tensor:
    """s'_p = s + p_lambda(s, a): the relative transition of Section 4.2."""
    return s + delta


def transition_loss(s: torch.Tensor, delta: torch.Tensor, s_next: torch.Tensor) -> torch.Tensor:
    """D(lambda) = E[1/2 ||s + p_lambda(s, a) - s'||^2], Eq. (8)."""
    return 0.5 * (predicted_next_state(s, delta) - s_next).pow(2).sum(-1).mean()


def reward_loss(r_model: torch.Tensor, r: torch.Tensor) -> torch.Tensor:
    """D(mu) = E[1/2 (r_mu(s, a, s') - r)^2], Eq. (10)."""
    return 0.5 * (r_model - r).pow(2).mean()


def transition_std_loss(s: torch.Tensor, delta: torch.Tensor, std: torch.Tensor,
                        s_next: torch.Tensor) -> torch.Tensor:
    """Gaussian NLL of the std head with the mean held fixed: the harness's own rule (docs/REPRODUCTION.md 4).

    The paper trains no variance; this only serves `transition_sample=true`, and it leaves the
    mean to Eq. (8) alone.
    """
    err = (predicted_next_state(s, delta.detach()) - s_next).pow(2)
    return (0.5 * err / std.pow(2) + std.log()).sum(-1).mean()


def entropy_bonus(logp_next, not_done, gamma: float, alpha: float):
    """g alpha log pi(a'|s'), masked where s' is terminal: the entropy term of Eq. (13)."""
    return gamma * not_done * alpha * logp_next


def soft_td_target(r, min_q_next, logp_next, not_done, gamma: float, alpha: float):
    """y = r + gamma [min Q'(s', a') - alpha log pi(a'|s')], Eq. (13) at k = 0 (SAC's target)."""
    return (r + gamma * not_done * min_q_next) - entropy_bonus(logp_next, not_done, gamma, alpha)


def model_based_target(r_model, min_q_pred_next, not_done_model, gamma: float):
    """Q^t(s'_p, a') = r_mu(s, a_bar, s'_p) + gamma min Q'(s'_p, a'), Eq. (14).

    `not_done_model` masks where s'_p is terminal (docs/REPRODUCTION.md 6).
    """
    return r_model + gamma * not_done_model * min_q_pred_next


def soft_model_based_target(r_model, min_q_pred_next, logp_next, not_done_model, not_done,
                            gamma: float, alpha: float):
    """Eq. (14) less the entropy term of Eq. (13), so that k of it plus (1-k) of SAC's target is
    the combined target of docs/REPRODUCTION.md 2; the entropy term belongs to a' at the real s'."""
    return model_based_target(r_model, min_q_pred_next, not_done_model, gamma) \
        - entropy_bonus(logp_next, not_done, gamma, alpha)


def mave_target(k, y_model, y_real):
    """Combined target of Eq. (12)-(14) (docs/REPRODUCTION.md 2), from the two targets above:

    y = k [r_mu + g min Q'(s'_p, a')] + (1-k) [r + g min Q'(s', a')] - g alpha log pi(a'|s').
    """
    return k * y_model + (1.0 - k) * y_real


def blended_prediction(k, q_on_policy: torch.Tensor, q_buffer: torch.Tensor) -> torch.Tensor:
    """k Q(s, a_bar) + (1-k) Q(s, a): the prediction side of Eq. (12)."""
    return k * q_on_policy + (1.0 - k) * q_buffer


def blended_critic_loss(k, q_on_policy, q_buffer, y_model, y_real) -> torch.Tensor:
    """k (Q(s, a_bar) - y_model)^2 + (1-k) (Q(s, a) - y_real)^2, per critic, summed over critics.

    The harness's diagnostic reading of Eq. (12) (`critic_loss_form=blend`): Eq. (12) squares one
    blended difference, which pins down only the blend of the two Q values, not each.
    """
    model = (q_on_policy - y_model.detach()).pow(2)
    real = (q_buffer - y_real.detach()).pow(2)
    return (k * model + (1.0 - k) * real).mean(-1).sum()


def critic_loss(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """L(w1) + L(w2), Eq. (12): per-critic mean squared error, summed over the critics.

    `prediction` is (critics, B), `target` is (B,) and carries no gradient.
    """
    return (prediction - target.detach()).pow(2).mean(-1).sum()


def actor_loss(min_q_pi: torch.Tensor, logp_pi: torch.Tensor, alpha: float) -> torch.Tensor:
    """-J(theta) = E[alpha log pi(a|s) - min Q(s, a)], a reparameterised from pi, Eq. (16)."""
    return (alpha * logp_pi - min_q_pi).mean()


def temperature_loss(log_alpha: torch.Tensor, logp_pi: torch.Tensor, target_entropy: float) -> torch.Tensor:
    """J(alpha) = E[-alpha (log pi(a|s) + H_target)] in log alpha, as SB3 and softlearning take it
    (Haarnoja et al. 2018b, Eq. 18); not one of the paper's equations: only the `-ref` presets use it."""
    return -(log_alpha * (logp_pi + target_entropy).detach()).mean()


@torch.no_grad()
def soft_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """w' <- tau w + (1 - tau) w', Algorithm 1 line 14."""
    t_params, s_params = list(target.parameters()), list(source.parameters())
    torch._foreach_lerp_(t_params, s_params, tau)

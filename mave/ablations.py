"""The three inputs of MAVE's critic loss that Appendix I's ablations replace, as named pieces.

`TargetPieces` holds the paper's choice of each: the model's next state s'_p = s + p_lambda(s, a_bar)
(Eq. 14), the model's reward r_mu(s, a_bar, s'_p) (Eq. 14), and the action a_bar ~ pi(.|s) at
which the current Q is taken (Eq. 12). An ablation swaps one piece for the buffer's own value;
ABLATIONS names each, and the config key `ablation` picks one. Adding an ablation is a piece
here, its entry in ABLATIONS and an algorithm in sweeps/algorithms.yaml (docs/USAGE.md
"Add a variant").
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable


def model_next_state(agent, batch, a_bar):
    """s'_p = s + p_lambda(s, a_bar), Eq. (14)."""
    return agent.predict_next_state(batch.s, a_bar)


def buffer_next_state(agent, batch, a_bar):
    """MAVE-P: the buffer's s' in place of s'_p."""
    return batch.s_next


def model_reward(agent, batch, a_bar, s_pred):
    """r_mu(s, a_bar, s'_p), Eq. (14)."""
    return agent.reward(batch.s, a_bar, s_pred)


def buffer_reward(agent, batch, a_bar, s_pred):
    """MAVE-R: the buffer's r in place of r_mu(s, a_bar, s'_p)."""
    return batch.r


def policy_action(batch, a_bar):
    """a_bar ~ pi(.|s) in k Q(s, a_bar), Eq. (12)."""
    return a_bar


def buffer_action(batch, a_bar):
    """MAVE-Q: the buffer's a in place of a_bar in the current Q."""
    return batch.a


@dataclass(frozen=True)
class TargetPieces:
    next_state: Callable = model_next_state
    reward: Callable = model_reward
    current_action: Callable = policy_action


PAPER = TargetPieces()
ABLATIONS = {
    "none": PAPER,
    "reward": replace(PAPER, reward=buffer_reward),
    "next_state": replace(PAPER, next_state=buffer_next_state),
    "action": replace(PAPER, current_action=buffer_action),
}

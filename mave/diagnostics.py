"""Measurements of a trained run read off its last checkpoint (agent and replay buffer).

`model_terminal_calls`: on the buffer's terminal transitions, how often the task's termination
rule calls the model's s'_p alive (DESIGN 6.6). Where it does, the model half of Eq. (12)-(14)
bootstraps through a fall and the fall's penalty vanishes from the target where it matters.

`std_forces`: which term of Eq. (16) pushes the clipped Normal's std up or down at the buffer's
states: the critic's (E[min Q] under a wider policy) or the entropy's (alpha E[-log pi]).
"""
from __future__ import annotations

from pathlib import Path

import torch

from . import runlog
from .agent import MAVE, ActorCritic
from .buffer import ReplayBuffer
from .config import Config
from .envs import dims, make_env
from .loop import read_checkpoint
from .nets import clipped_normal_expected_log_prob
from .terminals import alive_rule

SATURATED = 0.99  # |mean| past this: 1 - tanh^2 < 0.02
STD_COLUMNS = ["dim", "states", "mean_saturated", "std_mean", "std_median", "clipped_share", "q_push", "q_push_up_share", "entropy_push", "step"]
COLUMNS = ["terminal_transitions", "alive_at_buffer_action", "alive_at_a_bar",
           "live_transitions", "terminal_at_buffer_action", "terminal_at_a_bar", "step"]


@torch.no_grad()
def model_terminal_calls(agent: MAVE, buffer: ReplayBuffer) -> dict:
    """Fractions of the rule's calls on s'_p = s + p(s, a):
    - alive_at_buffer_action: the buffer's terminal rows whose s'_p, at the buffer's own action,
      the rule calls alive (the model missed a fall it was trained on);
    - alive_at_a_bar: the same rows at a_bar ~ pi(.|s), the action the target uses;
    - terminal_at_buffer_action, terminal_at_a_bar: the live rows whose s'_p the rule calls terminal,
      at each action (at a_bar a fall may be real: another action; at a it is the model's error).
    The task's rule is applied under `model_terminal=buffer` too, to say what it would have masked.
    """
    rule = alive_rule(agent.cfg.env)  # the task's rule, whichever mask the run's target used
    if rule is None:
        raise ValueError(f"{agent.cfg.env} has no termination rule here")
    n = buffer.size
    s, a, done = buffer.s[:n], buffer.a[:n], buffer.not_done[:n] == 0

    def alive(actions: torch.Tensor) -> torch.Tensor:
        return rule(agent.predict_next_state(s, actions))
    at_a, at_bar = alive(a), alive(agent.actor.sample(s)[0])
    terminal, live = int(done.sum()), int((~done).sum())
    return {"terminal_transitions": terminal, "live_transitions": live,
            "alive_at_buffer_action": float(at_a[done].float().mean()) if terminal else None,
            "alive_at_a_bar": float(at_bar[done].float().mean()) if terminal else None,
            "terminal_at_buffer_action": float((~at_a[~done]).float().mean()) if live else None,
            "terminal_at_a_bar": float((~at_bar[~done]).float().mean()) if live else None}


def std_forces(actor, critic, s: torch.Tensor, alpha: float, samples: int = 64) -> list[dict]:
    """The two forces on the clipped Normal's std in Eq. (16), at states `s`: with each std of
    each state scaled by its own e^c, the derivatives at c = 0 of
    - q_push: E[min_i Q_i(s, clip(mean + e^c std * z, -1, 1))] over `samples` draws of z
      (pathwise: the clip is continuous, so this is the derivative of the expectation);
    - entropy_push: alpha E[-log pi(a|s)], in closed form (the term the actor differentiates);
    positive widens the policy (the actor ascends both). One row per action dimension (`dim`), each
    a mean over states, with the share of states where the critic's term widens it, the share whose
    mean sits at a bound (|tanh| > 0.99: the mean's gradient is under 2% of its value at 0), the
    mean and median std and the share of draws clipped; then a row `all` for every std scaled at once (the pushes summed
    over dimensions). A mean std hides how the dimensions differ: a narrow one feels a strong
    entropy push, a wide one a weak pull. `critic(s, a)` returns (members, batch)."""
    if not getattr(actor, "clipped_log_prob", False):
        raise ValueError("std_forces needs the paper's clipped-Normal policy (policy=gaussian, clip, clip_logprob)")
    with torch.no_grad():
        mean, std = actor.distribution(s)
    n, act_dim = mean.shape
    c = torch.zeros(n, act_dim, requires_grad=True)  # one scale per state and dimension
    wide = std * c.exp()
    z = torch.randn(samples, n, act_dim)
    u = mean + wide * z
    q = critic(s.expand(samples, n, -1).reshape(samples * n, -1),
               u.clamp(-1.0, 1.0).reshape(samples * n, act_dim)).min(0).values
    (q_push,) = torch.autograd.grad(q.view(samples, n).mean(0).sum(), c)
    (entropy_push,) = torch.autograd.grad(-alpha * clipped_normal_expected_log_prob(mean, std * c.exp()).sum(), c)
    clipped = (u.abs() > 1).float().mean(0)
    saturated = (mean.abs() > SATURATED).float()
    rows = [{"dim": d, "states": n, "mean_saturated": float(saturated[:, d].mean()), "std_mean": float(std[:, d].mean()), "std_median": float(std[:, d].median()),
             "clipped_share": float(clipped[:, d].mean()),
             "q_push": float(q_push[:, d].mean()), "q_push_up_share": float((q_push[:, d] > 0).float().mean()),
             "entropy_push": float(entropy_push[:, d].mean())} for d in range(act_dim)]
    q_all = q_push.sum(1)
    rows.append({"dim": "all", "states": n, "mean_saturated": float(saturated.mean()), "std_mean": float(std.mean()), "std_median": float(std.median()),
                 "clipped_share": float(clipped.mean()),
                 "q_push": float(q_all.mean()), "q_push_up_share": float((q_all > 0).float().mean()),
                 "entropy_push": float(entropy_push.sum(1).mean())})
    return rows


def load_run(run_dir: Path, agent_cls=MAVE):
    """(config, agent, buffer, step) from a run's config.json and newest checkpoint."""
    run_dir = Path(run_dir)
    settings = runlog.read_config(run_dir)
    if settings is None:
        raise ValueError(f"{run_dir} has no config.json")
    cfg = Config(**settings)
    path = run_dir / "checkpoint" / "state.pt"
    if not path.exists():
        raise ValueError(f"{run_dir} has no checkpoint to read the agent and buffer from")
    state = read_checkpoint(path)
    env = make_env(cfg.env, **cfg.env_kwargs)
    obs_dim, act_dim = dims(env)
    env.close()
    agent = agent_cls(cfg, obs_dim, act_dim)
    agent.load_state_dict(state["agent"])
    buffer = ReplayBuffer(obs_dim, act_dim, min(cfg.buffer_size, cfg.total_steps))
    buffer.load_state_dict(state["buffer"])
    return cfg, agent, buffer, state["t"]


def write_rows(path: Path, columns: list[str], rows: list[dict]) -> None:
    lines = [",".join(columns)] + [",".join(runlog.format_cell(row[c]) for c in columns) for row in rows]
    runlog.atomic_write(path, "\n".join(lines) + "\n")


def measure_run(run_dir: Path) -> dict:
    """`model_terminal_calls` at a MAVE run's newest checkpoint, written to its model_terminals.csv."""
    settings = runlog.read_config(Path(run_dir)) or {}
    if settings.get("agent", "mave") != "mave":
        raise ValueError(f"{run_dir} is a {settings['agent']} run; the measurement needs MAVE's model")
    cfg, agent, buffer, step = load_run(run_dir)
    torch.manual_seed(cfg.seed)  # a_bar's draw
    row = {**model_terminal_calls(agent, buffer), "step": step}
    write_rows(Path(run_dir) / "model_terminals.csv", COLUMNS, [row])
    return row


def measure_std_forces(run_dir: Path, agent_cls: type[ActorCritic], states: int = 2000,
                       samples: int = 64) -> list[dict]:
    """`std_forces` at `states` of the buffer's rows (drawn with the run's seed) at the run's newest
    checkpoint, written to its std_forces.csv."""
    cfg, agent, buffer, step = load_run(run_dir, agent_cls)
    gen = torch.Generator().manual_seed(cfg.seed)
    picked = torch.randperm(buffer.size, generator=gen)[:states]
    torch.manual_seed(cfg.seed)  # the draws of z
    rows = [{**row, "step": step} for row in std_forces(agent.actor, agent.critic, buffer.s[picked],
                                                        agent.entropy_weight(), samples)]
    write_rows(Path(run_dir) / "std_forces.csv", STD_COLUMNS, rows)
    return rows

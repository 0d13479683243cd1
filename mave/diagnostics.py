"""Measurements of a trained run read off its last checkpoint (agent and replay buffer).

`model_terminal_calls`: on the buffer's terminal transitions, how often the task's termination
rule calls the model's s'_p alive (docs/REPRODUCTION.md 6). Where it does, the model half of Eq. (12)-(14)
bootstraps through a fall and the fall's penalty vanishes from the target where it matters.

`measure_std_forces`: mave.std_forces at a checkpoint's buffer states.
"""
from __future__ import annotations

from pathlib import Path

import torch

from . import runlog
from .agent import MAVE, ActorCritic
from .buffer import ReplayBuffer
from .config import Config
from .envs import dims_of
from .loop import read_checkpoint
from .std_forces import at_buffer_states, record
from .terminals import alive_rule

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


def load_run(run_dir: Path, agent_cls=MAVE):
    """(config, agent, buffer, step) from a run's config.json and newest checkpoint."""
    run_dir = Path(run_dir)
    settings = runlog.read_config(run_dir)
    if settings is None:
        raise ValueError(f"{run_dir} has no config.json")
    cfg = Config(**settings)
    if cfg.device == "cuda" and not torch.cuda.is_available():  # a GPU run, read where there is none
        cfg = cfg.replace(device="cpu")
    path = run_dir / "checkpoint" / "state.pt"
    if not path.exists():
        raise ValueError(f"{run_dir} has no checkpoint to read the agent and buffer from")
    state = read_checkpoint(path, map_location=cfg.device)
    obs_dim, act_dim = dims_of(cfg)
    agent = agent_cls(cfg, obs_dim, act_dim)
    agent.load_state_dict(state["agent"])
    buffer = ReplayBuffer(obs_dim, act_dim, min(cfg.buffer_size, cfg.total_steps), device=cfg.device)
    buffer.load_state_dict(state["buffer"])
    return cfg, agent, buffer, state["t"]


def measure_run(run_dir: Path) -> dict:
    """`model_terminal_calls` at a MAVE run's newest checkpoint, written to its model_terminals.csv."""
    settings = runlog.read_config(Path(run_dir)) or {}
    if settings.get("agent", "mave") != "mave":
        raise ValueError(f"{run_dir} is a {settings['agent']} run; the measurement needs MAVE's model")
    cfg, agent, buffer, step = load_run(run_dir)
    torch.manual_seed(cfg.seed)  # a_bar's draw
    row = {**model_terminal_calls(agent, buffer), "step": step}
    runlog.write_table(Path(run_dir) / "model_terminals.csv", COLUMNS, [row])
    return row


def measure_std_forces(run_dir: Path, agent_cls: type[ActorCritic]) -> list[dict]:
    """`std_forces` at the run's newest checkpoint, into its std_forces.csv (replacing that step's rows)."""
    cfg, agent, buffer, step = load_run(run_dir, agent_cls)
    rows = at_buffer_states(agent, buffer, cfg.seed, step)
    record(Path(run_dir) / "std_forces.csv", rows)
    return rows

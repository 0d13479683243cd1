"""The termination rules for imagined states, on hand-made observations of each paper task."""
import pytest
import torch

from baselines.mbpo_model_env import not_terminated
from mave.envs import make_env
from mave.terminals import alive_rule


def obs(dim, **at):
    s = torch.zeros(dim)
    for i, v in at.items():
        s[int(i[1:])] = v
    return s


# (task, observation size, rows: ({index: value}, alive)); obs[0] is z, obs[1] the angle where there is one
CASES = {
    "Hopper-v5": (11, [({"i0": 1.25}, True), ({"i0": 0.7}, False), ({"i0": 1.25, "i1": 0.25}, False),
                       ({"i0": 1.25, "i1": -0.19}, True), ({"i0": 1.25, "i3": 150.0}, False)]),
    "Walker2d-v5": (17, [({"i0": 1.25}, True), ({"i0": 0.8}, False), ({"i0": 2.0}, False),
                         ({"i0": 1.25, "i1": 1.1}, False), ({"i0": 1.25, "i1": -0.9}, True)]),
    "Ant-v5": (105, [({"i0": 0.55}, True), ({"i0": 0.2}, True), ({"i0": 0.19}, False),
                     ({"i0": 1.01}, False), ({"i0": 0.55, "i40": float("nan")}, False)]),
    "Humanoid-v5": (348, [({"i0": 1.4}, True), ({"i0": 1.0}, False), ({"i0": 2.0}, False),
                          ({"i0": 1.99}, True)]),
    "HalfCheetah-v5": (17, [({"i0": -50.0}, True), ({"i0": 0.0, "i1": 3.0}, True)]),
}


@pytest.mark.parametrize("env_id", list(CASES))
def test_rule_masks_exactly_the_terminal_rows(env_id):
    dim, rows = CASES[env_id]
    env = make_env(env_id)
    assert env.observation_space.shape == (dim,)  # the rule reads v5's default observation
    env.close()
    s = torch.stack([obs(dim, **at) for at, _ in rows])
    assert alive_rule(env_id)(s).tolist() == [alive for _, alive in rows]


def test_tasks_without_a_rule_use_the_buffer_flag_and_mbpo_guards_nonfinite():
    assert alive_rule("Pendulum-v1") is None
    s = torch.tensor([[0.0, 1.0, 2.0], [float("inf"), 0.0, 0.0]])
    assert not_terminated("Pendulum-v1", s).tolist() == [True, False]
    hopper = torch.stack([obs(11, i0=1.25), obs(11, i0=0.5)])
    assert not_terminated("Hopper-v5", hopper).tolist() == [True, False]


def test_rule_agrees_with_the_environment_on_real_transitions():
    """Random-action Hopper episodes: the rule on each real next state says what the env said."""
    env = make_env("Hopper-v5")
    rule = alive_rule("Hopper-v5")
    gen = torch.Generator().manual_seed(0)
    seen = {True: 0, False: 0}
    for ep in range(5):
        env.reset(seed=ep)
        while True:
            a = (torch.rand(3, generator=gen) * 2 - 1).numpy()
            nxt, _, term, trunc, _ = env.step(a)
            alive = bool(rule(torch.as_tensor(nxt, dtype=torch.float32)[None])[0])
            assert alive == (not term)
            seen[alive] += 1
            if term or trunc:
                break
    env.close()
    assert seen[False] == 5 and seen[True] > 20


def test_model_terminal_calls_count_the_falls_the_rule_calls_alive():
    """A transition model that predicts s'_p = s: of the buffer's terminal rows, those whose s has
    z > 0.7 (and a small angle) are called alive; live rows with z <= 0.7 are called terminal."""
    import torch

    from mave.agent import MAVE
    from mave.buffer import ReplayBuffer
    from mave.config import Config
    from mave.diagnostics import model_terminal_calls

    torch.manual_seed(0)
    agent = MAVE(Config(hidden=16, env="Hopper-v5"), 11, 3)
    with torch.no_grad():
        for p in agent.transition.parameters():
            p.zero_()
    buf = ReplayBuffer(11, 3, 16)
    heights = [0.5, 0.6, 1.2, 1.3, 1.25, 0.65, 1.1, 1.0]  # the first four rows fell
    for i, z in enumerate(heights):
        s = [z] + [0.0] * 10
        buf.add(s, [0.0] * 3, 0.0, s, terminated=i < 4)
    out = model_terminal_calls(agent, buf)
    assert out["terminal_transitions"] == 4 and out["live_transitions"] == 4
    assert out["alive_at_buffer_action"] == 0.5  # z 1.2 and 1.3: falls the model's s'_p misses
    assert out["alive_at_a_bar"] == 0.5  # s'_p = s whatever the action
    assert out["terminal_at_buffer_action"] == out["terminal_at_a_bar"] == 0.25  # z 0.65

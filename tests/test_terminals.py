"""The termination rules for imagined states, on hand-made observations of each paper task."""
import pytest
import torch

from baselines.mbpo import not_terminated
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


def clipped_policy(stds):
    """The paper's policy on 3 inputs and 2 actions with its std set to `stds` (one per action) everywhere."""
    import math

    import torch

    from mave.nets import GaussianPolicy
    torch.manual_seed(0)
    pi = GaussianPolicy(3, 2, 16, clip=True)
    with torch.no_grad():
        last = pi.net.layers[-1]
        last.weight[1].zero_()
        last.bias[1].copy_(torch.tensor([math.log(math.expm1(sd)) for sd in stds]))  # softplus^-1
    return pi


def expected_q(pi, q, s, scale, z):
    import torch
    with torch.no_grad():
        mean, std = pi.distribution(s)
        return float(q(None, (mean + std * scale * z).clamp(-1, 1)).min(0).values.mean())


def test_std_forces_match_finite_differences_of_the_expectations():
    """A critic rising toward the bounds (sum a^2) widens the policy, one falling from them narrows
    it; the entropy term widens a narrow clipped Normal and narrows a wide one. Each push, per
    action and for both at once, is checked against a central difference of the same expectation
    (the same draws z for the critic's)."""
    import math

    import pytest
    import torch

    from mave.diagnostics import std_forces
    from mave.nets import clipped_normal_expected_log_prob
    s = torch.randn(50, 3)
    bowl = lambda _, a: torch.stack([a.pow(2).sum(-1), a.pow(2).sum(-1) + 1.0])  # noqa: E731
    cap = lambda _, a: -bowl(_, a)  # noqa: E731
    h = 1e-3
    for stds, q, q_sign, e_signs in (((0.5, 0.3), bowl, 1, (1, 1)), ((0.1, 0.2), cap, -1, (1, 1)),
                                     ((0.2, 5.0), bowl, 1, (1, -1))):
        pi = clipped_policy(stds)
        torch.manual_seed(1)
        rows = std_forces(pi, lambda s_, a: q(s_, a), s, alpha=0.1, samples=32)
        torch.manual_seed(1)
        z = torch.randn(32, 50, 2)
        with torch.no_grad():
            mean, sd = pi.distribution(s)
        for d, row in zip((0, 1, "all"), rows):
            assert row["dim"] == d and row["states"] == 50
            up = torch.ones(2) if d == "all" else torch.eye(2)[d]  # which stds the scale moves
            fd = (expected_q(pi, q, s, torch.exp(h * up), z) - expected_q(pi, q, s, torch.exp(-h * up), z)) / (2 * h)
            assert row["q_push"] == pytest.approx(fd, rel=1e-2, abs=1e-5) and math.copysign(1, row["q_push"]) == q_sign
            ent = lambda c: float(-0.1 * clipped_normal_expected_log_prob(mean, sd * torch.exp(c * up)).mean())  # noqa: E731
            assert row["entropy_push"] == pytest.approx((ent(h) - ent(-h)) / (2 * h), rel=1e-3)
            # per state the push is a 32-draw estimate, so a few states may read the other way
            assert row["q_push_up_share"] >= 0.9 if q_sign > 0 else row["q_push_up_share"] <= 0.1
        assert [math.copysign(1, r["entropy_push"]) for r in rows[:2]] == list(e_signs)
        assert [r["std_mean"] for r in rows[:2]] == pytest.approx(stds, rel=1e-2)
        assert [r["std_median"] for r in rows[:2]] == pytest.approx(stds, rel=1e-2)
        assert all(r["mean_saturated"] == float((mean.abs() > 0.99).float().mean()) for r in rows[2:])
    assert rows[1]["clipped_share"] > 0.8 > rows[0]["clipped_share"]  # std 5: most draws past the bounds


def test_std_forces_count_means_at_a_bound():
    import torch

    from mave.diagnostics import std_forces
    pi = clipped_policy((0.3, 0.3))
    with torch.no_grad():  # the means: tanh of the bias alone, 0 first, then tanh(5) on action 0
        pi.net.layers[-1].weight[0].zero_()
        pi.net.layers[-1].bias[0].copy_(torch.tensor([0.0, 0.0]))
    s = torch.randn(40, 3)
    flat = lambda _, a: torch.stack([0.0 * a.sum(-1)] * 2)  # noqa: E731
    assert [r["mean_saturated"] for r in std_forces(pi, flat, s, 0.1)] == [0.0, 0.0, 0.0]
    with torch.no_grad():
        pi.net.layers[-1].bias[0, 0, 0] = 5.0
    rows = std_forces(pi, flat, s, 0.1)
    assert [r["mean_saturated"] for r in rows] == [1.0, 0.0, 0.5] and rows[0]["clipped_share"] > 0.4


def test_std_forces_refuse_a_squashed_policy():
    import pytest
    import torch

    from mave.diagnostics import std_forces
    from mave.nets import GaussianPolicy
    with pytest.raises(ValueError, match="clipped-Normal"):
        std_forces(GaussianPolicy(3, 2, 16, squashed=True), None, torch.randn(4, 3), 0.1)

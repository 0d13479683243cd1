import numpy as np
import pytest
import torch

from mave.clipped_normal import clipped_normal_log_prob
from mave.nets import BatchedLinear, BatchedMLP, TwinCritic
from mave.policies import ClippedNormalPolicy, SquashedGaussianPolicy


def test_batched_linear_matches_independent_layers():
    torch.manual_seed(0)
    layer = BatchedLinear(3, 4, 5)
    x = torch.randn(7, 4)
    out = layer(x)
    for e in range(3):
        ref = x @ layer.weight[e] + layer.bias[e, 0]
        assert torch.allclose(out[e], ref, atol=1e-6)
    per_member = torch.randn(3, 7, 4)
    out = layer(per_member)
    assert torch.allclose(out[1], per_member[1] @ layer.weight[1] + layer.bias[1, 0], atol=1e-6)


def test_frozen_forward_gives_no_weight_gradients():
    mlp = BatchedMLP(2, 3, 1, 8)
    x = torch.randn(5, 3, requires_grad=True)
    mlp(x, frozen=True).sum().backward()
    assert x.grad is not None
    assert all(p.grad is None for p in mlp.parameters())


@pytest.mark.parametrize("obs,act", [(11, 3), (348, 17)])  # Hopper-v5's and Humanoid-v5's sizes
def test_frozen_critic_gives_the_full_input_gradient_at_the_action(obs, act):
    torch.manual_seed(0)
    critic = TwinCritic(obs, act, 64)
    s, a = torch.randn(32, obs), torch.randn(32, act, requires_grad=True)
    q = critic(s, a, frozen=True)
    x = torch.cat([s, a.detach()], -1).requires_grad_(True)
    q_full = critic.net(x, frozen=True).squeeze(-1)  # the whole input's gradient, then a's columns
    assert torch.equal(q, q_full) and torch.equal(q, critic(s, a.detach()))
    (grad_a,) = torch.autograd.grad(q.min(0).values.sum(), a)
    (grad_x,) = torch.autograd.grad(q_full.min(0).values.sum(), x)
    # the same sums in another order (a sliced weight's kernel): equal to float32 rounding, which
    # differs bitwise by CPU (AVX2 against AVX-512); a wrong column or member is off by about 0.09
    assert grad_a.abs().max() > 1e-3
    torch.testing.assert_close(grad_a, grad_x[:, obs:], rtol=1e-5, atol=1e-7)
    q = critic(s, a, frozen=True)
    q.sum().backward()
    assert all(p.grad is None for p in critic.parameters())


def test_twin_critic_members_differ():
    torch.manual_seed(0)
    q = TwinCritic(3, 2, 16)(torch.randn(4, 3), torch.randn(4, 2))
    assert q.shape == (2, 4) and not torch.allclose(q[0], q[1])


@pytest.mark.parametrize("squashed", [False, True])
def test_policy_logprob_is_its_distributions(squashed):
    """Unclipped Normal: the Normal's log-prob, tanh mean, softplus std; squashed: with the tanh
    correction, actions and mode inside (-1, 1)."""
    torch.manual_seed(0)
    pi = SquashedGaussianPolicy(3, 2, 16) if squashed else ClippedNormalPolicy(3, 2, 16, clip=False)
    s = torch.randn(6, 3)
    a, logp = pi.sample(s)
    mean, std = pi.distribution(s)
    normal = torch.distributions.Normal(mean, std)
    if squashed:
        dist = torch.distributions.TransformedDistribution(normal, [torch.distributions.TanhTransform()])
        assert torch.allclose(logp, dist.log_prob(a.clamp(-1 + 1e-6, 1 - 1e-6)).sum(-1), atol=1e-3)
        assert (a.abs() < 1).all() and (pi.mode(s).abs() <= 1).all()
    else:
        assert torch.allclose(logp, normal.log_prob(a).sum(-1), atol=1e-5)
        assert (mean.abs() <= 1).all() and (std > 0).all()


def test_clipped_gaussian_policy_keeps_actions_in_bounds():
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 16, clip=True)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(5.0)  # std ~ 5: most samples fall outside [-1, 1]
    a, logp = pi.sample(torch.randn(100, 3))
    assert a.abs().max() <= 1.0 and torch.isfinite(logp).all()




def std_net_grads(pi, s):
    """Gradients of the std net's parameters from SAC's actor loss terms (entropy, an action term)."""
    a, logp = pi.sample(s)
    (0.1 * logp - a.sum(-1)).mean().backward()
    return [p.grad for p in pi.net.parameters()]


def std_grad_norm(pi):
    # the std net is member 1 of the batched MLP: its slice of every layer's weight
    return sum(layer.weight.grad[1].abs().sum() + layer.bias.grad[1].abs().sum() for layer in pi.net.layers)


@pytest.mark.parametrize("bound", ["clip_logprob", "sigmoid"])
@pytest.mark.parametrize("bias", [0.0, 3.0, 8.0])  # std about 0.7, 3 and 8: at, above and far above the old cap
def test_std_net_gets_a_gradient_at_every_std(bound, bias):
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 16, std_bound=bound)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(bias)
    std_net_grads(pi, torch.randn(64, 3))
    assert std_grad_norm(pi) > 0


def test_the_old_clamp_freezes_the_std_net_above_its_cap():
    """The defect this reading replaces; kept reachable by key (std_bound=clamp)."""
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 16, std_bound="clamp", max_std=1.0)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(3.0)
    std_net_grads(pi, torch.randn(64, 3))
    assert std_grad_norm(pi) == 0


def test_clipped_log_prob_is_the_tail_mass_at_the_bounds_and_the_density_inside():
    mean, std = torch.tensor([[0.2, -0.5, 0.0]]), torch.tensor([[0.5, 1.0, 2.0]])
    u = torch.tensor([[1.3, -0.2, -1.0]])  # above the upper bound, inside, exactly at the lower
    noise = (u - mean) / std
    normal = torch.distributions.Normal(mean, std)
    by_hand = (torch.log(1 - normal.cdf(torch.tensor(1.0)))[0, 0] + normal.log_prob(u)[0, 1]
               + torch.log(normal.cdf(torch.tensor(-1.0)))[0, 2])
    assert torch.allclose(clipped_normal_log_prob(u, noise, mean, std), by_hand, atol=1e-5)


def test_clipped_log_prob_policy_samples_and_numpy_agree():
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 16)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(1.0)  # std ~ 1.3: many samples land on the bounds
    s = np.random.default_rng(0).standard_normal((200, 3)).astype(np.float32)
    a, logp = pi.numpy_sampler(np.random.default_rng(1))(s)
    assert np.abs(a).max() <= 1.0 and (np.abs(a) == 1.0).mean() > 0.1
    mean, std = (x.detach().numpy() for x in pi.distribution(torch.as_tensor(s)))
    noise = np.random.default_rng(1).standard_normal(mean.shape, dtype=np.float32)
    u = mean + std * noise
    ref = clipped_normal_log_prob(*(torch.as_tensor(x) for x in (u, noise, mean, std))).numpy()
    np.testing.assert_allclose(logp, ref, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("bound", ["clip_logprob", "sigmoid"])
def test_actor_trained_on_a_fixed_batch_moves_its_std(bound):
    """SAC's actor loss against a fixed critic-like objective: the std leaves its start, even when
    it starts above the old cap (where the clamp froze it)."""
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 32, std_bound=bound)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(3.0)
    s = torch.randn(256, 3)
    start = pi.distribution(s)[1].mean().item()
    opt = torch.optim.Adam(pi.parameters(), lr=3e-4)
    for _ in range(300):
        a, logp = pi.sample(s)
        loss = (0.1 * logp + (a - 0.3).pow(2).sum(-1)).mean()  # Q = -(a - 0.3)^2: a narrow optimum
        opt.zero_grad()
        loss.backward()
        opt.step()
    end = pi.distribution(s)[1].mean().item()
    assert abs(end - start) > 0.05 * start, (start, end)


def test_after_first_leaves_its_callers_tensor_alone():
    mlp = BatchedMLP(2, 3, 1, 8)
    h = torch.randn(2, 5, 8)
    before = h.clone()
    out = mlp.after_first(h)
    assert torch.equal(h, before) and (before < 0).any()
    assert torch.equal(out, mlp.after_first(before))


def test_frozen_critic_refuses_a_state_gradient():
    critic = TwinCritic(3, 2, 8)
    s, a = torch.randn(4, 3, requires_grad=True), torch.randn(4, 2, requires_grad=True)
    with pytest.raises(RuntimeError, match="gradient at the action only"):
        critic(s, a, frozen=True).sum().backward()
    critic(s.detach(), a, frozen=True).sum().backward()
    assert a.grad is not None

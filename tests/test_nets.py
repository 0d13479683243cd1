import math

import torch

from mave.nets import BatchedLinear, BatchedMLP, GaussianPolicy, TwinCritic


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


def test_twin_critic_members_differ():
    torch.manual_seed(0)
    q = TwinCritic(3, 2, 16)(torch.randn(4, 3), torch.randn(4, 2))
    assert q.shape == (2, 4) and not torch.allclose(q[0], q[1])


def test_gaussian_policy_logprob_is_the_normals():
    torch.manual_seed(0)
    pi = GaussianPolicy(3, 2, 16, clip=False)
    s = torch.randn(6, 3)
    a, logp = pi.sample(s)
    mean, std = pi.distribution(s)
    assert torch.allclose(logp, torch.distributions.Normal(mean, std).log_prob(a).sum(-1), atol=1e-5)
    assert (mean.abs() <= 1).all() and (std > 0).all()  # tanh mean, softplus std


def test_clipped_gaussian_policy_keeps_actions_in_bounds():
    torch.manual_seed(0)
    pi = GaussianPolicy(3, 2, 16, clip=True)
    with torch.no_grad():
        pi.net.layers[-1].bias[1].fill_(5.0)  # std ~ 5: most samples fall outside [-1, 1]
    a, logp = pi.sample(torch.randn(100, 3))
    assert a.abs().max() <= 1.0 and torch.isfinite(logp).all()


def test_squashed_policy_logprob_has_tanh_correction():
    torch.manual_seed(0)
    pi = GaussianPolicy(3, 2, 16, squashed=True)
    s = torch.randn(6, 3)
    a, logp = pi.sample(s)
    mean, std = pi.distribution(s)
    dist = torch.distributions.TransformedDistribution(
        torch.distributions.Normal(mean, std), [torch.distributions.TanhTransform()])
    assert torch.allclose(logp, dist.log_prob(a.clamp(-1 + 1e-6, 1 - 1e-6)).sum(-1), atol=1e-3)
    assert (a.abs() < 1).all()
    assert math.isclose(pi.mode(s).abs().max().item() <= 1.0, True)

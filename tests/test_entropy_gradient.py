"""The clipped Normal's entropy term (docs/REPRODUCTION.md 8): the gradient the actor follows is the gradient
of E[log pi(.|s)], checked against central finite differences of a quadrature of it."""
import math

import numpy as np
import pytest
import torch

from baselines.sac import SAC
from mave.buffer import Batch
from mave.config import Config
from mave.clipped_normal import clipped_normal_expected_log_prob
from mave.numpy_policy import numpy_std_of
from mave.policies import ClippedNormalPolicy


def normal_cdf(x: float) -> float:
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


def expected_log_prob_by_quadrature(mean: float, std: float, nodes: int = 400) -> float:
    """E[log pi] of clip(u, -1, 1), u ~ N(mean, std^2), in float64 from its definition: the density
    times its log over (-1, 1) by Gauss-Legendre, plus P log P for each bound's atom."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    density = np.exp(-0.5 * ((x - mean) / std) ** 2) / (std * math.sqrt(2 * math.pi))
    inside = float(np.sum(w * density * np.log(density)))
    atoms = [normal_cdf((-1.0 - mean) / std), normal_cdf((mean - 1.0) / std)]
    return inside + sum(p * math.log(p) for p in atoms if p > 0)


def finite_difference(f, x: float, h: float = 1e-5) -> float:
    return (f(x + h) - f(x - h)) / (2 * h)


def test_closed_form_is_the_quadrature():
    for mean in (0.0, 0.5, 0.9, -0.9):
        for std in (0.1, 0.7, 3.0, 10.0):
            got = clipped_normal_expected_log_prob(torch.tensor([mean], dtype=torch.float64),
                                                   torch.tensor([std], dtype=torch.float64)).item()
            assert math.isclose(got, expected_log_prob_by_quadrature(mean, std), rel_tol=1e-9, abs_tol=1e-12)


@pytest.mark.parametrize("mean", [0.0, 0.5, 0.9, -0.9])
@pytest.mark.parametrize("std", [0.1, 0.3, 0.7, 1.5, 3.0, 10.0])
def test_the_actors_entropy_gradient_is_that_of_the_expectation(mean, std):
    """Through the policy's own objective path (`objective_sample`), averaged over many states so a
    sampled estimator's noise is small: the gradient in mean and std matches the finite difference
    of E[log pi] to 1e-3. The pathwise gradient of the sampled clipped log-prob (the old estimator)
    misses the moving jump at the bounds and fails here (e.g. dE/dstd -0.62 against -1.20 at 0, 0.7)."""
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(1, 1, 4)
    m = torch.tensor(mean, dtype=torch.float64, requires_grad=True)
    sd = torch.tensor(std, dtype=torch.float64, requires_grad=True)
    n = 8192
    pi.distribution = lambda s: (m.expand(n, 1), sd.expand(n, 1))
    _, logp = pi.objective_sample(torch.zeros(n, 1))
    logp.mean().backward()
    want_mean = finite_difference(lambda x: expected_log_prob_by_quadrature(x, std), mean)
    want_std = finite_difference(lambda x: expected_log_prob_by_quadrature(mean, x), std)
    for got, want in ((m.grad.item(), want_mean), (sd.grad.item(), want_std)):
        assert math.isclose(got, want, rel_tol=1e-3, abs_tol=1e-6), (got, want)


def flat_critic_sac(start_std: float) -> SAC:
    """SAC with the paper's policy whose critic is flat (Q = 0 everywhere), the std net's output
    bias set so the std starts at `start_std`."""
    torch.manual_seed(0)
    sac = SAC(Config(hidden=32, lr_actor=1e-3), 3, 2)
    with torch.no_grad():
        last = sac.critic.net.layers[-1]
        last.weight.zero_()
        last.bias.zero_()
        sac.actor.net.layers[-1].weight[1].zero_()
        sac.actor.net.layers[-1].bias[1].fill_(math.log(math.expm1(start_std)))  # softplus^-1
    return sac


@pytest.mark.parametrize("start_std", [0.3, 5.0])
def test_an_actor_on_a_flat_critic_settles_near_the_entropy_maximum(start_std):
    """With nothing to gain from Q, Eq. (16) maximises the clipped Normal's entropy, whose maximum
    (at mean 0) lies at std ~1.5. From below and from above the std ends in [1, 2.5]; the old
    estimator pushed it up without end (dE[log pi]/dstd < 0 at every std)."""
    sac = flat_critic_sac(start_std)
    s = torch.randn(256, 3)
    batch = Batch(s, torch.zeros(256, 2), torch.zeros(256), s, torch.ones(256))
    start = sac.actor.distribution(s)[1].mean().item()
    assert math.isclose(start, start_std, rel_tol=0.05)
    for _ in range(1500):
        sac.descend("actor_opt", sac.policy_loss, batch)
    end = sac.actor.distribution(s)[1].mean().item()
    assert 1.0 <= end <= 2.5, (start, end)


def test_softplus_as_variance_takes_the_square_root():
    """Appendix F's word read literally (softplus_forms=variance): std = sqrt(softplus(x))."""
    pi = ClippedNormalPolicy(3, 2, 8, softplus_forms="variance")
    x = torch.tensor([-2.0, 0.0, 3.0])
    want = torch.sqrt(torch.nn.functional.softplus(x) + pi.min_std ** 2)
    assert torch.allclose(pi.std_of(x), want)
    np.testing.assert_allclose(numpy_std_of(pi, x.numpy()), want.numpy(), rtol=1e-6)
    assert not torch.allclose(ClippedNormalPolicy(3, 2, 8).std_of(x), want)

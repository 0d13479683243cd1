"""Each baseline's distinctive part on tiny tensors."""
import torch

from baselines.brac import BRAC, gaussian_kl
from baselines.sac import SAC
from baselines.td3 import TD3, smoothed_target_action
from mave.buffer import Batch
from mave.config import Config

OBS, ACT = 3, 2


def batch(n=16):
    g = torch.Generator().manual_seed(1)
    return Batch(torch.randn(n, OBS, generator=g), torch.rand(n, ACT, generator=g) * 2 - 1,
                 torch.randn(n, generator=g), torch.randn(n, OBS, generator=g), torch.ones(n))


def test_gaussian_kl_against_a_monte_carlo_estimate():
    torch.manual_seed(0)
    mp, sp = torch.tensor([[0.3, -0.2]]), torch.tensor([[0.5, 1.2]])
    mq, sq = torch.tensor([[0.0, 0.4]]), torch.tensor([[0.8, 0.9]])
    p, q = torch.distributions.Normal(mp, sp), torch.distributions.Normal(mq, sq)
    x = p.sample((400_000,))
    estimate = (p.log_prob(x) - q.log_prob(x)).sum(-1).mean()
    assert torch.allclose(gaussian_kl(mp, sp, mq, sq), estimate, atol=5e-3)
    assert gaussian_kl(mp, sp, mp, sp).abs().item() < 1e-7


def test_brac_actor_loss_is_sac_plus_the_kl_term():
    torch.manual_seed(0)
    brac = BRAC(Config(hidden=16, alpha_d=0.1), OBS, ACT)
    sac = SAC(Config(hidden=16), OBS, ACT)
    sac.actor.load_state_dict(brac.actor.state_dict())
    sac.critic.load_state_dict(brac.critic.state_dict())
    with torch.no_grad():  # move the actor away from its lagged copy
        for p in brac.actor.parameters():
            p.add_(0.1)
    sac.actor.load_state_dict(brac.actor.state_dict())
    b = batch()
    torch.manual_seed(5)
    loss_brac = brac.policy_loss(b)
    torch.manual_seed(5)
    loss_sac = sac.policy_loss(b)
    kl = brac.kl_to_old(b.s).mean()
    assert kl.item() > 1e-3
    assert torch.allclose(loss_brac - loss_sac, 0.1 * kl, atol=1e-6)


def test_brac_old_policy_lags_the_actor():
    torch.manual_seed(0)
    brac = BRAC(Config(hidden=16, brac_old_tau=0.5), OBS, ACT)
    with torch.no_grad():
        for p in brac.actor.parameters():
            p.add_(1.0)
    before = [p.clone() for p in brac.actor_old.parameters()]
    brac.update_targets()
    for p0, p_old, p in zip(before, brac.actor_old.parameters(), brac.actor.parameters()):
        assert torch.allclose(p_old, 0.5 * p0 + 0.5 * p)


def test_brac_value_variant_penalises_the_target():
    torch.manual_seed(0)
    brac = BRAC(Config(hidden=16, brac_variant="value", alpha_d=0.1), OBS, ACT)
    with torch.no_grad():
        for p in brac.actor.parameters():
            p.add_(0.1)
    b = batch()
    torch.manual_seed(3)
    _, y_value = brac.critic_terms(b, 0.0)
    torch.manual_seed(3)
    _, y_sac = SAC.critic_terms(brac, b, 0.0)
    penalty = brac.cfg.gamma * brac.cfg.alpha_d * brac.kl_to_old(b.s_next)
    assert torch.allclose(y_sac - y_value, penalty, atol=1e-5)


def test_td3_target_smoothing_is_clipped():
    torch.manual_seed(0)
    a = torch.zeros(10_000, 2)
    smoothed = smoothed_target_action(a, noise_std=5.0, noise_clip=0.5)
    assert smoothed.abs().max() <= 0.5 and smoothed.std() > 0.3
    edge = smoothed_target_action(torch.ones(1000, 2), 0.2, 0.5)
    assert edge.max() <= 1.0


def test_td3_delays_the_actor_and_the_targets():
    torch.manual_seed(0)
    td3 = TD3(Config(hidden=16, policy_delay=2), OBS, ACT)
    b = batch()
    snapshots = []
    for _ in range(4):
        actor = [p.clone() for p in td3.actor.parameters()]
        target = [p.clone() for p in td3.critic_target.parameters()]
        out = td3.update(b, 0.0)
        moved = lambda old, new: any(not torch.equal(x, y) for x, y in zip(old, new))  # noqa: E731
        snapshots.append(("actor_loss" in out, moved(actor, td3.actor.parameters()),
                          moved(target, td3.critic_target.parameters())))
    assert snapshots == [(True, True, True), (False, False, False)] * 2
    a, logp = td3.actor.sample(b.s)
    assert torch.equal(a, td3.actor.mode(b.s)) and torch.all(logp == 0) and a.abs().max() <= 1

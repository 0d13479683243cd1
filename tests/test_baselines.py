"""Each baseline's distinctive part on tiny tensors."""
import math

import numpy as np
import pytest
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


@pytest.mark.parametrize("variant", ["policy", "value"])
def test_brac_actor_loss_is_sac_plus_the_kl_term(variant):
    """In both variants: BRAC-v as published keeps the policy penalty beside its value penalty."""
    torch.manual_seed(0)
    brac = BRAC(Config(hidden=16, alpha_d=0.1, brac_variant=variant), OBS, ACT)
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


def td3_ref(**changes):
    return TD3(Config(hidden=16, tau_actor=0.005, policy_delay=1, **changes), OBS, ACT)


def test_td3_ref_target_actor_lags_by_tau():
    torch.manual_seed(0)
    td3 = td3_ref()
    assert td3.actor_target is not td3.actor
    before = [p.clone() for p in td3.actor_target.parameters()]
    assert all(torch.equal(x, y) for x, y in zip(before, td3.actor.parameters()))
    td3.update(batch(), 0.0)
    moved = False
    for old, target, actor in zip(before, td3.actor_target.parameters(), td3.actor.parameters()):
        assert torch.allclose(target - old, 0.005 * (actor - old), atol=1e-8)
        moved |= not torch.equal(target, old)
    assert moved and "actor_target" in td3.state_dict()


def test_td3_ref_target_uses_the_lagged_actor():
    torch.manual_seed(0)
    td3 = td3_ref(target_noise=0.0)
    with torch.no_grad():
        for p in td3.actor.parameters():
            p.add_(0.5)
    b = batch()
    _, y = td3.critic_terms(b, 0.0)
    a_lagged = td3.actor_target.mode(b.s_next)
    expected = b.r + 0.99 * b.not_done * td3.critic_target(b.s_next, a_lagged).min(0).values
    assert torch.allclose(y, expected, atol=1e-6)
    assert not torch.allclose(a_lagged, td3.actor.mode(b.s_next))


def sac_ref(**changes):
    cfg = Config(hidden=16, policy="squashed", alpha_tuning="auto", alpha_init=1.0, **changes)
    return SAC(cfg, OBS, ACT)


@pytest.mark.parametrize("target,direction", [("auto", -1), ("10", 1)])
def test_sac_ref_alpha_moves_toward_the_target_entropy(target, direction):
    """A fresh squashed policy's entropy is above -|A| (alpha falls) and below 10 (alpha rises)."""
    torch.manual_seed(0)
    sac = sac_ref(target_entropy=target)
    b = batch(256)
    entropy = -sac.actor.sample(b.s)[1].mean().item()
    assert (entropy > sac.target_entropy) == (direction < 0)
    alphas = [float(sac.alpha)]
    for _ in range(20):
        sac.descend("temperature_opt", sac.temperature_objective, b)  # one step on alpha alone
        alphas.append(float(sac.alpha))
    steps = np.diff(alphas)
    assert np.all(np.sign(steps) == direction), alphas
    assert abs(alphas[-1] - alphas[0]) > 20 * 3e-4 * 0.5  # Adam: about lr per step in log alpha


def test_sac_ref_alpha_is_what_the_losses_use():
    torch.manual_seed(0)
    tuned = sac_ref()
    with torch.no_grad():
        tuned.temperature.log_alpha.fill_(math.log(0.37))
    fixed = SAC(Config(hidden=16, policy="squashed", alpha=0.37), OBS, ACT)
    fixed.actor.load_state_dict(tuned.actor.state_dict())
    fixed.critic.load_state_dict(tuned.critic.state_dict())
    fixed.critic_target.load_state_dict(tuned.critic_target.state_dict())
    b = batch()
    for fn in (lambda agent: agent.critic_terms(b, 0.0)[1], lambda agent: agent.policy_loss(b)):
        torch.manual_seed(4)
        x = fn(tuned)
        torch.manual_seed(4)
        y = fn(fixed)
        assert torch.allclose(x, y, atol=1e-6)
    assert tuned.entropy_weight() == pytest.approx(0.37)


def test_sac_ref_update_steps_alpha_and_checkpoints_it():
    torch.manual_seed(0)
    sac = sac_ref()
    out = sac.update(batch(), 0.0)
    assert "alpha_loss" in out and float(sac.alpha) != 1.0
    state = sac.state_dict()
    other = sac_ref()
    other.load_state_dict(state)
    assert float(other.alpha) == float(sac.alpha)


def sb3_sac_actor(env_id: str):
    import gymnasium as gym
    from stable_baselines3 import SAC as SB3SAC

    from baselines.sb3 import build_model
    from sweeps.spec import build_config
    cfg = build_config("sb3-sac", env_id, 0, "evidence", overrides={"compile": "off"})
    env = gym.make(env_id)
    model = build_model(cfg, env)
    assert isinstance(model, SB3SAC)
    return model.actor, env.observation_space.shape[0], env.action_space.shape[0]


def test_sac_ref_actor_is_sb3s_actor_on_hopper():
    """sac-ref's actor has SB3's SAC actor's layers (one trunk, a mean and a log-std head) and, given
    SB3's weights, computes SB3's mean, log-std and deterministic action."""
    from sweeps.spec import build_config
    theirs, obs, act = sb3_sac_actor("Hopper-v5")
    cfg = build_config("sac-ref", "Hopper-v5", 0, "evidence", overrides={"compile": "off"})
    assert cfg.actor_trunk == "shared" and cfg.warmup_steps == 10_000  # rl-zoo's learning_starts
    ours = SAC(cfg, obs, act).actor
    assert sum(p.numel() for p in ours.parameters()) == sum(p.numel() for p in theirs.parameters())
    linears = [m for m in theirs.latent_pi if isinstance(m, torch.nn.Linear)]
    layers = ours.net.layers
    assert [tuple(layer.weight.shape) for layer in layers] == \
        [(1, obs, 256), (1, 256, 256), (1, 256, 2 * act)]
    assert [tuple(m.weight.shape[::-1]) for m in linears] == [(obs, 256), (256, 256)]
    assert tuple(theirs.mu.weight.shape) == tuple(theirs.log_std.weight.shape) == (act, 256)
    with torch.no_grad():  # SB3's weights into ours: the heads are the last layer's column blocks
        for layer, m in zip(layers, linears):
            layer.weight[0].copy_(m.weight.T)
            layer.bias[0, 0].copy_(m.bias)
        layers[2].weight[0].copy_(torch.cat([theirs.mu.weight, theirs.log_std.weight]).T)
        layers[2].bias[0, 0].copy_(torch.cat([theirs.mu.bias, theirs.log_std.bias]))
        s = torch.randn(64, obs)
        mean, log_std, _ = theirs.get_action_dist_params(s)
        our_mean, our_std = ours.distribution(s)
        torch.testing.assert_close(our_mean, mean)
        torch.testing.assert_close(our_std.log(), log_std)
        torch.testing.assert_close(ours.mode(s), theirs(s, deterministic=True))
        np.testing.assert_allclose(ours.numpy_mode()(s.numpy()), theirs(s, deterministic=True).numpy(), atol=1e-6)


def test_paper_arms_keep_appendix_fs_two_nets():
    from sweeps.spec import build_config
    cfg = build_config("sac", "Hopper-v5", 0, "evidence", overrides={"compile": "off"})
    actor = SAC(cfg, 11, 3).actor
    assert cfg.actor_trunk == "separate" and actor.net.members == 2
    assert [tuple(layer.weight.shape) for layer in actor.net.layers] == [(2, 11, 256), (2, 256, 256), (2, 256, 3)]

"""MAVE's critic terms against SAC's and against each ablation, with sampling made deterministic."""
import pytest
import torch

from baselines.sac import SAC
from mave import losses
from mave.agent import MAVE
from mave.buffer import Batch
from mave.config import Config
from mave.terminals import alive_rule

OBS, ACT = 3, 2


def fixed_sampler(policy):
    """a = mean + 0.5 std, the same draw each call, so two agents see the same actions."""
    def sample(s):
        mean, std = policy.distribution(s)
        a = mean + 0.5 * std
        return a, torch.distributions.Normal(mean, std).log_prob(a).sum(-1)
    return sample


def make(cls, **cfg):
    torch.manual_seed(0)
    agent = cls(Config(hidden=16, **cfg), OBS, ACT)
    agent.actor.sample = fixed_sampler(agent.actor)
    return agent


def batch(n=8):
    g = torch.Generator().manual_seed(1)
    return Batch(torch.randn(n, OBS, generator=g), torch.rand(n, ACT, generator=g) * 2 - 1,
                 torch.randn(n, generator=g), torch.randn(n, OBS, generator=g),
                 torch.tensor([1.0] * (n - 2) + [0.0, 0.0]))


def test_mave_at_k0_gives_sacs_target_and_prediction_exactly():
    mave, sac = make(MAVE), make(SAC)
    sac.actor.load_state_dict(mave.actor.state_dict())
    sac.critic.load_state_dict(mave.critic.state_dict())
    sac.critic_target.load_state_dict(mave.critic_target.state_dict())
    b = batch()
    pred_m, y_m = mave.critic_terms(b, 0.0)
    pred_s, y_s = sac.critic_terms(b, 0.0)
    assert torch.equal(y_m, y_s)
    assert torch.equal(pred_m, pred_s)


def reference_terms(agent, b, k, ablation):
    """Eq. (12)-(14) written out from the nets, the ablation swapping its named term; the model
    half masked by the task's rule on s'_p (docs/REPRODUCTION.md 6) and its a' drawn at s' (or s'_p)."""
    s, a, r, s2, nd = b
    cfg = agent.cfg
    with torch.no_grad():
        a_bar, _ = agent.actor.sample(s)
        a2, logp2 = agent.actor.sample(s2)
        s_p = s + agent.transition(s, a_bar)[0]
        if ablation == "next_state":
            s_p = s2
        nd_p = alive_rule(cfg.env)(s_p).float() if cfg.model_terminal == "rule" else nd
        a2_p = a2 if cfg.next_action_at == "real" else agent.actor.sample(s_p)[0]
        r_mu = r if ablation == "reward" else agent.reward(s, a_bar, s_p)
        q2 = agent.critic_target(s2, a2).min(0).values
        q2p = agent.critic_target(s_p, a2_p).min(0).values
        y = k * (r_mu + cfg.gamma * nd_p * q2p) + (1 - k) * (r + cfg.gamma * nd * q2) \
            - cfg.gamma * nd * cfg.alpha * logp2
    q_cur = agent.critic(s, a if ablation == "action" else a_bar)
    return k * q_cur + (1 - k) * agent.critic(s, a), y


@pytest.mark.parametrize("ablation", ["none", "reward", "next_state", "action"])
@pytest.mark.parametrize("keys", [{}, {"model_terminal": "buffer"}, {"next_action_at": "predicted"}])
def test_critic_terms_match_the_equations(ablation, keys):
    agent = make(MAVE, ablation=ablation, **keys)
    b = batch()
    pred, y = agent.critic_terms(b, 0.4)
    ref_pred, ref_y = reference_terms(agent, b, 0.4, ablation)
    assert torch.allclose(y, ref_y, atol=1e-5)
    assert torch.allclose(pred, ref_pred, atol=1e-5)


@pytest.mark.parametrize("ablation,changes", [("reward", "target"), ("next_state", "target"),
                                              ("action", "prediction")])
def test_each_ablation_changes_only_its_term(ablation, changes):
    full, abl = make(MAVE), make(MAVE, ablation=ablation)
    b = batch()
    pred_f, y_f = full.critic_terms(b, 0.4)
    pred_a, y_a = abl.critic_terms(b, 0.4)
    if changes == "target":
        assert torch.equal(pred_f, pred_a) and not torch.allclose(y_f, y_a)
    else:
        assert torch.equal(y_f, y_a) and not torch.allclose(pred_f, pred_a)
    # at k = 0 the model part vanishes, so no ablation changes anything
    assert torch.equal(full.critic_terms(b, 0.0)[1], abl.critic_terms(b, 0.0)[1])


def test_mave_at_k1_is_finite_and_update_trains_all_parts():
    agent = make(MAVE)
    b = batch()
    pred, y = agent.critic_terms(b, 1.0)
    assert torch.isfinite(pred).all() and torch.isfinite(y).all()
    before = {n: [p.clone() for p in m.parameters()] for n, m in
              [("actor", agent.actor), ("critic", agent.critic), ("transition", agent.transition),
               ("reward", agent.reward), ("critic_target", agent.critic_target)]}
    out = agent.update(b, 1.0)
    assert set(out) == {"critic_loss", "actor_loss", "transition_loss", "reward_loss"}
    for name, params in before.items():
        module = getattr(agent, name)
        assert any(not torch.equal(p0, p1) for p0, p1 in zip(params, module.parameters())), name


def test_actor_step_leaves_critic_untouched():
    agent = make(SAC)
    critic_before = [p.clone() for p in agent.critic.parameters()]
    loss = agent.policy_loss(batch())
    agent.actor_opt.zero_grad()
    loss.backward()
    assert all(p.grad is None for p in agent.critic.parameters())
    assert all(torch.equal(a, b) for a, b in zip(critic_before, agent.critic.parameters()))


def test_dynamics_update_follows_eq8_and_eq10():
    agent = make(MAVE)
    s, a = batch(64).s, batch(64).a
    # a learnable world: s' = s + (a, 0), r = s_0 - a_1
    b = Batch(s, a, s[:, 0] - a[:, 1], s + torch.cat([a, torch.zeros(64, 1)], 1), torch.ones(64))
    first = None
    for _ in range(200):
        out = agent.update_model(b)
        first = first or (out["transition_loss"].item(), out["reward_loss"].item())
    last = (out["transition_loss"].item(), out["reward_loss"].item())
    assert last[0] < 0.6 * first[0] and last[1] < 0.6 * first[1]
    delta, _ = agent.transition(b.s, b.a)
    assert out["transition_loss"].item() == pytest.approx(
        losses.transition_loss(b.s, delta, b.s_next).item(), rel=0.05)


def hopper_batch():
    """States where Hopper's rule matters: z in obs[0] around the 0.7 floor, small angles."""
    b = batch()
    s = b.s * 0.05
    s[:, 0] = torch.linspace(0.5, 1.0, len(s))
    s2 = s.clone()
    return Batch(s, b.a, b.r, s2, torch.ones(len(s)))


def test_model_half_is_masked_by_the_rule_on_predicted_state_not_the_buffer_flag():
    """A transition model that predicts s'_p = s: the rule then ends exactly the rows with z <= 0.7,
    while the buffer says no row ended; the buffer key restores the buffer's flag."""
    for keys, expect in (({}, "rule"), ({"model_terminal": "buffer"}, "buffer")):
        agent = make(MAVE, env="Hopper-v5", **keys)
        with torch.no_grad():
            for p in agent.transition.parameters():
                p.zero_()
        b = hopper_batch()
        _, _, y_model, _ = agent.critic_parts(b, 1.0)
        with torch.no_grad():
            a_bar, _ = agent.actor.sample(b.s)
            a2, logp2 = agent.actor.sample(b.s_next)
            q2p = agent.critic_target(b.s, a2).min(0).values
            r_mu = agent.reward(b.s, a_bar, b.s)
        alive = (b.s[:, 0] > 0.7).float() if expect == "rule" else torch.ones(len(b.s))
        g, al = agent.cfg.gamma, agent.cfg.alpha
        assert torch.allclose(y_model, r_mu + g * alive * q2p - g * al * logp2, atol=1e-5)
        if expect == "rule":
            assert 0 < alive.sum() < len(alive)  # both kinds of row are present


def test_blend_loss_is_the_weighted_sum_and_both_forms_are_sacs_at_k0():
    mave, sac = make(MAVE), make(SAC)
    sac.actor.load_state_dict(mave.actor.state_dict())
    sac.critic.load_state_dict(mave.critic.state_dict())
    sac.critic_target.load_state_dict(mave.critic_target.state_dict())
    blend = make(MAVE, critic_loss_form="blend")
    for other in (blend,):
        other.actor.load_state_dict(mave.actor.state_dict())
        other.critic.load_state_dict(mave.critic.state_dict())
        other.critic_target.load_state_dict(mave.critic_target.state_dict())
        other.transition.load_state_dict(mave.transition.state_dict())
        other.reward.load_state_dict(mave.reward.state_dict())
    b = batch()
    sac_loss = sac.critic_update_loss(b, 0.0)
    assert torch.allclose(mave.critic_update_loss(b, 0.0), sac_loss, rtol=0, atol=1e-6)
    assert torch.allclose(blend.critic_update_loss(b, 0.0), sac_loss, rtol=0, atol=1e-6)
    k = 0.3
    q_on, q_buf, y_m, y_r = blend.critic_parts(b, k)
    by_hand = sum((k * (q_on[i] - y_m) ** 2 + (1 - k) * (q_buf[i] - y_r) ** 2).mean() for i in range(2))
    assert torch.allclose(blend.critic_update_loss(b, k), by_hand, atol=1e-6)
    # and the two forms differ away from k = 0
    assert not torch.allclose(mave.critic_update_loss(b, k), blend.critic_update_loss(b, k))


class StateMeanPolicy(torch.nn.Module):
    """A policy whose action is a known function of the state: a = tanh(s[:, :2]), log-prob 0."""

    def sample(self, s):
        return torch.tanh(s[:, :ACT]), torch.zeros(len(s))


def test_next_action_at_predicted_draws_a_prime_at_the_predicted_state():
    agent = make(MAVE, next_action_at="predicted", model_terminal="buffer")
    agent.actor = agent.actor_target = StateMeanPolicy()
    with torch.no_grad():
        for p in agent.transition.parameters():
            p.zero_()
        agent.transition.net.layers[-1].bias.fill_(0.5)  # s'_p = s + 0.5: a state unlike s'
    b = batch()
    _, _, y_model, y_real = agent.critic_parts(b, 0.5)
    s_p = b.s + 0.5
    g = agent.cfg.gamma
    with torch.no_grad():
        q_at_pred = agent.critic_target(s_p, torch.tanh(s_p[:, :ACT])).min(0).values
        q_real = agent.critic_target(b.s_next, torch.tanh(b.s_next[:, :ACT])).min(0).values
        r_mu = agent.reward(b.s, torch.tanh(b.s[:, :ACT]), s_p)
    assert torch.allclose(y_model, r_mu + g * b.not_done * q_at_pred, atol=1e-5)
    assert torch.allclose(y_real, b.r + g * b.not_done * q_real, atol=1e-5)  # the real half unchanged
    default = make(MAVE, model_terminal="buffer")
    default.actor = default.actor_target = StateMeanPolicy()
    default.transition.load_state_dict(agent.transition.state_dict())
    default.reward.load_state_dict(agent.reward.state_dict())
    default.critic_target.load_state_dict(agent.critic_target.state_dict())
    _, _, y_model_real_a, y_real_2 = default.critic_parts(b, 0.5)
    assert torch.equal(y_real, y_real_2) and not torch.allclose(y_model, y_model_real_a)


def test_abar_noise_perturbs_a_bar_in_the_model_half_only():
    """abar_noise=s: a_bar = clip(a_bar + N(0, s^2)) wherever the model half uses it (the current
    Q and the model's s'_p, r_mu); the real half's target is unchanged."""
    plain, noisy = make(MAVE, model_terminal="buffer"), make(MAVE, model_terminal="buffer", abar_noise=0.5)
    b = batch()
    torch.manual_seed(1)
    q_on, q_buf, y_model, y_real = noisy.critic_parts(b, 0.5)
    torch.manual_seed(1)
    noise = torch.randn(len(b.s), ACT)
    with torch.no_grad():
        a_bar = (noisy.actor.sample(b.s)[0] + 0.5 * noise).clamp(-1.0, 1.0)
        want_q = noisy.critic(b.s, a_bar)
        s_p = b.s + noisy.transition(b.s, a_bar)[0]
        a2, logp2 = noisy.actor.sample(b.s_next)
        g, al = noisy.cfg.gamma, noisy.cfg.alpha
        want_y = (noisy.reward(b.s, a_bar, s_p) + g * b.not_done * noisy.critic_target(s_p, a2).min(0).values
                  - g * b.not_done * al * logp2)
    assert torch.allclose(q_on, want_q, atol=1e-5) and torch.allclose(y_model, want_y, atol=1e-5)
    p_on, _, p_model, p_real = plain.critic_parts(b, 0.5)
    assert torch.equal(y_real, p_real) and not torch.allclose(q_on, p_on)

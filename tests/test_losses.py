"""Each equation on tiny tensors against a hand computation."""
import math

import pytest
import torch

from mave import losses

T = torch.tensor


def test_predicted_next_state_adds_the_difference():
    assert torch.equal(losses.predicted_next_state(T([1.0, 2.0]), T([0.5, -1.0])), T([1.5, 1.0]))


def test_transition_loss_eq8():
    # s + p - s' = [1.5, 1] - [2, 1] = [-0.5, 0]  ->  1/2 * 0.25
    s, delta, s_next = T([[1.0, 2.0]]), T([[0.5, -1.0]]), T([[2.0, 1.0]])
    assert losses.transition_loss(s, delta, s_next).item() == pytest.approx(0.125)


def test_transition_loss_sums_dims_and_averages_batch():
    s = torch.zeros(2, 3)
    delta = T([[1.0, 1.0, 1.0], [0.0, 0.0, 2.0]])
    # rows: 1/2 * 3 and 1/2 * 4 -> mean 1.75
    assert losses.transition_loss(s, delta, torch.zeros(2, 3)).item() == pytest.approx(1.75)


def test_reward_loss_eq10():
    assert losses.reward_loss(T([1.0, 3.0]), T([0.0, 1.0])).item() == pytest.approx(0.5 * (1 + 4) / 2)


def test_soft_td_target_eq13_at_k0():
    # r + g (minQ' - alpha logp) = 1 + 0.5 (3 + 0.1) = 2.55; terminal: 1
    y = losses.soft_td_target(T([1.0, 1.0]), T([3.0, 3.0]), T([-1.0, -1.0]), T([1.0, 0.0]), 0.5, 0.1)
    assert torch.allclose(y, T([2.55, 1.0]))


def test_model_based_target_eq14():
    # r_mu + g minQ'(s'_p, a') = 2 + 0.5 * 5; terminal: 2
    y = losses.model_based_target(T([2.0, 2.0]), T([5.0, 5.0]), T([1.0, 0.0]), 0.5)
    assert torch.allclose(y, T([4.5, 2.0]))


def test_soft_model_based_target_masks_its_halves_separately():
    # r_mu + g nd_model minQ'(s'_p, a') - g nd alpha logp: 2 + 0.5*5 + 0.05 = 4.55; s'_p terminal: 2.05;
    # s' terminal (no entropy term) but s'_p not: 4.5
    y = losses.soft_model_based_target(T([2.0, 2.0, 2.0]), T([5.0, 5.0, 5.0]), T([-1.0, -1.0, -1.0]),
                                       T([1.0, 0.0, 1.0]), T([1.0, 1.0, 0.0]), 0.5, 0.1)
    assert torch.allclose(y, T([4.55, 2.05, 4.5]))


def test_mave_target_combined_form():
    # docs/REPRODUCTION.md 2 at k=0.25: 0.25 (2 + 0.5*5) + 0.75 (1 + 0.5*3) + 0.5*0.1*1 = 1.125 + 1.875 + 0.05
    r, rm, q, qp, lp, nd = T([1.0, 1.0]), T([2.0, 2.0]), T([3.0, 3.0]), T([5.0, 5.0]), T([-1.0, -1.0]), T([1.0, 0.0])
    y_real = losses.soft_td_target(r, q, lp, nd, 0.5, 0.1)
    y_model = losses.soft_model_based_target(rm, qp, lp, nd, nd, 0.5, 0.1)
    y = losses.mave_target(0.25, y_model, y_real)
    assert torch.allclose(y, T([3.05, 0.25 * 2 + 0.75 * 1]))


def test_mave_target_at_k0_is_sac_target_exactly():
    g = torch.Generator().manual_seed(0)
    r, rm, q, qp, lp = (torch.randn(64, generator=g) for _ in range(5))
    nd = (torch.rand(64, generator=g) > 0.2).float()
    y_real = losses.soft_td_target(r, q, lp, nd, 0.99, 0.1)
    y_model = losses.soft_model_based_target(rm, qp, lp, nd, nd, 0.99, 0.1)
    assert torch.equal(losses.mave_target(0.0, y_model, y_real), y_real)


def test_mave_target_at_k1_is_finite_and_model_based():
    # Eq. (13) alone would divide by 1 - k = 0; the combined form stays finite
    one = T([1.0])
    y_real = losses.soft_td_target(one, T([3.0]), T([-1.0]), one, 0.5, 0.1)
    y_model = losses.soft_model_based_target(T([2.0]), T([5.0]), T([-1.0]), one, one, 0.5, 0.1)
    y = losses.mave_target(1.0, y_model, y_real)
    assert torch.isfinite(y).all()
    assert y.item() == pytest.approx(2 + 0.5 * 5 + 0.05)


def test_blended_critic_loss_by_hand():
    # k=0.25, one critic: 0.25 (1 - 3)^2 + 0.75 (2 - 1)^2 = 1.75; second critic: 0.25 * 0 + 0.75 * 4 = 3
    q_on, q_buf = T([[1.0], [3.0]]), T([[2.0], [3.0]])
    loss = losses.blended_critic_loss(0.25, q_on, q_buf, T([3.0]), T([1.0]))
    assert loss.item() == pytest.approx(1.75 + 3.0)


def test_blended_prediction_eq12():
    assert losses.blended_prediction(0.3, T([1.0]), T([2.0])).item() == pytest.approx(0.3 + 1.4)


def test_critic_loss_sums_both_critics():
    pred = T([[1.0, 2.0], [3.0, 4.0]])
    # critic 1: mean(0, 1) = 0.5; critic 2: mean(4, 9) = 6.5
    assert losses.critic_loss(pred, T([1.0, 1.0])).item() == pytest.approx(7.0)


def test_critic_loss_does_not_backprop_into_target():
    target = T([1.0, 2.0], requires_grad=True)
    pred = T([[0.0, 0.0]], requires_grad=True)
    losses.critic_loss(pred, target).backward()
    assert target.grad is None and pred.grad is not None


def test_actor_loss_eq16():
    # mean(0.1 * -1 - 1, 0 - 2) = -1.55
    assert losses.actor_loss(T([1.0, 2.0]), T([-1.0, 0.0]), 0.1).item() == pytest.approx(-1.55)


def test_soft_update():
    target, source = torch.nn.Linear(1, 1), torch.nn.Linear(1, 1)
    for p in target.parameters():
        p.data.fill_(0.0)
    for p in source.parameters():
        p.data.fill_(1.0)
    losses.soft_update(target, source, 0.005)
    assert all(torch.allclose(p, torch.full_like(p, 0.005)) for p in target.parameters())


def test_transition_std_loss_leaves_the_mean_alone():
    delta = T([[0.3]], requires_grad=True)
    std = T([[0.5]], requires_grad=True)
    loss = losses.transition_std_loss(T([[0.0]]), delta, std, T([[1.0]]))
    loss.backward()
    assert delta.grad is None
    # d/dstd [0.5 e^2 / std^2 + log std] = -e^2 / std^3 + 1 / std with e = 0.7
    assert std.grad.item() == pytest.approx(-(0.49) / 0.125 + 2.0)
    assert math.isfinite(loss.item())

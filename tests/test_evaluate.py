import math

import numpy as np
import pytest

from mave.evaluate import Episode, EpisodeRunner, episode_seeds, q_bias, soft_returns


def test_rollout_records_true_transitions():
    runner = EpisodeRunner("Pendulum-v1", 3)
    eps = runner.rollout(lambda o: (np.zeros((len(o), 1), dtype=np.float32), None), [1, 2, 3])
    for ep in eps:
        assert len(ep) == 200 and not ep.terminated  # Pendulum truncates at 200
        assert np.allclose(ep.obs[1:], ep.next_obs[:-1])
        assert not np.allclose(ep.obs, ep.next_obs)
    # seeds fix the episodes
    again = runner.rollout(lambda o: (np.zeros((len(o), 1), dtype=np.float32), None), [1, 2, 3])
    assert np.array_equal(eps[0].obs, again[0].obs)
    runner.close()


def test_rollout_steps_only_unfinished_episodes():
    runner = EpisodeRunner("Hopper-v5", 2)
    calls = []
    def policy(o):
        calls.append(len(o))
        return np.ones((len(o), 3), dtype=np.float32), None
    eps = runner.rollout(policy, [0, 1])
    assert all(ep.terminated for ep in eps)
    assert sum(calls) == sum(len(ep) for ep in eps)
    runner.close()


def test_soft_returns_by_hand():
    r = np.array([1.0, 2.0, 3.0])
    logp = np.array([-1.0, -2.0, -3.0])
    # G2 = 3; G1 = 2 + 0.5 (3 + 0.1*3) = 3.65; G0 = 1 + 0.5 (3.65 + 0.1*2) = 2.925
    assert np.allclose(soft_returns(r, logp, 0.5, 0.1), [2.925, 3.65, 3.0])
    assert np.allclose(soft_returns(r, None, 0.5, 0.1), [1 + 0.5 * (2 + 1.5), 2 + 1.5, 3])


class ConstantQ:
    def __init__(self, value):
        self.value = value

    def min_q(self, s, a):
        return np.full(len(s), self.value)


def test_q_bias_uses_only_states_with_a_negligible_tail():
    n = 500
    ep = Episode(np.zeros((n, 1)), np.zeros((n, 1)), np.ones(n), np.zeros((n, 1)), None, terminated=False)
    horizon = math.ceil(math.log(0.01) / math.log(0.99))  # 459 steps
    g = soft_returns(ep.rewards, None, 0.99, 0.0)[: n - horizon]
    assert q_bias(ConstantQ(100.0), [ep], 0.99, 0.0, 0.01) == pytest.approx(100.0 - g.mean())
    short = Episode(np.zeros((10, 1)), np.zeros((10, 1)), np.ones(10), np.zeros((10, 1)), None, False)
    assert q_bias(ConstantQ(0.0), [short], 0.99, 0.0, 0.01) is None
    done = Episode(np.zeros((2, 1)), np.zeros((2, 1)), np.ones(2), np.zeros((2, 1)), None, True)
    assert q_bias(ConstantQ(0.0), [done], 0.5, 0.0, 0.01) == pytest.approx(-(1.5 + 1) / 2)


def test_episode_seeds_are_their_own_stream():
    a = episode_seeds(0, 3, 1, 10)
    assert a == episode_seeds(0, 3, 1, 10) and len(set(a)) == 10
    assert a != episode_seeds(0, 4, 1, 10) and a != episode_seeds(0, 3, 2, 10)

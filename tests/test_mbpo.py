"""MBPO's distinctive parts: rollout schedule, elites, batch composition, terminations."""
import math

import torch

from baselines.mbpo import MBPO
from baselines.mbpo_ensemble import GaussianEnsemble, input_scale
from baselines.mbpo_model_env import not_terminated, rollout_length, task_schedule
from mave.buffer import ReplayBuffer
from mave.config import Config

OBS, ACT = 3, 1


def test_rollout_length_schedule():
    hopper = task_schedule("Hopper-v5", "")
    assert hopper == (20, 150, 1, 15)
    assert rollout_length(0, hopper) == 1 and rollout_length(20, hopper) == 1
    assert rollout_length(85, hopper) == int(1 + 65 / 130 * 14)  # half-way: 8
    assert rollout_length(150, hopper) == 15 and rollout_length(400, hopper) == 15
    assert rollout_length(60, task_schedule("Ant-v5", "")) == int(1 + 40 / 80 * 24)
    assert task_schedule("Pendulum-v1", "5,10,2,4") == (5, 10, 2, 4)


def test_termination_functions():
    healthy = torch.tensor([[1.25, 0.0, 0.0]])
    fallen = torch.tensor([[0.5, 0.0, 0.0]])
    tilted = torch.tensor([[1.25, 0.5, 0.0]])
    assert not_terminated("Hopper-v5", torch.cat([healthy, fallen, tilted])).tolist() == [True, False, False]
    assert not_terminated("HalfCheetah-v5", fallen).item()
    assert not not_terminated("Pendulum-v1", torch.tensor([[float("nan"), 0, 0]])).item()


def filled_buffer(n=600):
    g = torch.Generator().manual_seed(0)
    buf = ReplayBuffer(OBS, ACT, 1000)
    s = torch.randn(n, OBS, generator=g)
    a = torch.rand(n, ACT, generator=g) * 2 - 1
    # a learnable world: s' = 0.9 s + a, r = -|s|^2
    buf.add_batch(s, a, -(s ** 2).sum(-1), 0.9 * s + a, torch.zeros(n, dtype=torch.bool))
    return buf


def make(**cfg):
    torch.manual_seed(0)
    settings = dict(hidden=32, env="Pendulum-v1", warmup_steps=0, mbpo_train_every=10,
                    mbpo_rollouts_per_step=5, mbpo_max_updates=300)
    return MBPO(Config(**{**settings, **cfg}), OBS, ACT)


def test_elites_are_the_members_best_on_the_holdout():
    agent = make()
    buf = filled_buffer()
    g = torch.Generator().manual_seed(1)
    with torch.no_grad():  # spoil two members so they cannot be elites
        agent.ensemble.net.layers[-1].bias[0].fill_(50.0)
        agent.ensemble.net.layers[-1].bias[3].fill_(50.0)
    agent.cfg = agent.cfg.replace(mbpo_max_updates=1)
    agent.train_model(buf, g)
    elites = agent.ensemble.elites.tolist()
    assert len(elites) == 5 and 0 not in elites and 3 not in elites


def test_training_lowers_holdout_error_and_rollouts_fill_the_model_buffer():
    agent = make()
    buf = filled_buffer()
    g = torch.Generator().manual_seed(1)
    x = torch.cat([buf.s[:600], buf.a[:600]], -1)
    y = torch.cat([buf.s_next[:600] - buf.s[:600], buf.r[:600, None]], -1)
    before = agent.holdout_mse(x, y).mean()
    agent.prepare(0, buf, g)
    assert agent.holdout_mse(x, y).mean() < 0.5 * before
    assert agent.model_buffer.size == 5 * 10  # rollouts per step x train interval, length 1
    assert agent.model_buffer.not_done[:50].all()


def test_batch_is_five_percent_real():
    agent = make()
    real, model = filled_buffer(), ReplayBuffer(OBS, ACT, 1000)
    model.add_batch(torch.full((500, OBS), 7.0), torch.zeros(500, ACT), torch.zeros(500),
                    torch.zeros(500, OBS), torch.zeros(500, dtype=torch.bool))
    agent.model_buffer = model
    batch = agent.sample_batch(real, 256, torch.Generator().manual_seed(0))
    from_model = (batch.s == 7.0).all(-1)
    assert len(batch.s) == 256 and int((~from_model).sum()) == int(0.05 * 256)  # the authors' int(): 12


# mbpo-ref: the authors' settings (docs/REPRODUCTION.md 18) ----------------------------------------------

def test_mbpo_ref_runs_the_authors_truncated_ant_and_humanoid():
    """mbpo/env/ant.py, humanoid.py: the observation is qpos[2:] and qvel (27 and 45 dims), for the
    policy, the critic and the model alike; gymnasium v5 builds it from mbpo-ref's env_kwargs."""
    import numpy as np

    from mave.envs import dims, make_env
    from sweeps.spec import build_config
    for env_id, n in (("Ant-v5", 27), ("Humanoid-v5", 45)):
        cfg = build_config("mbpo-ref", env_id, 0, "smoke")
        env = make_env(env_id, **cfg.env_kwargs)
        obs, _ = env.reset(seed=0)
        obs, *_ = env.step(env.action_space.sample())
        data = env.unwrapped.data
        assert obs.shape == (n,)
        assert np.allclose(obs, np.concatenate([data.qpos.flat[2:], data.qvel.flat]))
        agent = MBPO(cfg, *dims(env))
        assert agent.model_dims == n == agent.actor.net.layers[0].weight.shape[1]
        assert agent.critic.net.layers[0].weight.shape[1] == n + env.action_space.shape[0]
        assert build_config("mbpo", env_id, 0, "smoke").env_kwargs == {}  # Table 1's mbpo: the full task
        env.close()


def test_rollout_schedule_counts_epochs_from_the_end_of_the_warm_up():
    """The authors' epoch is 0 for the first 1,000 steps after the 5,000 exploration steps: at 30k
    Ant's length is that of epoch 25 (2), not of epoch 30 (4); at 100k epoch 95 (23), not 100 (25)."""
    agent = MBPO(Config(hidden=16, env="Ant-v5", warmup_steps=5000, mbpo_model_buffer="current",
                        mbpo_max_model_buffer=0, mbpo_rollouts_per_step=2), OBS, ACT)
    assert agent.epoch(5000) == 0 and agent.epoch(5999) == 0 and agent.epoch(6000) == 1
    schedule = task_schedule("Ant-v5", "")
    assert rollout_length(agent.epoch(30_000), schedule) == 2 and rollout_length(30, schedule) == 4
    assert rollout_length(agent.epoch(100_000), schedule) == 23 and rollout_length(100, schedule) == 25
    assert agent.model_buffer_capacity(30_000) == 2 * 1000 * 2  # the buffer follows the same length


def test_mbpo_init_is_the_authors_truncated_normal_with_zero_biases():
    torch.manual_seed(0)
    ens = GaussianEnsemble(7, 11, 3, 200, 5, depth=4, activation="swish", init="mbpo")
    for layer in ens.net.layers:
        fan_in = layer.weight.shape[1]
        std = 1 / (2 * math.sqrt(fan_in))
        w = layer.weight.detach()
        assert w.abs().max() <= 2 * std + 1e-7  # truncated at two stds
        # a normal truncated at 2 sigma has std 0.8796 sigma
        assert abs(w.std().item() / (0.8796 * std) - 1) < 0.05
        assert torch.all(layer.bias == 0)
    plain = GaussianEnsemble(7, 11, 3, 200, 5, depth=4)
    assert not torch.all(plain.net.layers[0].bias == 0)


def test_input_scaler_is_the_authors_population_std_with_constant_columns_left_alone():
    x = torch.tensor([[1.0, 5.0, 0.0], [3.0, 5.0, 2.0], [5.0, 5.0, 4.0]])
    mean, std = input_scale(x)
    assert torch.allclose(mean, torch.tensor([3.0, 5.0, 2.0]))
    assert torch.allclose(std, torch.tensor([math.sqrt(8 / 3), 1.0, math.sqrt(8 / 3)]))  # ddof 0; constant -> 1


def test_td3_ref_takes_the_authors_25k_random_steps_scaled_with_the_profile():
    from sweeps.spec import build_config
    assert build_config("td3-ref", "Hopper-v5", 0, "paper").warmup_steps == 25_000  # main.py start_timesteps
    assert build_config("td3-ref", "Hopper-v5", 0, "fidelity").warmup_steps == 5_000  # 5x its 1k
    assert build_config("td3-ref", "Hopper-v5", 0, "smoke").warmup_steps == 300  # capped at half the run
    assert build_config("td3", "Hopper-v5", 0, "paper").warmup_steps == 5_000


def test_truncated_model_predicts_its_dims_and_carries_the_rest():
    torch.manual_seed(0)
    agent = MBPO(Config(hidden=16, env="Pendulum-v1", mbpo_model_obs_dims=2), 5, ACT)
    s, a = torch.randn(8, 5), torch.rand(8, ACT)
    s_next, r = agent.predict(s, a, torch.Generator().manual_seed(0))
    assert s_next.shape == (8, 5) and torch.equal(s_next[:, 2:], s[:, 2:])
    assert not torch.equal(s_next[:, :2], s[:, :2])


def test_model_buffer_follows_the_current_rollout_length_and_keeps_its_data():
    agent = MBPO(Config(hidden=16, env="Hopper-v5", warmup_steps=0, mbpo_model_buffer="current",
                        mbpo_max_model_buffer=0, mbpo_rollouts_per_step=2, mbpo_epoch_length=10), OBS, ACT)
    # Hopper (20, 150, 1, 15): length 1 to epoch 20, 8 at epoch 85, 15 from epoch 150
    assert agent.model_buffer.capacity == 2 * 10 * 1
    assert agent.model_buffer_capacity(850) == 2 * 10 * 8
    assert agent.model_buffer_capacity(5000) == 2 * 10 * 15
    s = torch.arange(15.0)[:, None].expand(15, OBS)
    agent.model_buffer.add_batch(s, torch.zeros(15, ACT), torch.zeros(15), s, torch.zeros(15, dtype=torch.bool))
    agent.model_buffer.resize(agent.model_buffer_capacity(850))
    assert agent.model_buffer.capacity == 160 and agent.model_buffer.size == 15
    assert agent.model_buffer.s[:15, 0].tolist() == list(range(15))
    longest = MBPO(Config(hidden=16, env="Hopper-v5", mbpo_rollouts_per_step=2, mbpo_epoch_length=10), OBS, ACT)
    assert longest.model_buffer.capacity == 2 * 10 * 15


def test_buffer_shrinks_to_its_newest_transitions():
    buf = ReplayBuffer(1, 1, 4)
    for i in range(6):  # holds 2, 3, 4, 5; its pointer at 2
        buf.add([i], [0.0], 0.0, [i], False)
    buf.resize(3)
    assert buf.size == 3 and buf.s[:3, 0].tolist() == [3.0, 4.0, 5.0]
    buf.add([6], [0.0], 0.0, [6], False)
    assert sorted(buf.s[:, 0].tolist()) == [4.0, 5.0, 6.0]


def test_best_snapshot_is_restored(monkeypatch):
    """After a fit, each member's holdout error is that of its best epoch (1% rule), not its last."""
    from baselines import mbpo_training
    agent = make(mbpo_best_snapshot=True, mbpo_patience=3, mbpo_max_updates=3000, lr_dynamics=3e-2)
    buf = filled_buffer()
    seen = []
    original = mbpo_training.holdout_mse

    def recording(ensemble, x, y):
        seen.append(original(ensemble, x, y))
        return seen[-1]
    monkeypatch.setattr(mbpo_training, "holdout_mse", recording)
    agent.train_model(buf, torch.Generator().manual_seed(1))
    *epochs, final = seen
    best = torch.full_like(final, 1e10)
    for mse in epochs:
        best = torch.where((best - mse) / best > 0.01, mse, best)
    assert torch.allclose(final, best, rtol=1e-5)
    assert not torch.allclose(final, epochs[-1], rtol=1e-5)  # training went on past the best


def test_bootstrap_gives_each_member_its_own_resample():
    agent = make(mbpo_bootstrap=True, mbpo_max_updates=1)
    buf = filled_buffer()
    gathered = []
    original = agent.ensemble.nll
    agent.ensemble.nll = lambda x, y: gathered.append(x) or original(x, y)
    agent.cfg = agent.cfg.replace(batch_size=480)  # one batch: a member's whole resample
    agent.train_model(buf, torch.Generator().manual_seed(1))
    x = gathered[0]
    rows = [{tuple(v) for v in member.tolist()} for member in x]
    assert all(len(r) < x.shape[1] for r in rows)  # drawn with replacement: repeats
    assert rows[0] != rows[1]


def test_weight_decay_is_per_layer_l2_on_the_weights():
    agent = make(mbpo_layers=1, mbpo_weight_decay="0.5,2.0")
    ens = agent.ensemble
    w0, w1 = ens.net.layers[0].weight, ens.net.layers[1].weight
    expected = 0.5 * 0.5 * w0.pow(2).sum() + 2.0 * 0.5 * w1.pow(2).sum()
    assert torch.allclose(ens.decay_penalty(), expected)
    x, y = torch.randn(7, 4, OBS + ACT), torch.randn(7, 4, OBS + 1)
    plain = make(mbpo_layers=1)
    plain.ensemble.load_state_dict(ens.state_dict())
    assert torch.allclose(ens.nll(x, y) - plain.ensemble.nll(x, y), expected)


def test_swish_ensemble():
    from mave.nets import BatchedMLP
    torch.manual_seed(0)
    mlp = BatchedMLP(2, 3, 1, 4, depth=4, activation="swish")
    assert len(mlp.layers) == 5
    x = torch.randn(5, 3)
    h = x.expand(2, 5, 3)
    for layer in mlp.layers[:-1]:
        h = layer(h)
        h = h * torch.sigmoid(h)
    assert torch.allclose(mlp(x), mlp.layers[-1](h), atol=1e-6)


def test_g_updates_per_environment_step(tmp_path):
    from mave.loop import Trainer
    from sweeps.spec import build_config
    cfg = build_config("mbpo-ref", "Hopper-v5", 0, "smoke", overrides={"updates_per_step": 3,
                       "total_steps": 300, "mbpo_rollouts_per_step": 5})
    trainer = Trainer(cfg, tmp_path, MBPO)
    trainer.run()
    assert trainer.agent.updates == (300 - cfg.warmup_steps) * 3


def test_mbpo_weight_decay_needs_one_value_per_layer():
    import pytest

    from mave.config import resolve
    from mave.errors import ConfigError
    with pytest.raises(ConfigError, match="one value per layer"):
        resolve({"mbpo_layers": 4, "mbpo_weight_decay": "0.1,0.2"})


def test_a_non_finite_prediction_never_enters_the_model_buffer():
    agent = make()
    buf = filled_buffer()
    honest = agent.predict

    def spoiled(s, a, generator):  # rows 0 and 1: a NaN state, an infinite reward
        s_next, r = honest(s, a, generator)
        s_next[0, 1], r[1] = float("nan"), float("inf")
        return s_next, r

    agent.predict = spoiled
    rolled = agent.rollout(buf, 0, torch.Generator().manual_seed(1))
    n = agent.model_buffer.size
    assert n == rolled["model_steps"] == 5 * 10 - 2
    for x in (agent.model_buffer.s, agent.model_buffer.s_next, agent.model_buffer.r):
        assert torch.isfinite(x[:n]).all()

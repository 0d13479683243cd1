"""MBPO's distinctive parts: rollout schedule, elites, batch composition, terminations."""
import torch

from baselines.mbpo import MBPO, not_terminated, rollout_length, task_schedule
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
    return MBPO(Config(hidden=32, env="Pendulum-v1", warmup_steps=0, mbpo_train_every=10,
                       mbpo_rollouts_per_step=5, mbpo_max_updates=300, **cfg), OBS, ACT)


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
    assert len(batch.s) == 256 and int((~from_model).sum()) == round(0.05 * 256)

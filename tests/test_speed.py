"""Speed never changes results: each fast path against the plain computation it replaces.

No timings here; speed is measured by `make bench` (docs/BENCHMARKS.md).
"""
import numpy as np
import pytest
import torch

from baselines.registry import AGENTS
from baselines.td3 import DeterministicPolicy
from mave import products
from mave.buffer import Batch
from mave.config import Config
from mave.nets import BatchedLinear
from mave.policies import ClippedNormalPolicy, SquashedGaussianPolicy
from mave.optim import adam, adam_step_, init_adam_state

OBS, ACT = 5, 2


def batches(n=3, size=64):
    g = torch.Generator().manual_seed(1)
    return [Batch(torch.randn(size, OBS, generator=g), torch.rand(size, ACT, generator=g) * 2 - 1,
                  torch.randn(size, generator=g), torch.randn(size, OBS, generator=g),
                  (torch.rand(size, generator=g) > 0.1).float()) for _ in range(n)]


def train(agent, data, device="cpu"):
    torch.manual_seed(5)
    outs = [agent.update(Batch(*(x.to(device) for x in b)), 0.3 + 0.1 * i) for i, b in enumerate(data)]
    params = [p.detach().cpu().clone() for m in agent.modules().values() if isinstance(m, torch.nn.Module)
              for p in m.parameters()]
    # and the optimisers' moments, in parameter order
    params += [m.state[p][key].detach().cpu().clone() for m in agent.modules().values()
               if isinstance(m, torch.optim.Optimizer) for g in m.param_groups for p in g["params"]
               if p in m.state for key in ("exp_avg", "exp_avg_sq")]
    return [{k: float(v) for k, v in o.items()} for o in outs], params


def test_fused_adam_takes_the_plain_adam_step():
    torch.manual_seed(0)
    w = torch.nn.Parameter(torch.randn(8, 4))
    w_plain = torch.nn.Parameter(w.detach().clone())
    fused, plain = adam([w], 1e-2), torch.optim.Adam([w_plain], lr=1e-2, foreach=False)
    x = torch.randn(16, 8)
    for _ in range(5):
        for param, opt in ((w, fused), (w_plain, plain)):
            opt.zero_grad()
            (x @ param).pow(2).mean().backward()
            opt.step()
    assert not torch.equal(w_plain, torch.randn(8, 4))
    assert torch.allclose(w, w_plain, atol=1e-6)


def test_written_out_adam_takes_torchs_adam_step():
    """adam_step_ (the compiled update's optimiser) against torch's fused Adam, from the same state."""
    torch.manual_seed(0)
    ws = [torch.nn.Parameter(torch.randn(8, 4)), torch.nn.Parameter(torch.randn(4))]
    ws_out = [torch.nn.Parameter(w.detach().clone()) for w in ws]
    fused, written = adam(ws, 1e-2), adam(ws_out, 1e-2)
    init_adam_state(written)
    scratch = torch.zeros(2)
    x = torch.randn(16, 8)
    start = [w.detach().clone() for w in ws]
    for _ in range(5):
        fused.zero_grad()
        (x @ ws[0] + ws[1]).pow(2).mean().backward()
        fused.step()
        grads = torch.autograd.grad((x @ ws_out[0] + ws_out[1]).pow(2).mean(), ws_out)
        adam_step_(written, list(grads), scratch)
    for w, w_out, w0 in zip(ws, ws_out, start):
        assert not torch.allclose(w, w0, atol=1e-3)  # they moved
        assert torch.allclose(w, w_out, atol=1e-6)
    # the same state, so eager Adam can continue a compiled run from its checkpoint
    for w, w_out in zip(ws, ws_out):
        for key in ("step", "exp_avg", "exp_avg_sq"):
            assert torch.allclose(fused.state[w][key], written.state[w_out][key], atol=1e-6), key


def test_first_layer_on_a_shared_input_matches_matmul_broadcast():
    torch.manual_seed(0)
    layer = BatchedLinear(2, 6, 7)
    x = torch.randn(9, 6)
    out = layer(x)
    assert out.is_contiguous()
    assert torch.allclose(out, torch.matmul(x, layer.weight) + layer.bias, atol=1e-6)
    assert torch.allclose(layer(x, member=1)[0], x @ layer.weight[1] + layer.bias[1], atol=1e-6)


@pytest.mark.parametrize("trunk", ["separate", "shared"])
@pytest.mark.parametrize("squashed", [False, True])
def test_mode_runs_only_the_mean_net_and_matches_the_distribution(squashed, trunk):
    torch.manual_seed(0)
    pi = SquashedGaussianPolicy(OBS, ACT, 16, trunk) if squashed else ClippedNormalPolicy(OBS, ACT, 16, trunk=trunk)
    s = torch.randn(11, OBS)
    mean, _ = pi.distribution(s)
    assert torch.allclose(pi.mode(s), torch.tanh(mean) if squashed else mean, atol=1e-6)


@pytest.mark.parametrize("actor", [ClippedNormalPolicy(OBS, ACT, 32), SquashedGaussianPolicy(OBS, ACT, 32),
                                   SquashedGaussianPolicy(OBS, ACT, 32, trunk="shared"),
                                   DeterministicPolicy(OBS, ACT, 32)])
def test_numpy_evaluation_policy_matches_torch_mode(actor):
    s = np.random.default_rng(0).normal(size=(10, OBS)).astype(np.float32)
    with torch.no_grad():
        expected = actor.mode(torch.as_tensor(s)).numpy()
    got = actor.numpy_mode()(s)
    assert got.shape == (10, ACT) and np.abs(got).max() > 1e-3
    np.testing.assert_allclose(got, expected, atol=1e-5)
    # the copy is taken once: a later change of the weights does not leak into it
    with torch.no_grad():
        actor.net.layers[-1].bias.add_(1.0)
    assert not np.allclose(actor.numpy_mode()(s), got)


@pytest.mark.parametrize("trunk", ["separate", "shared"])
@pytest.mark.parametrize("squashed", [False, True])
def test_numpy_sampler_draws_what_torch_sample_draws(squashed, trunk, monkeypatch):
    torch.manual_seed(0)
    pi = SquashedGaussianPolicy(OBS, ACT, 32, trunk) if squashed else ClippedNormalPolicy(OBS, ACT, 32, trunk=trunk)
    with torch.no_grad():  # a std well inside (min_std, max_std)
        bias = pi.net.layers[-1].bias
        (bias[0, 0, ACT:] if trunk == "shared" else bias[1]).fill_(-0.5)
    s = np.random.default_rng(1).normal(size=(64, OBS)).astype(np.float32)
    got_a, got_logp = pi.numpy_sampler(np.random.default_rng(7))(s)
    noise = torch.as_tensor(np.random.default_rng(7).standard_normal((64, ACT), dtype=np.float32))
    monkeypatch.setattr(torch, "randn_like", lambda like: noise)  # sample() on the same noise
    with torch.no_grad():
        a, logp = pi.sample(torch.as_tensor(s))
    assert np.abs(got_a).max() <= 1.0 and np.ptp(got_logp) > 0.1
    np.testing.assert_allclose(got_a, a.numpy(), atol=1e-5)
    np.testing.assert_allclose(got_logp, logp.numpy(), atol=1e-4)


def test_deterministic_sampler_gives_the_mode_and_zero_logp():
    actor = DeterministicPolicy(OBS, ACT, 16)
    s = np.random.default_rng(0).normal(size=(4, OBS)).astype(np.float32)
    a, logp = actor.numpy_sampler(np.random.default_rng(0))(s)
    np.testing.assert_allclose(a, actor.numpy_mode()(s))
    assert logp.shape == (4,) and not logp.any()


def test_live_sampler_follows_the_optimiser_and_takes_one_state():
    torch.manual_seed(0)
    agent = AGENTS["sac"](Config(agent="sac", hidden=32), OBS, ACT)
    act = agent.behaviour_policy(np.random.default_rng(0))
    mode = agent.actor.numpy_mode(live=True)
    s = np.ones(OBS, dtype=np.float32)
    before = mode(s).copy()
    assert act(s).shape == (ACT,)
    agent.update(batches(1)[0], 0.0)
    after = mode(s)
    assert not np.allclose(before, after)
    with torch.no_grad():
        np.testing.assert_allclose(after, agent.actor.mode(torch.as_tensor(s)[None])[0].numpy(), atol=1e-5)


COMPILED = {"sac": {}, "td3": {}, "mave": {}, "sac-ref": {"agent": "sac", "policy": "squashed", "alpha_tuning": "auto"},
            "brac-v": {"agent": "brac", "brac_variant": "value"}}


def trained(settings: dict, mode: str, matmul: str = "mkl", hidden: int = 32):
    torch.manual_seed(0)
    with products.using(matmul):
        agent = AGENTS[settings["agent"]](Config(hidden=hidden, compile=mode, **settings), OBS, ACT)
        out = train(agent, batches(20))
    if mode == "default":
        assert agent.compiled_iteration is not None
    return out


def assert_same_training(eager, compiled):
    (eager_out, eager_params), (comp_out, comp_params) = eager, compiled
    assert any("actor_loss" in out for out in eager_out)
    for e, c in zip(eager_out, comp_out):
        assert e.keys() == c.keys()
        for key in e:
            assert c[key] == pytest.approx(e[key], rel=1e-4, abs=1e-5), key
    assert len(eager_params) == len(comp_params)
    # Adam moves a parameter by about lr (3e-4) whatever its gradient's size, so float rounding in a
    # near-zero gradient can move it by up to that; a third of one step is the tolerance
    for e, c in zip(eager_params, comp_params):
        assert torch.allclose(e, c, rtol=1e-4, atol=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(COMPILED))
def test_compiled_update_gives_the_eager_numbers(name):
    """The whole update compiled (about half a minute on CPU) against eager: 20 updates from one
    state on the same batches give the same losses and parameters (optimiser state included)."""
    settings = {"agent": name, **COMPILED[name]}
    eager = trained(settings, "off")
    assert_same_training(eager, trained(settings, "default"))
    torch.manual_seed(0)
    start = train(AGENTS[settings["agent"]](Config(hidden=32, **settings), OBS, ACT), [])[1]
    assert any(not torch.allclose(e, s) for e, s in zip(eager[1], start))  # it trained


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sac", "mave"])
def test_compiled_update_on_onednn_gives_the_eager_numbers(name, onednn_calls):
    """The compiled update with its products on oneDNN (inductor's post-grad pass, mave/products.py)
    against eager on MKL: the same losses and parameters within float32 rounding, every product of
    the update on oneDNN."""
    settings = {"agent": name, **COMPILED[name]}
    # 64 units: batch and width where `worth_swapping` takes oneDNN (the first layers stay MKL's)
    compiled = trained(settings, "default", "onednn", hidden=64)
    assert onednn_calls  # the products ran on oneDNN ...
    torch.compiler.reset()
    onednn_calls.clear()
    assert_same_training(trained(settings, "off", hidden=64), compiled)
    assert not onednn_calls  # ... and the MKL run's never did


cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")


@cuda
@pytest.mark.parametrize("algo", ["mave", "sac", "td3", "brac"])
@pytest.mark.parametrize("mode", ["off", "reduce-overhead"])
def test_cuda_update_makes_no_host_sync(algo, mode):
    torch.manual_seed(0)
    agent = AGENTS[algo](Config(agent=algo, hidden=32, device="cuda", compile=mode), OBS, ACT)
    data = [Batch(*(x.cuda() for x in b)) for b in batches(5)]
    for b in data[:3]:  # the first steps allocate Adam's state (and compile, record graphs)
        agent.update(b, 0.3)
    torch.cuda.synchronize()
    torch.cuda.set_sync_debug_mode("error")
    try:
        outs = [agent.update(b, 0.4) for b in data[3:]]
    finally:
        torch.cuda.set_sync_debug_mode("default")
    assert all(torch.isfinite(v).all() for out in outs for v in out.values())

"""The products' backends (mave/products.py): oneDNN's gradients are MKL's within float32 rounding on
the update's shapes, eager and compiled; a run records the backend it chose and keeps it when it resumes."""
import json
import time

import pytest
import torch

from mave import products
from mave.config import Config
from mave.loop import matmul_backend
from mave.nets import BatchedMLP, TwinCritic
from mave.policies import ClippedNormalPolicy


def values_and_grads(name: str, net, inputs: list[torch.Tensor], forward):
    with products.using(name):
        out = forward(net, *inputs)
        weights = torch.randn(out.shape, generator=torch.Generator().manual_seed(1))
        grads = torch.autograd.grad((out * weights).sum(), [*net.parameters(), *inputs], allow_unused=True)
    return out.detach(), grads


# the update's shapes: Hopper-v5's and Humanoid-v5's twin critics at Table 1's 256 units and batch 256
# (and the frozen critic the actor's loss differentiates at the action), the two-net policy, an
# MBPO-sized ensemble of 7 members
CASES = {
    "critic-hopper": (lambda: TwinCritic(11, 3, 256), [(256, 11), (256, 3)], lambda n, s, a: n(s, a)),
    "critic-humanoid": (lambda: TwinCritic(348, 17, 256), [(256, 348), (256, 17)], lambda n, s, a: n(s, a)),
    "critic-frozen": (lambda: TwinCritic(11, 3, 256), [(256, 11), (256, 3)],
                      lambda n, s, a: n(s.detach(), a, frozen=True)),
    "policy": (lambda: ClippedNormalPolicy(11, 3, 256), [(256, 11)], lambda n, s: torch.cat(n.distribution(s), -1)),
    "ensemble": (lambda: BatchedMLP(7, 14, 22, 200, depth=4), [(7, 256, 14)], lambda n, x: n(x)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_onednn_values_and_gradients_are_mkls_within_float32_rounding(case):
    make, shapes, forward = CASES[case]
    torch.manual_seed(0)
    net = make()
    inputs = [torch.randn(*shape, requires_grad=True) for shape in shapes]
    (mkl_out, mkl_grads), (dnn_out, dnn_grads) = (values_and_grads(n, net, inputs, forward) for n in products.BACKENDS)
    torch.testing.assert_close(dnn_out, mkl_out, rtol=1e-5, atol=1e-5)
    given = [(m, d) for m, d in zip(mkl_grads, dnn_grads) if m is not None or d is not None]
    # every weight and input (the frozen critic: its action alone, as the actor's loss takes it)
    assert len(given) == (1 if case == "critic-frozen" else len(list(net.parameters())) + len(inputs))
    for m, d in given:
        assert m is not None and d is not None
        scale = m.abs().max().clamp_min(1e-6)
        assert ((d - m).abs().max() / scale).item() < 1e-5
    assert products.backend() == "mkl"  # `using` gives the setting back (each test starts on MKL: conftest)


def test_onednn_product_is_not_mkls_by_accident():
    """The backend switch reaches the product: oneDNN's sums round differently from MKL's somewhere."""
    torch.manual_seed(0)
    x, w, b = torch.randn(2, 256, 256), torch.randn(2, 256, 256), torch.randn(2, 1, 256)
    with products.using("onednn"):
        dnn = products.baddbmm(b, x, w)
    assert not torch.equal(dnn, torch.baddbmm(b, x, w))
    torch.testing.assert_close(dnn, torch.baddbmm(b, x, w), rtol=1e-5, atol=1e-4)


def test_choose_takes_onednn_only_at_its_margin(monkeypatch):
    for rates, want in (({"mkl": 80.0, "onednn": 160.0}, "onednn"), ({"mkl": 80.0, "onednn": 90.0}, "mkl"),
                        ({"mkl": 150.0, "onednn": 140.0}, "mkl")):
        products.choose.cache_clear()
        monkeypatch.setattr(products, "product_rates", lambda *a, rates=rates, **k: rates)
        assert products.choose(2, 256, 256) == (want, rates)
    products.choose.cache_clear()


def test_product_rates_times_each_backend():
    rates = products.product_rates(2, 64, 64, 64, rounds=2, seconds=0.001)
    assert set(rates) == set(products.BACKENDS) and all(r > 0.1 for r in rates.values())


def test_product_rates_count_the_cpu_time_not_the_time_off_the_core(monkeypatch):
    """A run that shares its core is descheduled between its products: that time is not the
    backend's (every call here sleeps 10 ms, some 10 times its products' work)."""
    alone = products.product_rates(2, 256, 128, 128, names=("onednn",), rounds=3, seconds=0.004)["onednn"]
    plain = products.baddbmm

    def descheduled(b, x, w):
        time.sleep(0.01)
        return plain(b, x, w)
    monkeypatch.setattr(products, "baddbmm", descheduled)
    shared = products.product_rates(2, 256, 128, 128, names=("onednn",), rounds=3, seconds=0.004)["onednn"]
    assert shared > alone / 4, (shared, alone)  # on the wall clock about a twelfth


def test_a_run_keeps_its_backend_when_it_resumes(tmp_path):
    cfg = Config(matmul="onednn")
    assert matmul_backend(cfg, tmp_path, resuming=False) == {"backend": "onednn", "chosen_by": "config key matmul"}
    assert matmul_backend(Config(matmul="auto", device="cuda"), tmp_path, resuming=False)["backend"] == "mkl"
    # a run started before there was a choice ran on MKL, and resumes on it whatever the config says
    (tmp_path / "config.json").write_text(json.dumps({"config": {}}))
    assert matmul_backend(cfg, tmp_path, resuming=True)["backend"] == "mkl"
    (tmp_path / "config.json").write_text(json.dumps({"config": {}, "matmul": {"backend": "onednn"}}))
    assert matmul_backend(Config(matmul="mkl"), tmp_path, resuming=True)["backend"] == "onednn"


def test_a_compiled_run_may_take_onednn(tmp_path, monkeypatch):
    """`auto` times the products for a compiled run too, and `matmul=onednn` with compile on is a run."""
    from sweeps.spec import build_config
    cfg = build_config("sac", "Hopper-v5", 0, "paper")
    assert cfg.compile != "off" and cfg.matmul == "auto"
    products.choose.cache_clear()
    monkeypatch.setattr(products, "product_rates", lambda *a, **k: {"mkl": 80.0, "onednn": 160.0})
    assert matmul_backend(cfg, tmp_path, resuming=False)["backend"] == "onednn"
    products.choose.cache_clear()
    assert build_config("sac", "Hopper-v5", 0, "paper", overrides={"matmul": "onednn"}).matmul == "onednn"


def test_the_compiled_update_takes_torchs_gradients_and_onednns_products(onednn_calls):
    """Under oneDNN a compiled gradient is torch's formula (traced on torch's products, as the
    eager backend does), and inductor's post-grad pass then runs every product on oneDNN: the
    forward's and both of the backward's."""
    g = torch.Generator().manual_seed(0)  # shapes `worth_swapping` takes (64 rows, inputs and outputs)
    x, w, b = torch.randn(2, 64, 64, generator=g), torch.randn(2, 64, 64, generator=g), torch.randn(2, 1, 64, generator=g)
    weights = torch.randn(2, 64, 64, generator=g)

    def loss(w, x):
        return (products.baddbmm(b, x, w).relu() * weights).sum()
    want = torch.func.grad(loss, argnums=(0, 1))(w, x)
    for compiler in ("eager", "inductor"):  # eager: Dynamo's trace alone, no pass
        with products.using("onednn"):
            onednn_calls.clear()
            torch.compiler.reset()
            options = products.compile_options() if compiler == "inductor" else None
            got = torch.compile(torch.func.grad(loss, argnums=(0, 1)), fullgraph=True, backend=compiler,
                                options=options)(w, x)
        for m, d in zip(want, got):
            torch.testing.assert_close(d, m, rtol=1e-5, atol=1e-5)
        # two members: the forward, grad_x and grad_w, each a oneDNN linear per member
        assert len(onednn_calls) == (6 if compiler == "inductor" else 0)
    assert products.compile_options() == {}  # MKL: no pass


def test_the_pass_leaves_other_products_alone():
    """Only float32 CPU products with one bias row a member are swapped: a float64 bmm and a
    baddbmm with a full bias stay torch's (shapes `worth_swapping` takes, so only these rules keep them);
    the pass records each float32 product it saw."""
    graph = torch.fx.Graph()
    args = {}
    for name, shape, dtype in (("x", (2, 64, 64), torch.float64), ("w", (2, 64, 64), torch.float64),
                               ("bf", (2, 64, 64), torch.float32), ("xf", (2, 64, 64), torch.float32),
                               ("wf", (2, 64, 64), torch.float32), ("b1", (2, 1, 64), torch.float32)):
        args[name] = graph.placeholder(name)
        args[name].meta["val"] = torch.empty(shape, dtype=dtype)
    aten = torch.ops.aten
    kept = [graph.call_function(aten.bmm.default, (args["x"], args["w"])),
            graph.call_function(aten.baddbmm.default, (args["bf"], args["xf"], args["wf"]))]
    graph.call_function(aten.baddbmm.default, (args["b1"], args["xf"], args["wf"]))
    graph.output(tuple(graph.nodes)[-1])
    swap = products.OneDNNProducts()
    swap(graph)
    targets = [n.target for n in graph.nodes if n.op == "call_function"]
    assert targets == [kept[0].target, kept[1].target, torch.ops.mave.onednn_baddbmm.default]
    assert [(name, way) for name, _, way in swap.seen] == [("baddbmm", "onednn")]


def test_narrow_products_take_the_reordered_routes():
    """A head's few output columns (N <= NARROW) on wide operands go to MKL reordered: one column and
    several members one member at a time, else the operands swapped; one member's one column, and the
    wider and the small products, keep worth_swapping's choice."""
    t = lambda *shape: torch.empty(shape)  # noqa: E731
    assert products.route(t(2, 256, 256), t(2, 256, 1)) == "members"  # the twin critics' head
    assert products.route(t(2, 256, 256).transpose(1, 2), t(2, 256, 1)) == "members"  # its weight gradient
    assert products.route(t(1, 256, 256), t(1, 256, 1)) == "mkl"  # one member: MKL's GEMV already
    assert products.route(t(1, 256, 256), t(1, 256, 6)) == "transposed"  # the actor's two heads
    assert products.route(t(2, 256, 256), t(2, 3, 256).transpose(1, 2)) == "transposed"  # grad at the action
    assert products.route(t(1, 256, 256), t(1, 256, 34)) == "onednn"  # Humanoid-v5's heads: wide enough
    assert products.route(t(2, 256, 14), t(2, 14, 1)) == "mkl"  # few inputs
    assert products.route(t(2, 256, 256), t(2, 256, 256)) == "onednn"


@pytest.mark.parametrize("way", ["transposed", "members"])
def test_the_reordered_routes_compute_the_product(way):
    """Each route's product and product-plus-bias equal torch's within float32 rounding, on row-major
    operands and on a transposed one (a weight gradient's), laid out row-major as torch's are."""
    g = torch.Generator().manual_seed(0)
    bmm, baddbmm = products.ROUTES[way]["bmm"], products.ROUTES[way]["baddbmm"]
    for x in (torch.randn(2, 96, 80, generator=g), torch.randn(2, 80, 96, generator=g).transpose(1, 2)):
        w, b = torch.randn(2, 80, 3 if way == "transposed" else 1, generator=g), None
        b = torch.randn(2, 1, w.shape[2], generator=g)
        for got, want in ((bmm(x, w), torch.bmm(x, w)), (baddbmm(b, x, w), torch.baddbmm(b, x, w))):
            torch.testing.assert_close(got, want, rtol=1e-5, atol=1e-5)
            assert got.stride() == want.stride()


def test_a_compiled_sample_after_a_reordered_head_draws_eagers_numbers():
    """The two-net policy's heads (64 units, 2 actions: the transposed route) compiled under oneDNN's
    pass, then its reparameterised sample: the same action as eager, draw for draw. Without the routes'
    row-major result, inductor laid the heads' kernels out as the swapped operands and `randn_like` put
    the same draws at other entries (an action 1.75 away)."""
    torch.manual_seed(0)
    policy = ClippedNormalPolicy(5, 2, 64)
    s = torch.randn(64, 5)
    torch.manual_seed(3)
    want = policy.sample(s)[0]
    swap = products.OneDNNProducts()
    torch.compiler.reset()
    with products.using("onednn"), torch.no_grad(), torch._inductor.config.patch(force_disable_caches=True):
        sample = torch.compile(lambda s: policy.sample(s)[0], fullgraph=True, dynamic=False,
                               options={"post_grad_custom_post_pass": swap, "fallback_random": True})
        torch.manual_seed(3)
        got = sample(s)
    assert "transposed" in [way for *_, way in swap.seen]
    torch.testing.assert_close(got, want, rtol=1e-5, atol=1e-5)


def test_unknown_backend_is_refused():
    from mave.config import resolve
    from mave.errors import ConfigError
    with pytest.raises(ConfigError, match="matmul"):
        resolve({"matmul": "blas"})
    with pytest.raises(ValueError, match="unknown matmul backend"):
        products.use("blas")


def test_a_run_records_its_backend_in_config_json_and_its_log(tmp_path, capsys):
    from sweeps.cli import run_one
    folder = run_one("sac", "Pendulum-v1", 0, "smoke", 300, ["matmul=onednn", "warmup_steps=100"], tmp_path)
    meta = json.loads((folder / "config.json").read_text())
    assert meta["matmul"] == {"backend": "onednn", "chosen_by": "config key matmul"}
    assert "matmul: onednn (config key matmul)" in capsys.readouterr().out  # a sweep's run.log holds stdout
    products.choose.cache_clear()
    auto = run_one("sac", "Pendulum-v1", 1, "smoke", 300, ["warmup_steps=100", "compile=off"], tmp_path)
    chosen = json.loads((auto / "config.json").read_text())["matmul"]
    assert chosen["backend"] in products.BACKENDS and set(chosen["gflops"]) == set(products.BACKENDS)
    assert chosen["chosen_by"].startswith("timing")


def test_timing_the_products_leaves_torchs_random_state_alone():
    """A run times the products after it seeds torch, and only the first run of a shape in a process
    does (`choose` is cached): a draw from torch's generator there gave that run other nets."""
    state = torch.get_rng_state()
    products.product_rates(2, 16, 16, 16, rounds=1, seconds=0.0005)
    assert torch.equal(torch.get_rng_state(), state)


def test_the_first_run_of_a_process_equals_a_later_one(tmp_path):
    import csv
    from sweeps.cli import run_one
    products.choose.cache_clear()
    rows = []
    for name in ("first", "later"):
        folder = run_one("sac", "Pendulum-v1", 0, "smoke", 300, ["warmup_steps=100", "compile=off"], tmp_path / name)
        with open(folder / "eval.csv", newline="") as f:
            rows.append([{k: v for k, v in r.items() if k not in ("wall_time_s", "sps")} for r in csv.DictReader(f)])
    assert rows[0] == rows[1]

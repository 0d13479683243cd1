"""The matrix products of every net: MKL's batched GEMM or oneDNN's, in float32 either way.

On some CPUs MKL runs a float32 GEMM at half the core's width (an AMD EPYC of family 26 with
AVX-512: about 80 GFLOP/s at 256x256x256 on one core, where oneDNN inside the same torch reaches
about 160); on Intel it is at width. A run's config key `matmul` names the backend or, as `auto`,
lets `choose` time the run's own critic shape with each at the start (tens of milliseconds).
Both are IEEE float32 (oneDNN's default fp32 math mode: no bf16, no tf32 rounding), so they
differ in the order of their sums alone, in the last digits.

The eager update takes oneDNN through an autograd.Function of its own (`OneDNNAffine`). The compiled
update cannot: it takes its gradients with torch.func.grad, and torch 2.13's torch.compile drops an
autograd.Function's backward there and differentiates its forward's primitives (pytorch/pytorch#193279;
a custom op is refused under torch.func.grad outright). So compiled code traces torch's own
`baddbmm`/`bmm`, AOTAutograd differentiates them with torch's formulas, and only then, in inductor's
post-grad graph, `OneDNNProducts` puts each product of the forward and the backward on oneDNN (the
custom ops `mave::onednn_bmm`, `mave::onednn_baddbmm`): the gradients are torch's by construction,
and the products run at oneDNN's rate. The same pass puts a head's narrow products (1-12 output
columns), which both libraries run at a few GFLOP/s, on MKL reordered (`route`). `compile_options`
gives the compile that pass when the run chose oneDNN; under MKL the graph is torch's own.

The backend is one setting of the process, as torch's thread count is: a run sets it before it
builds its nets and compiles its update (`use`).
"""
from __future__ import annotations

import contextlib
import functools
import time

import torch
import torch._inductor.inductor_prims  # noqa: F401  (registers prims.inductor_force_stride_order)
from torch._prims_common import make_contiguous_strides_for
from torch._inductor.custom_graph_pass import CustomGraphPass, get_hash_for_files

BACKENDS = ("mkl", "onednn")
_backend = "mkl"  # the products' backend before any run chose one: what every run used before there was a choice


def backend() -> str:
    return _backend


def use(name: str) -> None:
    """Every later product runs on backend `name`."""
    global _backend
    if name not in BACKENDS:
        raise ValueError(f"unknown matmul backend '{name}'; choose one of: {', '.join(BACKENDS)}")
    _backend = name


@contextlib.contextmanager
def using(name: str):
    """Backend `name` inside the block, the one before it after (tests, benchmarks)."""
    before = _backend
    use(name)
    try:
        yield
    finally:
        use(before)


def _linear(x: torch.Tensor, weight_t: torch.Tensor, bias: torch.Tensor | None) -> torch.Tensor:
    """x @ weight_t^T (+ bias) by oneDNN on dense tensors: torch's own entry point, no layout conversion."""
    return torch.ops.mkldnn._linear_pointwise(x, weight_t, bias, "none", [], "")


def _members(x: torch.Tensor, w: torch.Tensor, b: torch.Tensor | None, view_ok: bool = False) -> torch.Tensor:
    """(b +) x @ w for E members by oneDNN: x (E, B, in), w (E, in, out), b (E, 1, out) or None.
    `view_ok`: one member's product is returned as oneDNN's own view of its output, not copied
    (autograd forbids that in an autograd.Function's output that a ReLU then changes in place)."""
    bias = [None if b is None else b[e, 0] for e in range(w.shape[0])]
    if view_ok and w.shape[0] == 1:  # the actor's nets: a 3-D input gives (1, B, out), no stack
        return _linear(x.contiguous(), w[0].t(), bias[0])
    return torch.stack([_linear(x[e].contiguous(), w[e].t(), bias[e]) for e in range(w.shape[0])])


# the compiled update's products, opaque to inductor (it calls them as it calls MKL's); no autograd:
# they enter the graph after AOTAutograd has differentiated it
@torch.library.custom_op("mave::onednn_bmm", mutates_args=())
def onednn_bmm(x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    return _members(x, w, None, view_ok=True)


@torch.library.custom_op("mave::onednn_baddbmm", mutates_args=())
def onednn_baddbmm(b: torch.Tensor, x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    return _members(x, w, b, view_ok=True)


@onednn_bmm.register_fake
def _(x, w):
    return x.new_empty(x.shape[0], x.shape[1], w.shape[2])


@onednn_baddbmm.register_fake
def _(b, x, w):
    return x.new_empty(x.shape[0], x.shape[1], w.shape[2])


LARGE = 64  # rows and inner dimension from which oneDNN's product pays for its call (about 20 us more than MKL's)
NARROW = 12  # output columns up to which MKL runs a product faster with its operands swapped (`transposed_bmm`)


def worth_swapping(x: torch.Tensor, w: torch.Tensor) -> bool:
    """Whether oneDNN runs x @ w (x (E, M, K), w (E, K, N)) faster than MKL, by its shape: measured on
    an AMD EPYC of family 26 at Table 1's sizes, oneDNN loses where M or K is small (a first layer's
    11-17 inputs, the products that take a gradient from a 3-17 wide head) and, where N is small, on
    operands that are not row-major (a transposed operand is copied first); it wins the rest, about
    1.9x on the 256-wide layers."""
    _, m, k = x.shape
    n = w.shape[-1]
    row_major = x.stride(-1) == 1 and w.stride(-1) == 1
    return m >= LARGE and k >= LARGE and (n >= LARGE or row_major)


def _row_major(y: torch.Tensor) -> torch.Tensor:
    """y laid out row-major, as the product it replaces was: inductor may otherwise give the kernels
    after it the layout of its transposed operands, and a `randn_like` of a tensor laid out otherwise
    puts the same draws at other entries (the compiled update draws eager's numbers)."""
    return torch.ops.prims.inductor_force_stride_order(y, make_contiguous_strides_for(y.shape))


def transposed_bmm(x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """x @ w as (w^T x^T)^T, on MKL."""
    return _row_major(torch.bmm(w.transpose(1, 2), x.transpose(1, 2)).transpose(1, 2))


def transposed_baddbmm(b: torch.Tensor, x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """b + x @ w as (b^T + w^T x^T)^T, on MKL."""
    return _row_major(torch.baddbmm(b.transpose(1, 2), w.transpose(1, 2), x.transpose(1, 2)).transpose(1, 2))


def members_bmm(x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """x @ w one member at a time, on MKL."""
    return _row_major(torch.cat([torch.bmm(x[e:e + 1], w[e:e + 1]) for e in range(x.shape[0])]))


def members_baddbmm(b: torch.Tensor, x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """b + x @ w one member at a time, on MKL."""
    return _row_major(torch.cat([torch.baddbmm(b[e:e + 1], x[e:e + 1], w[e:e + 1]) for e in range(x.shape[0])]))


# how the compiled update under oneDNN runs each product: route -> {product: its function}
ROUTES = {"mkl": {"bmm": torch.bmm, "baddbmm": torch.baddbmm},
          "onednn": {"bmm": onednn_bmm, "baddbmm": onednn_baddbmm},
          "transposed": {"bmm": transposed_bmm, "baddbmm": transposed_baddbmm},
          "members": {"bmm": members_bmm, "baddbmm": members_baddbmm}}


def route(x: torch.Tensor, w: torch.Tensor) -> str:
    """The route of x @ w (x (E, M, K), w (E, K, N)) in a compiled update under oneDNN, by its shape.
    Measured on an AMD EPYC of family 26: MKL's batched product with few columns (a head's N = 1-12)
    runs at 1-6 GFLOP/s, and 2-20x faster either with the operands swapped, so that the few columns
    are rows, or, for one column and several members, one member at a time (a GEMV each); elsewhere
    oneDNN where `worth_swapping` says, MKL as it is otherwise."""
    members, m, k = x.shape
    n = w.shape[-1]
    if m >= LARGE and k >= LARGE and n <= NARROW:
        if n == 1:
            return "members" if members > 1 else "mkl"
        return "transposed"
    return "onednn" if worth_swapping(x, w) else "mkl"


def _inline(graph: torch.fx.Graph, node: torch.fx.Node, fn) -> torch.fx.Node:
    """fn(*node.args), traced to aten ops on the args' fake values, in the graph before node."""
    from torch._guards import detect_fake_mode
    from torch._inductor.decomposition import select_decomp_table
    from torch.fx.experimental.proxy_tensor import make_fx
    values = [a.meta["val"] for a in node.args]
    mode = detect_fake_mode(values)  # inductor's graphs hold fake values; a hand-built one may hold real
    with mode or contextlib.nullcontext():  # inductor's decompositions: the aten ops its lowerings take
        traced = make_fx(fn, decomposition_table=select_decomp_table(),
                         tracing_mode="real" if mode else "fake")(*values)
    env = dict(zip([n for n in traced.graph.nodes if n.op == "placeholder"], node.args))
    with graph.inserting_before(node):
        for n in traced.graph.nodes:
            if n.op == "call_function":
                env[n] = graph.node_copy(n, lambda a: env[a])
            elif n.op == "output":
                return env[n.args[0]]


class OneDNNProducts(CustomGraphPass):
    """Inductor's post-grad pass: every float32 CPU `bmm`, and every `baddbmm` whose bias is one row
    a member with beta = alpha = 1 (what `baddbmm` below traces), takes the route `route` gives it: its
    oneDNN op, MKL's product on swapped operands or one member at a time, or MKL's as it was. `seen`
    keeps every float32 product's name, operand (shape, stride) pairs and route, for `bench.products`
    to time the update's own set."""

    def __init__(self):
        super().__init__()
        self.seen: list[tuple[str, tuple, str]] = []

    def __call__(self, graph: torch.fx.Graph) -> None:
        aten = torch.ops.aten
        for node in list(graph.nodes):
            if node.op != "call_function" or node.target not in (aten.bmm.default, aten.baddbmm.default) or node.kwargs:
                continue
            values = [a.meta.get("val") for a in node.args]
            if not all(isinstance(v, torch.Tensor) and v.dtype == torch.float32 and v.device.type == "cpu"
                       for v in values):
                continue
            if node.target is aten.baddbmm.default and values[0].shape[1] != 1:
                continue
            operands = tuple((tuple(v.shape), v.stride()) for v in values)
            name = node.target.__name__.split(".")[0]
            way = route(*values[-2:])
            self.seen.append((name, operands, way))
            if way != "mkl":  # MKL's as it is: the node stays
                node.replace_all_uses_with(_inline(graph, node, ROUTES[way][name]))
                graph.erase_node(node)

    def uuid(self):
        """Inductor's cache key for the pass: this file's text."""
        return get_hash_for_files((__file__,))


def compile_options() -> dict:
    """Inductor options for an update compiled under the chosen backend: oneDNN's pass, or none."""
    return {"post_grad_custom_post_pass": OneDNNProducts()} if _backend == "onednn" else {}


class OneDNNAffine(torch.autograd.Function):
    """b + x @ w for E members by oneDNN, forward and backward: x (E, B, in), w (E, in, out), b (E, 1, out)."""

    @staticmethod
    def forward(b, x, w):
        return _members(x, w, b)

    @staticmethod
    def setup_context(ctx, inputs, output):
        _, x, w = inputs
        ctx.save_for_backward(x, w)

    @staticmethod
    def backward(ctx, grad):
        """grad_b: the batch's sum of grad; grad_x = grad w^T; grad_w = x^T grad. Like baddbmm's, it
        needs the inputs alone, so the ReLU after a layer may work in place."""
        x, w = ctx.saved_tensors
        grad_b = grad.sum(1, keepdim=True)
        grad_x = _members(grad, w.transpose(1, 2), None)
        grad_w = _members(x.transpose(1, 2), grad, None)
        return grad_b, grad_x, grad_w


def _onednn_now() -> bool:
    """oneDNN's autograd.Function where it was chosen, but never in code torch.compile traces: there its
    backward would be dropped; the compiled update gets oneDNN from `OneDNNProducts` instead."""
    return _backend == "onednn" and not torch.compiler.is_compiling()


def baddbmm(b: torch.Tensor, x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """b + x @ w for E members on the chosen backend: x (E, B, in), w (E, in, out), b (E, 1, out)."""
    return OneDNNAffine.apply(b, x, w) if _onednn_now() else torch.baddbmm(b, x, w)


def bmm(x: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """x @ w for E members on the chosen backend, outside autograd (inside a backward of our own)."""
    return _members(x, w, None) if _onednn_now() else torch.bmm(x, w)


# CPU time, not wall time: a process that shares its core (a run started beside a test suite or a
# second sweep) is descheduled for milliseconds at a time, and on the wall clock its choice flipped
# from run to run (AuthenticAMD-26 beside two sweeps: oneDNN 30-63 GFLOP/s against MKL 28-60)
clock = time.process_time


def best_seconds(run, names, rounds: int, reps: dict[str, int] | None = None) -> dict[str, float]:
    """Seconds of one `run(name)` for each of `names` on `clock`: the best of `rounds` timings of
    `reps[name]` calls (one where not given), after one untimed call (oneDNN builds its kernels at
    the first call of a shape), the names taking turns so that a change in the machine's load falls on all."""
    def timed(name: str) -> float:
        n = (reps or {}).get(name, 1)
        start = clock()
        for _ in range(n):
            run(name)
        return max(clock() - start, 1e-9) / n
    for name in names:
        run(name)
    best = {name: float("inf") for name in names}
    for _ in range(rounds):
        for name in names:
            best[name] = min(best[name], timed(name))
    return best


def product_rates(members: int, batch: int, fan_in: int, fan_out: int, names=BACKENDS,
                  rounds: int = 5, seconds: float = 0.005) -> dict[str, float]:
    """GFLOP/s of one layer's forward and backward products, (members, batch, fan_in) by
    (members, fan_in, fan_out), on each backend of `names`: the best of `rounds` timings of about
    `seconds` each of the process's CPU time, the backends taking turns (`best_seconds`)."""
    # from a generator of its own: a run times this after it seeds torch, and only its process's
    # first run of a shape does (`choose` is cached), so a draw here would change that run's nets
    gen = torch.Generator().manual_seed(0)
    x = torch.randn(members, batch, fan_in, generator=gen).requires_grad_()
    w = torch.randn(members, fan_in, fan_out, generator=gen).requires_grad_()
    b = torch.randn(members, 1, fan_out, generator=gen).requires_grad_()
    g = torch.randn(members, batch, fan_out, generator=gen)

    def run(name: str) -> None:
        with using(name):
            torch.autograd.grad(baddbmm(b, x, w), (x, w, b), g)
    once = best_seconds(run, names, rounds=1)
    best = best_seconds(run, names, rounds, {name: max(1, int(seconds / once[name])) for name in names})
    flops = 3 * 2 * members * batch * fan_in * fan_out  # forward, grad_x, grad_w
    return {name: flops / best[name] / 1e9 for name in names}


MARGIN = 1.2  # oneDNN only where it is clearly faster: where the two are level (Intel), MKL stays, whatever the noise


@functools.cache
def choose(members: int, batch: int, hidden: int) -> tuple[str, dict[str, float]]:
    """The backend for a run whose largest product is its twin critics' hidden layer, (members,
    batch, hidden) by (members, hidden, hidden): oneDNN where it runs that at MARGIN times MKL's
    rate or more, else MKL; and each one's GFLOP/s. Timed once a process for each shape, so the runs
    of one process (a sweep's worker, a test) agree on it."""
    rates = {name: round(rate, 1) for name, rate in product_rates(members, batch, hidden, hidden).items()}
    return ("onednn" if rates["onednn"] >= MARGIN * rates["mkl"] else "mkl"), rates

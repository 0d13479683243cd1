"""`python -m bench.products`: the CPU's float32 product rate on each backend (mave/products.py), per CPU
kind, into docs/BENCHMARKS.json and the page's products table: the limit a throughput row runs against.

One layer's forward and backward products (forward, grad_x, grad_w) on one thread, at the square
256 shape and at the twin critics' hidden layer of Table 1 (2 members, batch 256, 256 units). The
same measurement as a run's `matmul=auto` choice, longer. Then the update's own products: every
product of `sac-ref`'s compiled update (forward and backward, as inductor's post-grad graph holds
them, with their shapes and strides), timed as one set all on MKL, all on oneDNN, and as the
compiled update runs them under oneDNN (each by the route the pass gives it), so a
reader sees the rate the update gets against the best single backend's. `make bench` runs it too; on its
own it needs a quiet core (pause any sweep: its runs resume from their checkpoints).
"""
from __future__ import annotations

import datetime
import json
import sys
from pathlib import Path

from mave.runlog import atomic_write, cpu_kind, cpu_words

UPDATES = [("sac-ref", "Hopper-v5"), ("sac-ref", "Humanoid-v5")]
SHAPES = {"256x256 by 256x256": (1, 256, 256, 256), "critic hidden layer: 2 x (256x256 by 256x256)": (2, 256, 256, 256)}
START, END = "<!-- bench-products:start -->", "<!-- bench-products:end -->"
ROOT = Path(__file__).resolve().parent.parent


def measure_products() -> dict:
    import torch

    from mave import products
    torch.set_num_threads(1)
    rates = {name: {b: round(r, 1) for b, r in products.product_rates(*shape, rounds=10, seconds=0.05).items()}
             for name, shape in SHAPES.items()}
    chosen = products.choose(*SHAPES["critic hidden layer: 2 x (256x256 by 256x256)"][:3])[0]
    updates = [{"algo": algo, "env": env, "chosen": chosen, **update_rates(update_products(algo, env))}
               for algo, env in UPDATES]
    return {"cpu_kind": cpu_kind(), "cpu": cpu_words(), "date": str(datetime.date.today()), "rates": rates,
            "updates": updates}


def update_products(algo: str, env: str) -> list[tuple[str, tuple, str]]:
    """The products of `algo`'s compiled update on `env`: the post-grad pass's record of a short run
    compiled on oneDNN (inductor's caches off, so the pass runs), each with its route (mave/products.py)."""
    import tempfile

    import torch

    from baselines.registry import make_run

    from .throughput import bench_config
    with tempfile.TemporaryDirectory(prefix="mave-products-") as tmp, \
            torch._inductor.config.patch(force_disable_caches=True):
        trainer = make_run(bench_config(algo, env, 200, 100, {"matmul": "onednn"}), Path(tmp))
        trainer.run()
        return trainer.agent.compile_options["post_grad_custom_post_pass"].seen


def update_rates(seen: list[tuple[str, tuple, str]], rounds: int = 10) -> dict[str, float]:
    """GFLOP/s of one update's set of products all on MKL (`bmm`/`baddbmm`), all on the oneDNN ops,
    and by the routes the pass chose (`update`), on operands of the graph's shapes and strides."""
    import torch

    from mave.products import ROUTES, best_seconds
    gen = torch.Generator().manual_seed(0)

    def operand(shape, stride):  # a stride of 0 (the first layer's expanded input) shares its rows
        size = 1 + sum((n - 1) * st for n, st in zip(shape, stride))
        return torch.randn(size, generator=gen).as_strided(shape, stride)
    calls = [(op, [operand(*o) for o in operands], way) for op, operands, way in seen]
    ways = ("mkl", "onednn", "update")  # all on one backend, or each product by its route
    flops = sum(2 * x.shape[0] * x.shape[1] * x.shape[2] * w.shape[2] for _, (*_, x, w), _ in calls)

    def run(name: str) -> None:
        for op, args, way in calls:
            ROUTES[way if name == "update" else name][op](*args)
    best = best_seconds(run, ways, rounds)
    return {name: round(flops / best[name] / 1e9, 1) for name in ways} | {
        "products": len(calls), "swapped": sum(way == "onednn" for *_, way in calls),
        "reordered": sum(way not in ("mkl", "onednn") for *_, way in calls), "mflop": round(flops / 1e6, 1)}


def merged(record: dict, found: dict) -> dict:
    """The record with this kind's product rates in place of the ones measured before on the same kind."""
    kept = [m for m in record.get("products", []) if m["cpu_kind"] != found["cpu_kind"]]
    return {**record, "products": kept + [found]}


def render(measured: list[dict]) -> str:
    from mave.products import BACKENDS
    lines = [START, "", "GFLOP/s of one layer's float32 forward and backward products on one pinned core "
             "(`python -m bench.products`), per CPU kind and backend; a run's `matmul=auto` takes oneDNN "
             "for its update, eager or compiled, where it is at least 1.2x MKL on the critic's shape (mave/products.py).", "",
             "| CPU kind | CPU | shape | " + " | ".join(BACKENDS) + " | measured |",
             "|---|---|---|" + "---:|" * len(BACKENDS) + "---|"]
    for m in sorted(measured, key=lambda m: m["cpu_kind"]):
        for shape, rates in m["rates"].items():
            lines.append(f"| {m['cpu_kind']} | {m['cpu']} | {shape} | "
                         + " | ".join(f"{rates[b]:.0f}" for b in BACKENDS) + f" | {m['date']} |")
    lines += ["", "Every product of one compiled update (forward and backward, the shapes and strides of "
              "inductor's post-grad graph), timed as one set: all on MKL, all on oneDNN, and as the update "
              "runs them under `matmul=auto`'s choice (made on the critic's shape above; under oneDNN each "
              "product by the route `route` gives it: oneDNN, MKL's on swapped operands or one member at a "
              "time (reordered), or MKL's as it is). Asked: the update's rate at least 80% "
              "of the better backend's on the same set.", "",
              "| CPU kind | update | products (on oneDNN, reordered) | MFLOP | mkl | onednn | auto takes | the update | "
              "of the better | |", "|---|---|---:|---:|---:|---:|---|---:|---:|---|"]
    for m in sorted(measured, key=lambda m: m["cpu_kind"]):
        for u in m.get("updates", []):
            runs = u["update"] if u["chosen"] == "onednn" else u["mkl"]
            share = runs / max(u["mkl"], u["onednn"])
            # a record made before the reordered routes has no count of them
            routed = f"{u['swapped']}, {u['reordered']}" if "reordered" in u else f"{u['swapped']}"
            routed = routed if u["chosen"] == "onednn" else "0"
            lines.append(f"| {m['cpu_kind']} | `{u['algo']}` {u['env']} | {u['products']} ({routed}) | "
                         f"{u['mflop']:.0f} | {u['mkl']:.0f} | {u['onednn']:.0f} | {u['chosen']} | {runs:.0f} | "
                         f"{share:.0%} | {'met' if share >= 0.8 else '**not met**'} |")
    return "\n".join(lines + ["", END])


def main(argv: list[str] | None = None) -> None:
    from .report import write
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else ROOT / "docs" / "BENCHMARKS.md"
    record_path = out.with_suffix(".json")
    record = merged(json.loads(record_path.read_text()) if record_path.exists() else {}, measure_products())
    write(out, (render(record["products"]), START, END))
    atomic_write(record_path, json.dumps(record, indent=1) + "\n")
    print(render(record["products"]))


if __name__ == "__main__":
    main()

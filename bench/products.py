"""`python -m bench.products`: the CPU's float32 product rate on each backend (mave/products.py), per CPU
kind, into docs/BENCHMARKS.json and the page's products table: the limit a throughput row runs against.

One layer's forward and backward products (forward, grad_x, grad_w) on one thread, at the square
256 shape and at the twin critics' hidden layer of Table 1 (2 members, batch 256, 256 units). The
same measurement as a run's `matmul=auto` choice, longer. `make bench` runs it too; on its own it
needs a quiet core (pause any sweep: its runs resume from their checkpoints).
"""
from __future__ import annotations

import datetime
import json
import sys
from pathlib import Path

from mave.runlog import atomic_write, cpu_kind, cpu_words

SHAPES = {"256x256 by 256x256": (1, 256, 256, 256), "critic hidden layer: 2 x (256x256 by 256x256)": (2, 256, 256, 256)}
START, END = "<!-- bench-products:start -->", "<!-- bench-products:end -->"
ROOT = Path(__file__).resolve().parent.parent


def measure_products() -> dict:
    import torch

    from mave import products
    torch.set_num_threads(1)
    rates = {name: {b: round(r, 1) for b, r in products.product_rates(*shape, rounds=10, seconds=0.05).items()}
             for name, shape in SHAPES.items()}
    return {"cpu_kind": cpu_kind(), "cpu": cpu_words(), "date": str(datetime.date.today()), "rates": rates}


def merged(record: dict, found: dict) -> dict:
    """The record with this kind's product rates in place of the ones measured before on the same kind."""
    kept = [m for m in record.get("products", []) if m["cpu_kind"] != found["cpu_kind"]]
    return {**record, "products": kept + [found]}


def render(measured: list[dict]) -> str:
    from mave.products import BACKENDS
    lines = [START, "", "GFLOP/s of one layer's float32 forward and backward products on one pinned core "
             "(`python -m bench.products`), per CPU kind and backend; a run's `matmul=auto` takes oneDNN "
             "for its eager update where it is at least 1.2x MKL on the critic's shape (mave/products.py).", "",
             "| CPU kind | CPU | shape | " + " | ".join(BACKENDS) + " | measured |",
             "|---|---|---|" + "---:|" * len(BACKENDS) + "---|"]
    for m in sorted(measured, key=lambda m: m["cpu_kind"]):
        for shape, rates in m["rates"].items():
            lines.append(f"| {m['cpu_kind']} | {m['cpu']} | {shape} | "
                         + " | ".join(f"{rates[b]:.0f}" for b in BACKENDS) + f" | {m['date']} |")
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

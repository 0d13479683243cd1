"""Speed changes leave the numbers alone: short runs give the eval.csv values recorded before them.

tests/data/numbers/<cpu kind>/ holds the value columns (not wall_time_s or sps) of two short runs:
`sac` with its compiled update and `mave` eager, Hopper-v5, seed 0, small nets. A run is a pure
function of its config and seed on one kind of CPU, but the BLAS kernels, and so the last digits,
depend on the CPU's vendor, family and instruction set: a kind is those three
(`GenuineIntel-6-AVX512`), each kind has numbers of its own, and the test is skipped on a kind
without them (config.json's `versions.cpu_kind` names the kind that trained a run). The Intel
numbers were made by the code before the speed changes (the buffer's NumPy row writes and
index_select gathers, the update's loss copies only under CUDA graphs); each AMD kind's by the code
after them, at a commit where the numbers of the kinds recorded before still matched. To record a
new kind at such a commit: `python tests/test_numbers.py --record` (and `--record onednn` for the
runs on oneDNN's products, mave/products.py, where that backend is the faster); either records the
runs a kind has no file for and leaves the recorded ones alone.
"""
import csv
import sys
import tempfile
from pathlib import Path

import pytest

from mave.runlog import COLUMNS, cpu_fields, cpu_kind

DATA = Path(__file__).resolve().parent / "data" / "numbers"
# the products on MKL, as every run before there was a choice (mave/products.py); a kind whose
# updates `auto` puts on oneDNN has those runs' numbers too, in <kind>/onednn/: the eager update
# (oneDNN's autograd.Function) and the compiled one (torch's gradients, oneDNN's products)
RUNS = {"sac": ("sac", {"matmul": "mkl"}), "mave-eager": ("mave", {"compile": "off", "matmul": "mkl"})}
ONEDNN_RUNS = {"sac": ("sac", {"matmul": "onednn"}), "mave-eager": ("mave", {"compile": "off", "matmul": "onednn"})}
UNTIMED = [c for c in COLUMNS if c not in ("wall_time_s", "sps")]


def rows(path: Path, keys: list[str] | None = None) -> list[dict]:
    with open(path, newline="") as f:
        found = list(csv.DictReader(f))
    return [{k: row[k] for k in (keys or row)} for row in found]


def short_run(name: str, folder: Path, runs: dict = RUNS) -> list[dict]:
    """The untimed eval.csv columns of the short run `name` of `runs` trained into folder."""
    from baselines.registry import make_run
    from sweeps.spec import build_config

    algo, sets = runs[name]
    cfg = build_config(algo, "Hopper-v5", seed=0, profile="paper", steps=1500,
                       overrides={"warmup_steps": 500, "eval_interval": 500, "checkpoint_every": 100000,
                                  "eval_episodes": 2, "qbias_episodes": 1, "hidden": 64, "batch_size": 64, **sets})
    make_run(cfg, folder).run()
    return rows(folder / "eval.csv", UNTIMED)


KIND = cpu_kind()


def test_cpu_kind_reads_vendor_and_family():
    info = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 25\nmodel\t\t: 17\nmodel name\t: AMD EPYC\n"
    assert cpu_kind(cpu_fields(info)).startswith("AuthenticAMD-25-")
    assert cpu_kind(cpu_fields("")).startswith("unknown-unknown-")
    two = info + "\nprocessor\t: 1\nvendor_id\t: GenuineIntel\ncpu family\t: 6\n"
    assert cpu_kind(cpu_fields(two)).startswith("AuthenticAMD-25-")  # the first processor's fields


def test_every_recorded_kind_holds_both_runs():
    kinds = [d for d in DATA.iterdir() if d.is_dir()]
    assert kinds
    for kind in kinds:
        assert sorted(p.stem for p in kind.glob("*.csv")) == sorted(RUNS), kind
        assert all(list(r) == UNTIMED for name in RUNS for r in rows(kind / f"{name}.csv")), kind


@pytest.mark.slow
@pytest.mark.skipif(not (DATA / KIND).is_dir(), reason=f"no numbers recorded for this CPU kind ({KIND})")
@pytest.mark.parametrize("name", sorted(RUNS))
def test_short_run_gives_the_recorded_numbers(name, tmp_path):
    expected = rows(DATA / KIND / f"{name}.csv")
    got = short_run(name, tmp_path)
    assert len(got) == 3 and got[-1]["critic_loss"]  # it trained
    assert got == expected


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ONEDNN_RUNS))
def test_short_run_on_onednn_gives_the_recorded_numbers(name, tmp_path):
    path = DATA / KIND / "onednn" / f"{name}.csv"
    if not path.exists():
        pytest.skip(f"no oneDNN numbers of {name} recorded for this CPU kind ({KIND})")
    expected = rows(path)
    got = short_run(name, tmp_path, ONEDNN_RUNS)
    assert got == expected
    assert got != rows(DATA / KIND / f"{name}.csv")  # the products ran on oneDNN, not on MKL


if __name__ == "__main__":
    out = DATA / KIND
    if sys.argv[1:] == ["--record", "onednn"]:  # a kind's oneDNN numbers, beside its MKL ones
        out, runs = out / "onednn", ONEDNN_RUNS
    elif sys.argv[1:] == ["--record"]:
        runs = RUNS
    else:
        sys.exit("usage: python tests/test_numbers.py --record [onednn]")
    missing = [name for name in sorted(runs) if not (out / f"{name}.csv").exists()]
    if not missing:
        sys.exit(f"error: {out} holds every run already; numbers of a kind are recorded once")
    found = {name: short_run(name, Path(tempfile.mkdtemp()), runs) for name in missing}
    out.mkdir(parents=True, exist_ok=True)
    for name, got in found.items():
        with open(out / f"{name}.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, UNTIMED, lineterminator="\n")
            writer.writeheader()
            writer.writerows(got)
    print(f"recorded {out}")

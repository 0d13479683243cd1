"""Speed changes leave the numbers alone: short runs give the eval.csv values recorded before them.

tests/data/numbers/ holds the value columns (not wall_time_s or sps) of two short runs made by the
code before the speed changes (the buffer's NumPy row writes and index_select gathers, the update's
loss copies only under CUDA graphs): `sac` with its compiled update and `mave` eager, Hopper-v5,
seed 0, small nets. A run is a pure function of its config and seed, so on the same kind of CPU the
values must match to the last digit; MKL picks its kernels by instruction set, so on a CPU without
AVX-512 the test is skipped rather than failed.
"""
import csv
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data" / "numbers"
RUNS = {"sac": ("sac", {}), "mave-eager": ("mave", {"compile": "off"})}


def avx512() -> bool:
    try:
        return " avx512f " in Path("/proc/cpuinfo").read_text().replace("\n", " ")
    except OSError:
        return False


def rows(path: Path, keys: list[str] | None = None) -> list[dict]:
    with open(path, newline="") as f:
        found = list(csv.DictReader(f))
    return [{k: row[k] for k in (keys or row)} for row in found]


@pytest.mark.slow
@pytest.mark.skipif(not avx512(), reason="the recorded numbers come from an AVX-512 CPU's MKL kernels")
@pytest.mark.parametrize("name", sorted(RUNS))
def test_short_run_gives_the_recorded_numbers(name, tmp_path):
    from baselines.registry import make_run
    from sweeps.spec import build_config

    algo, sets = RUNS[name]
    cfg = build_config(algo, "Hopper-v5", seed=0, profile="paper", steps=1500,
                       overrides={"warmup_steps": 500, "eval_interval": 500, "checkpoint_every": 100000,
                                  "eval_episodes": 2, "qbias_episodes": 1, "hidden": 64, "batch_size": 64, **sets})
    make_run(cfg, tmp_path).run()
    expected = rows(DATA / f"{name}.csv")
    got = rows(tmp_path / "eval.csv", list(expected[0]))
    assert len(got) == 3 and got[-1]["critic_loss"]  # it trained
    assert got == expected

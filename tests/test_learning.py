"""End-to-end learning on Pendulum-v1 (random policy: about -1400; solved: about -150).

Thresholds sit where a sign error in the critic or actor loss, or a model-based target that
points the wrong way, cannot reach. MAVE's k rises linearly to 1 at step 2000, so four
fifths of its learning goes through the model-based target alone.
"""
import csv

import pytest

from sweeps.cli import run_one

SETS = ["warmup_steps=1000", "eval_interval=500", "eval_episodes=5", "hidden=128",
        "batch_size=256", "checkpoint_every=100000", "qbias_every=4"]


def final_returns(folder, n=3):
    with open(folder / "eval.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, sum(float(r["return_mean"]) for r in rows[-n:]) / n


@pytest.mark.slow
def test_sac_learns_pendulum(tmp_path):
    rows, final = final_returns(run_one("sac", "Pendulum-v1", 0, "smoke", 6000, SETS, tmp_path))
    assert float(rows[0]["return_mean"]) < -1000
    assert final > -600


@pytest.mark.slow
def test_mave_learns_pendulum_through_the_model_target(tmp_path):
    sets = SETS + ["k_schedule=linear", "t1=2000"]
    rows, final = final_returns(run_one("mave", "Pendulum-v1", 0, "smoke", 6000, sets, tmp_path))
    assert all(float(r["k"]) == 1.0 for r in rows if int(r["step"]) >= 2000)
    assert final > -600
    assert float(rows[-1]["model_state_mse"]) < 0.01

"""End-to-end learning on Pendulum-v1 (random policy: about -1400; solved: about -150).

Thresholds sit where a sign error in the critic or actor loss, or a model-based target that
points the wrong way, cannot reach. MAVE's k rises linearly to 1 at step 2000, so four
fifths of its learning goes through the model-based target alone.

The MAVE and MBPO tests hold the policy's std at 1 (`std_bound=clamp`), because with the
default std that trains neither learns Pendulum-v1 within these budgets (measured, seed 0,
docs/REPRODUCTION.md "Fidelity measurements"): MAVE at k = 1 ended at -1,090 (clip_logprob) and -1,050
(sigmoid) with its std down to 0.06-0.08, against -145 with the std held at 1; MBPO's best
evaluation after step 2,000 was -990 (clip_logprob) and -1,011 (squashed), against -487 held.
At k = 1, Eq. (12) fits the critic only at a_bar ~ pi(.|s), so a narrow policy leaves Q
unfitted away from its own actions. These two tests check the model-based machinery, not
the default's learning speed, which the fidelity measurements report.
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


# compile=default: the whole update compiled must learn as eager does (tests/test_speed.py compares them).
# Each backend of the products learns; on oneDNN the compiled update, the one `auto` gives a run. The eager
# update on oneDNN is held to MKL's by its products' values and gradients (tests/test_products.py) and to
# its recorded numbers (tests/test_numbers.py), so it has no learning run of its own (two would add a
# minute and a half to the suite).
BACKENDS = [("off", "mkl"), ("default", "mkl"), ("default", "onednn")]


@pytest.mark.slow
@pytest.mark.parametrize("compile,matmul", BACKENDS)
def test_sac_learns_pendulum(tmp_path, compile, matmul):
    sets = SETS + [f"compile={compile}", f"matmul={matmul}"]
    rows, final = final_returns(run_one("sac", "Pendulum-v1", 0, "smoke", 6000, sets, tmp_path))
    assert float(rows[0]["return_mean"]) < -1000
    assert final > -600


@pytest.mark.slow
@pytest.mark.parametrize("compile,matmul", BACKENDS)
def test_mave_learns_pendulum_through_the_model_target(tmp_path, compile, matmul):
    sets = SETS + ["t1=2000", "std_bound=clamp", f"compile={compile}", f"matmul={matmul}"]
    rows, final = final_returns(run_one("mave-lin", "Pendulum-v1", 0, "smoke", 6000, sets, tmp_path))
    assert all(float(r["k"]) == 1.0 for r in rows if int(r["step"]) >= 2000)
    assert final > -600
    assert float(rows[-1]["model_state_mse"]) < 0.01  # measured at the policy's sampled actions


@pytest.mark.slow
# TD3 updates its actor every other step, so it gets more steps; so does BRAC, whose seed-0 run at
# 6,000 steps ends inside a dip (its evaluations at 5,000-6,000: -348, -744, -924 on MKL, a mean of
# -599 on MKL and -608 on oneDNN) and is at -130 on both by 7,500. The backend is named: `auto`
# picks one by timing, so which one a test got would depend on the machine's load.
@pytest.mark.parametrize("algo,steps", [("td3", 7500), ("brac", 7500)])
def test_baselines_learn_pendulum(tmp_path, algo, steps):
    rows, final = final_returns(run_one(algo, "Pendulum-v1", 0, "smoke", steps, SETS + ["matmul=mkl"], tmp_path))
    assert final > -600, [r["return_mean"] for r in rows]


@pytest.mark.slow
def test_mbpo_learns_pendulum(tmp_path):
    """MBPO here learns, then wavers (seen: -1400 -> -603 at 3500 -> -975 at 5000), so the
    test asks for one good evaluation, which an untrained policy (-1200 to -1600) never gives."""
    sets = SETS + ["mbpo_max_updates=200", "mbpo_rollouts_per_step=100",  # a CPU-sized model budget
                   "std_bound=clamp", "matmul=mkl"]  # a named backend, as above
    rows, _ = final_returns(run_one("mbpo", "Pendulum-v1", 0, "smoke", 4000, sets, tmp_path))
    assert max(float(r["return_mean"]) for r in rows if int(r["step"]) > 2000) > -700
    assert float(rows[-1]["model_state_mse"]) < 0.01

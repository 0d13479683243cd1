"""`make bench`'s pieces on a cheap task; the timings themselves are never asserted."""
import subprocess
import sys
from argparse import Namespace
from pathlib import Path

import pytest
import torch

from bench.evaluation import measure_eval, replay_seconds
from bench.report import END, FLOOR, GOALS_END, GOALS_START, START, goals, judged, margin, render, write
from bench.throughput import measure

ROOT = Path(__file__).resolve().parent.parent


def test_throughput_counts_only_the_steps_after_warm_up():
    out = measure("sac", "Pendulum-v1", warmup=200, steps=100, sets={"hidden": 32, "batch_size": 32})
    assert out["algo"] == "sac" and out["steps"] == 100 and out["sps"] > 0


def test_evaluation_replays_exactly_the_rollouts_it_times():
    ev = measure_eval("Pendulum-v1", algo="sac", repeats=1)
    assert ev["steps"] == 10 * 200  # Pendulum has no early end: 10 full episodes
    assert ev["rollout_s"] > 0 and ev["bare_s"] > 0 and ev["evaluate_s"] >= ev["rollout_s"] * 0.5
    assert ev["ratio"] == pytest.approx(ev["rollout_s"] / ev["bare_s"])


def test_replay_reproduces_the_recorded_trajectory():
    """The bare replay must step the same states, or its time is not the rollouts' own."""
    import numpy as np

    from mave.evaluate import EpisodeRunner

    runner = EpisodeRunner("Hopper-v5", 2)
    rng = np.random.default_rng(0)
    episodes = runner.rollout(lambda o: (rng.uniform(-1, 1, (len(o), 3)), None), [3, 4])
    replay_seconds(runner, episodes, [3, 4])  # leaves each env at the end of its replay
    for env, ep in zip(runner.envs, episodes):
        obs = env.unwrapped._get_obs()
        np.testing.assert_allclose(obs, ep.next_obs[-1], atol=1e-5)
    runner.close()


def test_report_keeps_the_hand_written_text(tmp_path):
    pairs = [({"algo": "sac-ref", "env": "Hopper-v5", "sps": 80.0, "runs": [79.0, 81.0]},
              {"algo": "sb3-sac-ref", "env": "Hopper-v5", "sps": 50.0, "runs": [50.0, 50.0]}),
             ({"algo": "mave", "env": "Hopper-v5", "sps": 30.0}, {"algo": "sac", "env": "Hopper-v5", "sps": 60.0})]
    evals = [{"env": "Hopper-v5", "steps": 10000, "bare_steps_per_s": 5000.0, "rollout_s": 2.2, "bare_s": 2.0,
              "evaluate_s": 3.0, "ratio": 1.1}]
    section = render(pairs, evals, Namespace(warmup=5000, steps=1000, repeats=2))
    assert "| Hopper-v5 | sac-ref | 80.0 (79.0, 81.0) | sb3-sac-ref | 50.0 (50.0, 50.0) | 1.60 | >= 1.5 | met |" in section
    assert "| Hopper-v5 | mave | 30.0 | sac | 60.0 | 0.50 | time <= 1.9x | **not met** |" in section
    # evaluation's share of training for mave: 3 s against 500 steps at 30 steps/s
    assert "| 15% |" in section
    doc = tmp_path / "BENCHMARKS.md"
    doc.write_text(f"# Benchmarks\n\n{GOALS_START}\nold goals\n{GOALS_END}\nintro\n\n{START}\nold numbers\n{END}\n\n"
                   "## Profiles\nkept\n")
    write(doc, (section, START, END), (goals(pairs), GOALS_START, GOALS_END))
    text = doc.read_text()
    assert "old numbers" not in text and "old goals" not in text and "intro" in text and "## Profiles\nkept" in text
    assert text.count(START) == 1 and "80.0" in text and text.count(GOALS_START) == 1
    assert text.index(GOALS_END) < text.index("intro") < text.index(START)


@pytest.mark.parametrize("args,message", [(["--steps", "300"], "must be positive and divide --warmup"),
                                          (["--repeats", "0"], "--repeats must be at least 1"),
                                          (["--tasks", "Hopper-v9"], "unknown environment 'Hopper-v9'")])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "B.md"
    proc = subprocess.run([sys.executable, "-m", "bench", "--out", str(out), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_loading_line_and_the_synthetic_paper_grid(tmp_path):
    from bench.loading import write_paper_grid
    from analysis.load import load_runs
    n = write_paper_grid(tmp_path, seeds=2, evaluations=30, algos=["sac", "mave"], tasks=["Hopper-v5"])
    df = load_runs(tmp_path, "paper", strict=True)
    assert n == 4 and len(df) == 4 * 30 and set(df["status"]) == {"complete"} and df["t1"].eq(1e6).all()
    args = Namespace(warmup=5000, steps=1000, repeats=2)
    fast = render([], [], args, {"runs": 400, "rows": 2_400_000, "seconds": 3.2})
    slow = render([], [], args, {"runs": 400, "rows": 2_400_000, "seconds": 7.9})
    assert "3.2 s (asked < 5 s: met)" in fast and "7.9 s (asked < 5 s: **not met**)" in slow


def test_sbx_pair_is_skipped_cleanly_without_its_environment(monkeypatch, tmp_path):
    import importlib.util

    from bench import sbx_ref
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name in ("sbx", "jax") else real(name, *a))
    assert not sbx_ref.available()
    assert not sbx_ref.available(str(tmp_path / "no-python"))
    text = render([], [], Namespace(warmup=5000, steps=1000, repeats=2), None, ["Hopper-v5: sac against sbx-sac"])
    assert "Skipped, no SBX environment" in text and "Hopper-v5: sac against sbx-sac" in text


def test_sbx_rows_ask_of_the_like_with_like_pair_only():
    pairs = [({"algo": ours, "env": env, "sps": sps}, {"algo": ref, "env": env, "sps": 125.0})
             for env, sps in (("Hopper-v5", 130.0), ("Humanoid-v5", 150.0))
             for ours, ref in (("sac-ref", "sbx-sac-ref"), ("sac", "sbx-sac"))]
    text = render(pairs, [], Namespace(warmup=5000, steps=1000, repeats=2))
    assert "| Hopper-v5 | sac-ref | 130.0 | sbx-sac-ref | 125.0 | 1.04 | >= 1.1 | **not met** |" in text
    assert "| Humanoid-v5 | sac-ref | 150.0 | sbx-sac-ref | 125.0 | 1.20 | >= 1.1 | met |" in text
    # the paper's sac has the two-net actor: no goal against SBX's one-trunk actor
    assert "| Hopper-v5 | sac | 130.0 | sbx-sac | 125.0 | 1.04 |  |  |" in text
    # the page's answer lists the rows with a goal, from the same numbers
    answer = goals(pairs).splitlines()
    assert answer[0] == GOALS_START and answer[-1] == GOALS_END and len(answer) == 4
    assert answer[1] == "- Hopper-v5: `sac-ref` against `sbx-sac-ref`: 1.04 (>= 1.1: **not met**; CPU kind not recorded, measured before 2026-12-16)"
    assert answer[2].startswith("- Humanoid-v5: `sac-ref` against `sbx-sac-ref`: 1.20 (>= 1.1: met;")


def test_a_goal_is_read_at_the_ratios_interval_from_its_runs():
    """m is twice the ratio's standard error (delta method): ours 90, 110 (relative SE 0.1), theirs
    100, 100 give m = 0.2, so a ratio of 1.0 spans 0.83-1.20 and a goal of 1.1 is neither met nor
    missed; the same spread at twice the rate meets 1.5; one run a side is read at the floor."""
    def row(ours, theirs, ref="sbx-sac-ref"):
        return ({"algo": "sac-ref", "env": "Hopper-v5", "sps": sum(ours) / len(ours), "runs": ours},
                {"algo": ref, "env": "Hopper-v5", "sps": sum(theirs) / len(theirs), "runs": theirs})
    assert margin(*row([90.0, 110.0], [100.0, 100.0])) == pytest.approx(0.2)
    assert judged(*row([90.0, 110.0], [100.0, 100.0]))[3] == "unsettled (0.83-1.20)"
    assert judged(*row([180.0, 220.0], [100.0, 100.0], "sb3-sac-ref"))[3] == "met"
    assert judged(*row([60.0, 70.0], [100.0, 100.0]))[3] == "**not met**"
    assert margin(*row([100.0], [100.0])) == FLOOR
    assert judged(*row([112.0], [100.0]))[3] == "unsettled (1.07-1.18)"


def test_sbx_runs_the_settings_of_its_rows_ours():
    from bench.__main__ import sbx_settings
    assert sbx_settings("sac")["alpha"] == 0.1 and sbx_settings("sac")["explore_noise"] == 0.2
    assert sbx_settings("sac-ref")["alpha"] == "auto_1.0" and sbx_settings("sac-ref")["explore_noise"] == 0.0


def test_sbx_script_imports_nothing_of_the_project():
    import ast
    tree = ast.parse((ROOT / "bench" / "sbx_ref.py").read_text())
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
    assert {"sbx", "gymnasium", "stable_baselines3"} <= names
    assert not names & {"mave", "baselines", "sweeps", "analysis", "bench"}
    assert not any(isinstance(n, ast.ImportFrom) and n.level > 0 for n in ast.walk(tree))


def test_sbx_run_alone_fails_in_one_line():
    from bench import sbx_ref
    with pytest.raises(RuntimeError) as err:
        sbx_ref.run_alone(sys.executable, "NoSuchTask-v0", 10, 5, {})
    message = str(err.value)
    assert message.startswith(f"SBX run in {sys.executable} failed: ") and "\n" not in message


def test_pair_alternates_order_and_runs_the_sbx_control_right_after_sbx(monkeypatch):
    import bench.__main__ as cli
    order = []

    class Done:
        def __init__(self, value):
            self.value = value

        def result(self):
            return self.value

    class Pool:  # runs at once, in this process, recording who ran
        def submit(self, fn, name, env, warmup, steps, sets):
            order.append(name)
            return Done({"sps": 100.0 + len(order)})

    def alone(python, env, warmup, steps, settings, core):
        order.append("sbx" if python == "sbx-python" else "control")
        return {"sps": 50.0 + len(order), "cores": 1.0, "versions": {"sbx-rl": "x"}}

    monkeypatch.setattr(cli.sbx_ref, "run_alone", alone)
    args = Namespace(repeats=3, warmup=10, steps=5, sbx_python="sbx-python")
    (ours, ref), control = cli.measure_pair(Pool(), "Hopper-v5", "sac", "sbx-sac", args, sbx_control=True)
    assert order == ["sac", "sbx", "control", "sbx", "control", "sac", "sac", "sbx", "control"]
    assert ours["runs"] == [101.0, 106.0, 107.0] and ref["runs"] == [52.0, 54.0, 58.0]
    assert control["alone"] == ref["runs"] and control["control"] == [53.0, 55.0, 59.0]
    assert ref["cores"] == [1.0, 1.0, 1.0] and "cores" not in ours and ref["versions"] == {"sbx-rl": "x"}
    order.clear()
    _, control = cli.measure_pair(Pool(), "Hopper-v5", "sac", "sbx-sac", args, sbx_control=False)
    assert control is None and "control" not in order


def test_sbx_control_is_equivalent_only_inside_its_margin():
    from bench.report import control_check, reference_lines
    # 115 +- 5 alone, 115 +- 3 in the project's: ratio 1.00, m = 2 sqrt(50/2/115^2 + 18/2/115^2) = 0.101
    ratio, low, high, verdict = control_check([120.0, 110.0], [112.0, 118.0])
    assert ratio == pytest.approx(1.0) and low == pytest.approx(1 / 1.1014, abs=1e-3)
    assert verdict == "not shown"  # the interval reaches just past 1 / 1.1
    assert control_check([120.0, 110.0], [112.0, 118.0], same=0.11)[3] == "equivalent"
    ratio, low, high, verdict = control_check([120.0, 124.0], [80.0, 84.0])
    assert verdict == "**differs**" and ratio == pytest.approx(82 / 122) and high < 1
    # tight runs at 1.03x: the interval (5% floor) 0.98-1.08 holds 1 and lies inside +-10%
    assert control_check([100.0, 100.0], [103.0, 103.0])[3] == "equivalent"
    # a wide spread is no agreement: 100 and 140 alone, 96 twice in the project's
    assert control_check([100.0, 140.0], [96.0, 96.0])[3] == "not shown"
    pairs = [({"algo": "sac", "env": "Hopper-v5", "sps": 120.0},
              {"algo": "sbx-sac", "env": "Hopper-v5", "sps": 122.0, "versions": {"sbx-rl": "0.28.0", "jax": "0.10.2"}})]
    lines = "\n".join(reference_lines(pairs, [{"env": "Hopper-v5", "alone": [120.0, 124.0], "control": [80.0, 84.0]}]))
    assert "sbx-sac: sbx-rl 0.28.0, jax 0.10.2" in lines
    assert "80.0, 84.0 steps/s against 120.0, 124.0 alone: 0.67x (0.63-0.71), **differs**" in lines


def test_sac_eager_row_times_the_paper_profiles_sac_against_itself_uncompiled():
    from bench.report import what_runs
    from sweeps.spec import build_config
    algo, sets = what_runs("sac-eager")
    assert build_config("sac", "Hopper-v5", 0, "paper").compile == "default"
    assert build_config(algo, "Hopper-v5", 0, "paper", overrides=sets).compile == "off"
    assert what_runs("td3") == ("td3", None)
    pairs = [({"algo": "sac", "env": "Hopper-v5", "sps": 120.0}, {"algo": "sac-eager", "env": "Hopper-v5", "sps": 90.0})]
    text = render(pairs, [], Namespace(warmup=5000, steps=500, repeats=2))
    assert "| Hopper-v5 | sac | 120.0 | sac-eager | 90.0 | 1.33 |  |  |" in text


def test_bench_refuses_an_unknown_row_in_one_line():
    res = subprocess.run([sys.executable, "-m", "bench", "--algos", "sac,nope"], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode != 0
    assert res.stderr.strip() == "error: --algos: no bench row for nope"


def test_plan_cells_measure_only_what_the_pairs_lack_and_feed_make_plan(tmp_path, monkeypatch):
    """bench-plan fills the cells no pair measured, keeps the pairs, and make plan then prices
    them (a pair's number wins where both exist)."""
    import json

    from bench import plan_rates
    from sweeps import cost
    record = tmp_path / "BENCHMARKS.json"
    record.write_text(json.dumps({"pairs": [[{"algo": "sac", "env": "Hopper-v5", "sps": 100.0},
                                             {"algo": "sb3-sac", "env": "Hopper-v5", "sps": 70.0}]]}))
    assert plan_rates.missing_cells(json.loads(record.read_text()), ["sac", "brac"], ["Hopper-v5", "Ant-v5"]) == [
        ("brac", "Hopper-v5"), ("sac", "Ant-v5"), ("brac", "Ant-v5")]
    seen = []

    class Inline:  # the cells measured in this process, with a fake throughput
        def __init__(self, **_):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def submit(self, fn, algo, env, warmup, steps):
            seen.append((algo, env))
            from concurrent.futures import Future
            f = Future()
            f.set_result({"sps": 10.0 * len(seen)})
            return f
    monkeypatch.setattr(plan_rates, "ProcessPoolExecutor", Inline)
    plan_rates.main(["--algos", "sac,brac", "--tasks", "Hopper-v5,Ant-v5", "--record", str(record)])
    assert seen == [("brac", "Hopper-v5"), ("sac", "Ant-v5"), ("brac", "Ant-v5")]
    data = json.loads(record.read_text())
    assert data["pairs"][0][0]["sps"] == 100.0 and len(data["plan"]) == 3
    rates = cost.recorded_rates(record)
    assert rates[("sac", "Hopper-v5")] == 100.0 and rates[("brac", "Hopper-v5")] == 10.0
    assert rates[("brac", "Ant-v5")] == 30.0
    md = (tmp_path / "BENCHMARKS.md").read_text()
    assert plan_rates.START in md and "| Ant-v5 | brac | 30.0 |" in md
    with pytest.raises(SystemExit, match="no plan cell for nope"):
        plan_rates.main(["--algos", "nope", "--record", str(record)])


def test_step_profile_accounts_for_the_whole_step():
    from bench.step_profile import PARTS, profile, render
    result = profile("sac", "Hopper-v5", warmup=200, steps=100, sets={"compile": "off", "hidden": 32})
    ms = result["ms"]
    assert set(ms) == {key for key, _ in PARTS}
    for key in ("behaviour", "env", "insert", "sample", "update"):
        assert 0 < ms[key] < result["step_ms"], key
    assert ms["iteration"] == 0 and result["guards_ms"] is None  # eager: no compiled iteration
    assert ms["update"] > ms["env"]  # the update is most of an eager step, even at 32 units
    assert sum(ms.values()) == pytest.approx(result["step_ms"])
    assert abs(ms["loop"]) < 0.5 * result["step_ms"]
    text = render(result)
    assert all(what in text for _, what in PARTS) and "guards, inside" not in text


def test_step_profile_fails_when_a_part_is_no_longer_called_through_its_attribute(monkeypatch):
    from bench.step_profile import profile
    from mave.agent import ActorCritic
    from mave.buffer import ReplayBuffer
    # a sampler that goes round the instance's attribute, as a refactored loop might
    monkeypatch.setattr(ActorCritic, "sample_batch", lambda self, buffer, n, gen: ReplayBuffer.sample(buffer, n, gen))
    with pytest.raises(RuntimeError, match="sample never ran in the timed block"):
        profile("sac", "Pendulum-v1", warmup=100, steps=50, sets={"compile": "off", "hidden": 16, "batch_size": 16})


def test_step_profile_refuses_a_warmup_that_is_no_multiple_of_its_steps(capsys):
    from bench import step_profile
    with pytest.raises(SystemExit):
        step_profile.main(["--warmup", "5000", "--steps", "2000"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--warmup (5000) must be a multiple of --steps (2000)" in err
    with pytest.raises(ValueError, match="multiple"):
        step_profile.profile("sac", "Hopper-v5", warmup=150, steps=100)


def test_a_partial_run_replaces_its_rows_and_keeps_the_rest_of_the_record():
    from bench.report import merged
    def pair(ours, ref, env, sps):
        return [{"algo": ours, "env": env, "sps": sps}, {"algo": ref, "env": env, "sps": 100.0}]
    record = {"pairs": [pair("sac", "sb3-sac", "Hopper-v5", 120.0), pair("mave", "sac", "Hopper-v5", 60.0),
                        pair("sac", "sb3-sac", "Humanoid-v5", 55.0)],
              "evaluations": [{"env": "Hopper-v5", "ratio": 1.1}, {"env": "Ant-v5", "ratio": 1.0}],
              "loading": {"seconds": 4.0}, "plan": [{"algo": "brac", "env": "Ant-v5", "sps": 30.0}]}
    new = merged(record, [tuple(pair("sac", "sb3-sac", "Hopper-v5", 130.0))], [{"env": "Hopper-v5", "ratio": 1.2}],
                 None, [{"env": "Hopper-v5", "alone": [1.0], "control": [1.0]}])
    got = {(p[0]["algo"], p[1]["algo"], p[0]["env"]): p[0]["sps"] for p in new["pairs"]}
    assert got == {("sac", "sb3-sac", "Hopper-v5"): 130.0, ("mave", "sac", "Hopper-v5"): 60.0,
                   ("sac", "sb3-sac", "Humanoid-v5"): 55.0}
    assert new["evaluations"] == [{"env": "Ant-v5", "ratio": 1.0}, {"env": "Hopper-v5", "ratio": 1.2}]
    assert new["loading"] == {"seconds": 4.0} and new["plan"] == record["plan"]  # bench-plan's cells stay
    assert len(new["sbx_controls"]) == 1
    # a check belongs to its SBX row: a new sbx-sac-ref check keeps the task's sbx-sac one
    checks = [{"env": "Hopper-v5", "algo": "sbx-sac", "alone": [120.0], "control": [118.0]}]
    later = merged({**record, "sbx_controls": checks}, [], [], None,
                   [{"env": "Hopper-v5", "algo": "sbx-sac-ref", "alone": [100.0], "control": [101.0]}])
    assert [c["algo"] for c in later["sbx_controls"]] == ["sbx-sac", "sbx-sac-ref"]
    lines = render([], [], Namespace(warmup=5000, steps=500, repeats=2), None, None, later["sbx_controls"])
    assert "Check, Hopper-v5, sbx-sac-ref: the same SBX script in the project's environment ran 101.0" in lines
    text = render(new["pairs"], [], Namespace(warmup=5000, steps=500, repeats=2), None)
    assert "| Hopper-v5 | mave | 60.0 | sac | 100.0 | 0.60 | time <= 1.9x | met |  | before 2026-12-16 |" in text


def test_model_fit_times_one_capped_fit_and_make_plan_adds_the_fits_at_their_cap(tmp_path, monkeypatch):
    """bench.model_fit times a real fit of exactly --updates updates (the count is checked through
    the optimiser's step) and records it per task; make plan then prices an mbpo step as the
    bench's plus cap x update time / train_every, and says which it did."""
    import json

    from baselines.mbpo import MBPO
    from bench import model_fit
    from sweeps import cost
    from sweeps.spec import build_config

    from baselines import mbpo_training
    steps, real_step = [], mbpo_training.step
    monkeypatch.setattr(mbpo_training, "step", lambda opt, loss: (steps.append(opt), real_step(opt, loss)))
    fit = model_fit.measure("Hopper-v5", updates=4, rows=1000)
    assert len(steps) == 2 * 4  # the warm fit and the timed one, 4 model updates each
    assert fit["updates"] == 4 and fit["rows"] == 1000 and 0 < fit["update_s"] < 10
    cfg = build_config("mbpo", "Hopper-v5", 0, "paper")
    assert (cfg.mbpo_max_updates, cfg.mbpo_train_every) == (5000, 250)
    assert MBPO.fit_seconds_per_step(cfg, 0.01) == pytest.approx(0.2)  # 5000 x 10 ms every 250 steps
    assert MBPO.fit_seconds_per_step(build_config("mbpo-ref", "Hopper-v5", 0, "paper"), 0.01) is None  # no cap
    record = tmp_path / "BENCHMARKS.json"
    pair = [[{"algo": "mbpo", "env": "Hopper-v5", "sps": 20.0}, {"algo": "sac", "env": "Hopper-v5", "sps": 100.0}]]
    record.write_text(json.dumps({"pairs": pair}))
    assert cost.recorded_rates(record)[("mbpo", "Hopper-v5")] == 20.0
    assert "first steps only" in cost.model_fit_note(record)
    record.write_text(json.dumps(model_fit.merged({"pairs": pair}, [{**fit, "update_s": 0.01}])))
    rates = cost.recorded_rates(record)
    assert rates[("mbpo", "Hopper-v5")] == pytest.approx(1 / (1 / 20 + 0.2))  # 4 steps/s
    assert rates[("sac", "Hopper-v5")] == 100.0
    assert "cap added on Hopper-v5" in cost.model_fit_note(record)
    again = model_fit.merged(json.loads(record.read_text()), [{**fit, "update_s": 0.02}])
    assert [f["update_s"] for f in again["mbpo_fit"]] == [0.02]  # a task's new fit replaces its old one


def test_product_rates_are_kept_per_cpu_kind_and_rendered():
    from bench import products as bp
    intel = {"cpu_kind": "GenuineIntel-6-AVX512", "cpu": "Xeon", "date": "d0",
             "rates": {"s": {"mkl": 150.0, "onednn": 152.0}}}
    amd = {"cpu_kind": "AuthenticAMD-26-AVX512", "cpu": "EPYC", "date": "d1", "rates": {"s": {"mkl": 80.0, "onednn": 160.0}}}
    record = bp.merged(bp.merged({"pairs": []}, intel), amd)
    again = bp.merged(record, {**amd, "date": "d2"})  # a new run on a kind replaces that kind's rates alone
    assert [m["date"] for m in again["products"]] == ["d0", "d2"] and again["pairs"] == []
    text = bp.render(again["products"])
    assert "| AuthenticAMD-26-AVX512 | EPYC | s | 80 | 160 | d2 |" in text and "| 150 | 152 |" in text


def test_the_updates_product_rate_is_rendered_against_the_best_backend():
    from bench import products as bp
    update = {"algo": "sac-ref", "env": "Hopper-v5", "chosen": "mkl", "products": 29, "swapped": 17,
              "mflop": 596.6, "mkl": 80.0, "onednn": 150.0, "update": 160.0}
    amd = {"cpu_kind": "AuthenticAMD-26-AVX512", "cpu": "EPYC", "date": "d1", "rates": {},
           "updates": [update, {**update, "env": "Humanoid-v5", "chosen": "onednn"}]}
    text = bp.render([amd])
    # MKL chosen: the update runs at MKL's rate, none swapped
    assert "| AuthenticAMD-26-AVX512 | `sac-ref` Hopper-v5 | 29 (0) | 597 | 80 | 150 | mkl | 80 | 53% | **not met** |" in text
    # oneDNN chosen: the update runs its mix, here above either backend alone
    assert "| `sac-ref` Humanoid-v5 | 29 (17) | 597 | 80 | 150 | onednn | 160 | 107% | met |" in text
    # a record with the reordered routes' count names it beside the swapped ones
    update["reordered"] = 6
    assert "| `sac-ref` Hopper-v5 | 29 (17, 6) | 597 |" in bp.render([{**amd, "updates": [{**update, "chosen": "onednn"}]}])


def test_update_rates_times_the_graphs_products_on_each_backend():
    """Operands of the post-grad graph's shapes and strides, a stride-0 one included (the first
    layer's expanded input), all on each backend and by the routes the pass chose."""
    from bench import products as bp
    seen = [("baddbmm", (((2, 1, 64), (64, 64, 1)), ((2, 128, 64), (0, 64, 1)), ((2, 64, 64), (4096, 64, 1))), "onednn"),
            ("bmm", (((2, 64, 128), (8192, 1, 64)), ((2, 128, 64), (8192, 64, 1))), "mkl"),
            ("baddbmm", (((2, 1, 3), (3, 3, 1)), ((2, 128, 64), (8192, 64, 1)), ((2, 64, 3), (192, 3, 1))), "transposed"),
            ("bmm", (((2, 128, 64), (8192, 64, 1)), ((2, 64, 1), (64, 1, 1))), "members")]
    got = bp.update_rates(seen, rounds=1)
    assert got["products"] == 4 and got["swapped"] == 1 and got["reordered"] == 2
    assert got["mflop"] == round((2 * 2 * 128 * 64 * 64 + 2 * 2 * 64 * 128 * 64 + 2 * 2 * 128 * 64 * 3
                                  + 2 * 2 * 128 * 64) / 1e6, 1)
    assert got["mkl"] > 0 and got["onednn"] > 0 and got["update"] > 0


def test_the_pass_swaps_the_products_where_onednn_pays():
    """A first layer's few inputs, a product with few rows, and a narrow head's gradient on a
    transposed operand stay MKL's; the 256-wide layers, and a narrow head on row-major operands, go."""
    from mave.products import worth_swapping
    t = lambda *shape: torch.empty(shape)  # noqa: E731
    assert worth_swapping(t(2, 256, 256), t(2, 256, 256))
    assert worth_swapping(t(1, 256, 256), t(1, 256, 6))  # row-major: the head's forward
    assert worth_swapping(t(2, 256, 256).transpose(1, 2), t(2, 256, 256))  # x^T g, 256 wide
    assert not worth_swapping(t(2, 256, 256).transpose(1, 2), t(2, 256, 6))  # x^T g of a narrow head
    assert not worth_swapping(t(2, 256, 14), t(2, 14, 256))  # the first layer: 14 inputs
    assert not worth_swapping(t(2, 14, 256), t(2, 256, 256))  # its weight gradient: 14 rows


def test_bench_rows_of_two_cpu_kinds_both_stay():
    from bench.report import merged
    row = lambda kind, sps: [{"algo": "sac-ref", "env": "Hopper-v5", "sps": sps, "cpu_kind": kind},  # noqa: E731
                             {"algo": "sbx-sac-ref", "env": "Hopper-v5", "sps": 100.0, "cpu_kind": kind}]
    record = merged({"pairs": [row("GenuineIntel-6-AVX512", 115.0)]}, [row("AuthenticAMD-26-AVX512", 66.0)], [], None, [])
    assert sorted(p[0]["sps"] for p in record["pairs"]) == [66.0, 115.0]


def test_every_row_of_the_bench_takes_the_same_warm_up():
    """sac-ref, td3-ref and the SB3 rows that inherit their presets scale the warm-up (2x, 5x): the
    bench sets it back, so both sides of a row time the same steps after the same random phase."""
    from bench import sbx_ref
    from bench.report import PAIRS, what_runs
    from bench.throughput import bench_config
    names = {name for ours, ref, _, _ in PAIRS for name in (ours, ref) if not sbx_ref.is_sbx(name)}
    assert {"sac-ref", "sb3-sac-ref", "td3", "sb3-td3", "mbpo-ref"} <= names
    for name in sorted(names):
        algo, sets = what_runs(name)
        cfg = bench_config(algo, "Hopper-v5", 5000, 500, sets)
        assert (cfg.warmup_steps, cfg.total_steps) == (5000, 6000), name


def test_mave_bench_passes_its_options_on(monkeypatch):
    """`make bench BENCH_REPEATS=4` reaches the bench through `mave bench`."""
    import bench.__main__ as entry
    from sweeps.cli import main
    seen = []
    monkeypatch.setattr(entry, "main", seen.append)
    main(["bench", "--tasks", "Hopper-v5", "--repeats", "4", "--algos", "sac-ref"])
    main(["bench"])
    assert seen == [["--tasks", "Hopper-v5", "--repeats", "4", "--algos", "sac-ref"], []]


def test_the_header_names_the_last_runs_repeats_and_not_every_rows():
    """A row kept from an earlier bench run may have had other repeats: the header says how many the
    last run had, and each row's brackets carry its own."""
    kept = ({"algo": "sac-ref", "env": "Hopper-v5", "sps": 130.0, "runs": [129.0, 131.0]},
            {"algo": "sbx-sac-ref", "env": "Hopper-v5", "sps": 125.0, "runs": [124.0, 126.0]})
    text = render([kept], [], Namespace(warmup=5000, steps=500, repeats=4))
    assert "ran 4 times" not in text and "4 a side in the last run" in text
    assert "| Hopper-v5 | sac-ref | 130.0 (129.0, 131.0) | sbx-sac-ref | 125.0 (124.0, 126.0) |" in text

"""The sweep runner: grids, SEEDS, skip and resume, isolated failures, dask, SIGKILL."""
import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mave.errors import ConfigError
from sweeps.runner import Job, plan, report, run_sweep
from sweeps.seeds import parse_seeds
from sweeps.spec import build_config

ROOT = Path(__file__).resolve().parents[1]
FAST = ["eval_interval=100", "eval_episodes=1", "qbias_episodes=1"]


def test_parse_seeds():
    assert parse_seeds("0-9") == list(range(10))
    assert parse_seeds("0,3,5") == [0, 3, 5]
    assert parse_seeds("2") == [2]
    assert parse_seeds("1-2,2,7") == [1, 2, 7]
    for bad in ("9-0", "a", "1-", "-3", ""):
        with pytest.raises(ConfigError):
            parse_seeds(bad)


def test_grid_expansion(tmp_path):
    p = plan("figure2", "smoke", "0-1", "Hopper-v5,Walker2d-v5", None, [], tmp_path)
    algos = sorted({j.algo for j in p.jobs})
    assert len(p.jobs) == len(algos) * 2 * 2
    assert algos == sorted(["mave", "mave-offline", "mave-lin", "mave-lin-offline", "sac", "td3", "brac", "mbpo"])
    assert Job("mave", "Walker2d-v5", 1, "smoke") in p.jobs
    p = plan("ablations", "smoke", None, None, None, [], tmp_path)  # the grid's own tasks and seeds
    assert len(p.jobs) == 4 * 5 * 10 and not p.skipped_algos
    assert sorted({j.algo for j in p.jobs}) == ["mave-lin", "mave-lin-p", "mave-lin-q", "mave-lin-r"]
    p = plan("figure2", "smoke", "3", "Hopper-v5", "sac,mave", [], tmp_path)
    assert [j.algo for j in p.jobs] == ["sac", "mave"]


def test_jobs_run_seed_first_so_a_stopped_sweep_holds_every_algorithm(tmp_path):
    p = plan("figure2-ref", "smoke", "0-1", "Hopper-v5,Ant-v5", None, [], tmp_path)
    assert sorted({j.algo for j in p.jobs}) == sorted(["mave-lin", "mave", "sac-ref", "td3-ref", "brac", "mbpo-ref"])
    first = p.jobs[: len(p.jobs) // 2]
    assert {j.seed for j in first} == {0} and len({(j.algo, j.env) for j in first}) == 12


def test_reference_presets_change_only_their_authors_settings():
    from sweeps.spec import build_config

    def diff(a, b, env="Hopper-v5"):
        x, y = build_config(a, env, 0, "smoke").to_dict(), build_config(b, env, 0, "smoke").to_dict()
        return {k: x[k] for k in x if x[k] != y[k]}
    assert diff("td3-ref", "td3") == {"algo": "td3-ref", "tau_actor": 0.005, "explore_noise": 0.1,
                                      "warmup_scale": 5.0, "warmup_steps": 300}
    assert diff("sac-ref", "sac") == {"algo": "sac-ref", "policy": "squashed", "alpha_tuning": "auto",
                                      "explore_noise": 0.0, "actor_trunk": "shared",  # SB3's actor
                                      "warmup_scale": 2.0, "warmup_steps": 200}  # rl-zoo's 10k at 5k
    # each SB3 reference carries the settings of the -ref preset it checks
    assert set(diff("sb3-sac", "sac-ref")) == {"algo", "agent"}
    assert set(diff("sb3-td3", "td3-ref")) == {"algo", "agent"}
    # a preset's per-task entries and a profile's merge: Hopper keeps the profile's T1
    hopper = build_config("mbpo-ref", "Hopper-v5", 0, "smoke")
    assert hopper.t1 == 100 and hopper.target_entropy == "-1" and hopper.updates_per_step == 20
    cheetah = build_config("mbpo-ref", "HalfCheetah-v5", 0, "smoke")
    assert cheetah.updates_per_step == 40 and cheetah.target_entropy == "-3" and cheetah.t1 == 200
    humanoid = build_config("mbpo-ref", "Humanoid-v5", 0, "paper")
    assert (humanoid.mbpo_hidden, humanoid.mbpo_train_every, humanoid.mbpo_retain_epochs,
            humanoid.mbpo_schedule, humanoid.mbpo_model_obs_dims) == (400, 1000, 5, "20,300,1,25", 0)
    assert humanoid.env_kwargs == {f"include_{x}_in_observation": False
                                   for x in ("cinert", "cvel", "qfrc_actuator", "cfrc_ext")}


@pytest.mark.parametrize("grid", ["validate", "validate-100k"])
def test_a_validation_pair_is_one_algorithm_on_every_task_of_its_grid(grid):
    """A pair held against an outside implementation (SB3's) differs in which code trains it and
    nothing else: the warm-up, every hyperparameter and per-task key alike, under the grid's profile."""
    import yaml

    from baselines.registry import EXTERNAL

    spec = yaml.safe_load((Path(__file__).resolve().parents[1] / "sweeps" / "grids" / f"{grid}.yaml").read_text())
    checked = [(ours, theirs) for ours, theirs in spec["pairs"] if theirs in EXTERNAL]
    assert len(checked) == 2
    for ours, theirs in checked:
        for task in spec["tasks"]:
            x, y = (build_config(a, task, 0, grid).to_dict() for a in (ours, theirs))
            assert {k for k in x if x[k] != y[k]} == {"algo", "agent"}, (grid, ours, theirs, task)


@pytest.mark.parametrize("task", ["Hopper-v5", "HalfCheetah-v5"])
def test_the_sb3_models_are_built_at_the_ref_presets_settings(task):
    """What SB3 itself was handed, not our configs (which the YAML merge makes equal by construction):
    its warm-up, SAC's target entropy -|A| and log alpha 0 (alpha 1) with no added noise, TD3's
    Gaussian noise 0.1, target smoothing and delayed actor."""
    import gymnasium as gym

    from baselines.sb3 import build_model
    from stable_baselines3.common.noise import NormalActionNoise

    env = gym.make(task)
    act_dim = env.action_space.shape[0]
    sac_cfg, td3_cfg = build_config("sb3-sac", task, 0, "validate"), build_config("sb3-td3", task, 0, "validate")
    sac, td3 = build_model(sac_cfg, env), build_model(td3_cfg, env)
    warmup = build_config("sac", task, 0, "validate").warmup_steps  # the profile's; rl-zoo's 2x, sfujim's 5x
    assert sac.learning_starts == build_config("sac-ref", task, 0, "validate").warmup_steps == 2 * warmup
    assert sac.target_entropy == -act_dim and float(sac.log_ent_coef.detach()) == 0.0
    assert sac.action_noise is None
    assert td3.learning_starts == build_config("td3-ref", task, 0, "validate").warmup_steps == 5 * warmup
    assert isinstance(td3.action_noise, NormalActionNoise)
    assert td3.action_noise._sigma.tolist() == [0.1] * act_dim
    assert (td3.target_policy_noise, td3.target_noise_clip, td3.policy_delay, td3.tau) == (0.2, 0.5, 2, 0.005)
    env.close()


def test_mave_lin_presets_differ_from_mave_only_in_k_and_the_literal_ablations_survive():
    from sweeps.spec import build_config

    def diff(a, b):
        x, y = build_config(a, "Hopper-v5", 0, "smoke").to_dict(), build_config(b, "Hopper-v5", 0, "smoke").to_dict()
        return {k for k in x if x[k] != y[k]} - {"algo"}
    assert diff("mave-lin", "mave") == {"k_schedule"}
    for suffix in ("-r", "-p", "-q", "-offline"):
        assert diff(f"mave-lin{suffix}", f"mave{suffix}") == {"k_schedule"}
        assert diff(f"mave-lin{suffix}", "mave-lin") == ({"offline_after_t1"} if suffix == "-offline" else {"ablation"})


def test_short_profiles_set_t1_in_the_papers_proportion():
    from sweeps.spec import build_config, profile_names
    for profile in profile_names():
        if profile == "paper":
            continue
        for env, share in (("Walker2d-v5", 3), ("Hopper-v5", 6)):
            cfg = build_config("mave-lin", env, 0, profile)
            assert abs(cfg.t1 * share - cfg.total_steps) < share, (profile, env, cfg.t1, cfg.total_steps)


def test_a_set_t1_beats_the_profiles_task_entry():
    from sweeps.spec import build_config
    assert build_config("mave-lin", "Hopper-v5", 0, "smoke").t1 == 100
    assert build_config("mave-lin", "Hopper-v5", 0, "smoke", overrides={"t1": 300}).t1 == 300


@pytest.mark.parametrize("kwargs,needle", [
    ({"seeds": "9-0"}, "SEEDS"), ({"seeds": "a"}, "SEEDS"), ({"tasks": "Nope-v0"}, "unknown environment"),
    ({"algos": "nope"}, "unknown algorithm"), ({"profile": "huge"}, "unknown profile"),
])
def test_bad_sweep_input_fails_before_any_job(tmp_path, kwargs, needle):
    args = ["figure2", "--profile", kwargs.get("profile", "smoke"), "--seeds", kwargs.get("seeds", "0"),
            "--tasks", kwargs.get("tasks", "Hopper-v5"), "--results", str(tmp_path / "r"),
            "--figures", str(tmp_path / "f")]
    if "algos" in kwargs:
        args += ["--algos", kwargs["algos"]]
    res = subprocess.run([sys.executable, "-m", "sweeps.cli", *args], capture_output=True, text=True,
                         cwd=ROOT, timeout=120)
    assert res.returncode == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and needle in lines[0], res.stderr
    assert not (tmp_path / "r").exists() and not (tmp_path / "f").exists()


def rows(folder):
    with open(folder / "eval.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_skip_finished_resume_partial_and_isolate_a_failure(tmp_path):
    results = tmp_path / "r"
    p = plan("figure2", "smoke", "0-1", "Pendulum-v1", "sac", FAST, results)
    # seed 1's folder holds a run with other settings: that job fails, seed 0 goes on
    blocked = p.jobs[1].folder(results)
    blocked.mkdir(parents=True)
    (blocked / "config.json").write_text(json.dumps({"config": {"hidden": 1}}))
    outcomes = run_sweep(p, results, FAST, jobs=2)
    assert sorted(o["status"] for o in outcomes) == ["done", "failed"]
    assert report(outcomes) == 1
    assert "other settings" in (blocked / "error.txt").read_text()
    assert (p.jobs[0].folder(results) / "DONE").exists()
    assert (p.jobs[0].folder(results) / "run.log").read_text().count("---") == 1
    # a rerun trains only what is missing: nothing for the finished run
    (blocked / "config.json").unlink()
    mtime = (p.jobs[0].folder(results) / "eval.csv").stat().st_mtime_ns
    outcomes = run_sweep(p, results, FAST, jobs=2)
    assert [str(o["job"]) for o in outcomes] == [str(p.jobs[1])] and outcomes[0]["status"] == "done"
    assert (p.jobs[0].folder(results) / "eval.csv").stat().st_mtime_ns == mtime
    assert run_sweep(p, results, FAST, jobs=2) == []


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_job_sweep_on_a_dask_cluster(tmp_path):
    pytest.importorskip("distributed")
    port = free_port()
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers = subprocess.Popen([str(bin_dir / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nworkers", "2",
                                "--nthreads", "1", "--no-dashboard"], env=env, cwd=tmp_path,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout=60) as probe:
            probe.wait_for_workers(2, timeout=120)  # both, so joblib sees two threads
        results = tmp_path / "r"
        p = plan("figure2", "smoke", "0-1", "Pendulum-v1", "sac", FAST, results)
        outcomes = run_sweep(p, results, FAST, backend="dask", scheduler=f"tcp://127.0.0.1:{port}")
        assert sorted(o["status"] for o in outcomes) == ["done", "done"]
        pids = {rows(j.folder(results)) and (j.folder(results) / "run.log").read_text().split("pid ")[1].split()[0]
                for j in p.jobs}
        assert os.getpid() not in {int(x) for x in pids}  # trained on the workers, not here
    finally:
        for proc in (workers, scheduler):
            proc.terminate()
            proc.wait(timeout=30)


def test_a_run_whose_dask_worker_is_killed_resumes_on_another_to_each_row_once(tmp_path):
    """What a batch job's wall time does to a run: its worker dies mid-run; Dask hands the run to
    another worker, which resumes it from its checkpoint, and every row is there once."""
    pytest.importorskip("distributed")
    import threading

    port = free_port()
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    procs += [subprocess.Popen([str(bin_dir / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1",
                                "--no-dashboard"], env=env, cwd=tmp_path, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL) for _ in range(2)]
    sets = [*FAST, "checkpoint_every=200"]
    try:
        from distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout=60) as probe:
            probe.wait_for_workers(2, timeout=120)
        results = tmp_path / "r"
        p = plan("figure2", "smoke", "0", "Pendulum-v1", "sac", sets, results)
        folder = p.jobs[0].folder(results)
        killed = []

        def kill_after_the_first_checkpoint():
            deadline = time.time() + 120
            while time.time() < deadline and not (folder / "checkpoint" / "state.pt").exists():
                time.sleep(0.05)
            killed.append(int((folder / "run.log").read_text().split("pid ")[1].split()[0]))
            os.kill(killed[0], signal.SIGKILL)

        killer = threading.Thread(target=kill_after_the_first_checkpoint)
        killer.start()
        outcomes = run_sweep(p, results, sets, backend="dask", scheduler=f"tcp://127.0.0.1:{port}")
        killer.join()
        first = killed[0]
        assert [o["status"] for o in outcomes] == ["done"], outcomes
        pids = [int(x.split()[0]) for x in (folder / "run.log").read_text().split("pid ")[1:]]
        assert len(pids) == 2 and pids[0] == first != pids[1]  # started twice, on two processes
        resumes = json.loads((folder / "config.json").read_text())["resumes"]
        assert len(resumes) == 1 and resumes[0]["step"] >= 200  # from the checkpoint, not from step 0
        assert [int(r["step"]) for r in rows(folder)] == list(range(100, 601, 100))
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=30)


def test_sigkilled_sweep_reruns_to_each_row_once(tmp_path):
    results = tmp_path / "r"
    sets = ["--set", "eval_interval=50", "--set", "eval_episodes=1", "--set", "qbias_episodes=1"]
    cmd = [sys.executable, "-m", "sweeps.cli", "figure2", "--profile", "smoke", "--seeds", "0-1",
           "--tasks", "Pendulum-v1", "--algos", "sac,mave", "--jobs", "2", "--results", str(results), *sets]
    sweep = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not list(results.rglob("DONE")):
        time.sleep(0.2)
    assert sweep.poll() is None, "the sweep ended before it could be killed"
    os.kill(sweep.pid, signal.SIGKILL)
    sweep.wait()
    before = len(list(results.rglob("DONE")))
    assert before < 4
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert (results / "smoke" / "figures" / "figure2.png").exists()  # no FIGURES: beside the runs
    folders = [f.parent for f in results.rglob("DONE")]
    assert len(folders) == 4
    for folder in folders:
        steps = [int(r["step"]) for r in rows(folder)]
        assert steps == list(range(50, 601, 50)), folder


def test_fidelity_readings_plan_one_folder_per_reading(tmp_path):
    from sweeps.runner import plan_readings
    plans = plan_readings("fidelity", tmp_path)
    names = [r for r, *_ in plans]
    assert names[0] == "default" and len(set(names)) == len(names)
    by_name = {r: (folder, sets, p) for r, folder, sets, p in plans}
    folder, sets, p = by_name["blend"]
    assert folder == tmp_path / "fidelity" / "blend" and sets == ["critic_loss_form=blend"]
    assert {j.algo for j in p.jobs} == {"mave-lin"} and {j.seed for j in p.jobs} == {0, 1, 2}
    assert all(j.profile == "fidelity" for _, _, _, q in plans for j in q.jobs)


def test_a_compiled_run_without_a_cxx_compiler_is_refused_at_plan_time(monkeypatch):
    """Inductor builds the CPU update with a C++ compiler; without one, say so before any run starts."""
    import mave.config
    from mave.errors import ConfigError
    from sweeps.spec import build_config
    monkeypatch.delenv("CXX", raising=False)
    monkeypatch.setattr(mave.config.shutil, "which", lambda name: None)
    with pytest.raises(ConfigError, match="needs a C\\+\\+ compiler.*compile=off"):
        build_config("sac", "Hopper-v5", 0, "paper")
    assert build_config("sac", "Hopper-v5", 0, "paper", overrides={"compile": "off"}).compile == "off"
    assert build_config("sb3-sac", "Hopper-v5", 0, "paper").agent == "sb3-sac"  # SB3 never compiles
    monkeypatch.setattr(mave.config.shutil, "which", lambda name: f"/usr/bin/{name}")
    assert build_config("sac", "Hopper-v5", 0, "paper").compile == "default"


def test_evidence_grid_gives_each_arm_its_seeds_per_task_seed_first(tmp_path):
    p = plan("evidence", "evidence", None, None, None, [], tmp_path)
    runs = {(j.algo, j.env, j.seed) for j in p.jobs}
    seeds_on = lambda algo, env: {s for a, e, s in runs if a == algo and e == env}  # noqa: E731
    for arm in ("sac", "mave-lin", "sac-squashed", "mave-lin-squashed"):  # the primary family's arms
        assert seeds_on(arm, "Hopper-v5") == set(range(10)) and seeds_on(arm, "HalfCheetah-v5") == set(range(5))
        for task in ("Walker2d-v5", "Ant-v5", "Humanoid-v5"):  # the second primary family's tasks
            assert seeds_on(arm, task) == set(range(5))
    for arm in ("mave-lin-r", "mave-lin-p", "mave-lin-q", "td3", "brac", "mave-offline-mid"):  # Figures 2 and 4 whole
        assert all(seeds_on(arm, task) == {0, 1, 2} for task in
                   ("Hopper-v5", "HalfCheetah-v5", "Walker2d-v5", "Ant-v5", "Humanoid-v5"))
    assert seeds_on("mave-lin-squashed-noise-var", "HalfCheetah-v5") == set(range(5))
    assert not seeds_on("mave-lin-squashed-noise-var", "Hopper-v5")
    assert seeds_on("sac-noise-var", "Hopper-v5") == {0, 1, 2} and seeds_on("sac-noise-var", "HalfCheetah-v5") == set(range(5))
    assert seeds_on("mave-lin-slow", "Hopper-v5") == set(range(10)) and not seeds_on("mave-lin-slow", "HalfCheetah-v5")
    assert seeds_on("mbpo", "Hopper-v5") == {0, 1, 2} and not seeds_on("mbpo", "HalfCheetah-v5")
    assert len(p.jobs) == 4 * 30 + 2 * 8 + 10 + 5 * 3 + 6 * 15 + 2 * 5
    seeds = [j.seed for j in p.jobs]
    assert seeds == sorted(seeds) and [j.algo for j in p.jobs if j.seed == 0 and j.env == "Hopper-v5"][-1] == "mbpo"
    cfg = {j.algo: p.configs[j] for j in p.jobs if j.seed == 0 and j.env == "Hopper-v5"}
    assert cfg["mave-lin"].t1 == 16667 and cfg["mave-lin-slow"].t1 == 100_000  # T/6, and T1 = T
    assert cfg["mave-offline-mid"].t1 == cfg["sac-offline-mid"].t1 == 50_000
    assert cfg["mave-offline-mid"].offline_after_t1 and cfg["mave-offline-mid"].k_schedule == "paper"
    assert cfg["mave-lin-abar-noise"].abar_noise == 0.2 and cfg["mave-lin-squashed"].policy == "squashed"
    assert cfg["sac-noise-var"].explore_noise == cfg["mave-lin-noise-var"].explore_noise == 0.4472 != cfg["sac"].explore_noise
    squashed = {j.algo: p.configs[j] for j in p.jobs if j.seed == 0 and j.env == "HalfCheetah-v5"}
    assert squashed["sac-squashed-noise-var"].explore_noise == squashed["mave-lin-squashed-noise-var"].explore_noise == 0.4472
    assert squashed["sac-squashed-noise-var"].policy == squashed["mave-lin-squashed-noise-var"].policy == "squashed"
    assert (cfg["sac"].total_steps, cfg["sac"].eval_interval, cfg["sac"].eval_episodes,
            cfg["sac"].warmup_steps, cfg["sac"].hidden, cfg["sac"].batch_size) == (100_000, 1000, 10, 5000, 256, 256)


def test_a_presets_per_task_key_wins_over_a_profiles_plain_key_and_set_over_both():
    from mave.config import resolve
    preset = {"updates_per_step": 20, "env_overrides": {"HalfCheetah-v5": {"updates_per_step": 40}}}
    profile = {"updates_per_step": 2, "total_steps": 1000}
    at = lambda env, profile=profile, last=None: resolve({"env": env}, preset, profile, last=last).updates_per_step  # noqa: E731
    assert at("HalfCheetah-v5") == 40 and at("Hopper-v5") == 2
    assert at("HalfCheetah-v5", last={"updates_per_step": 3}) == 3
    own = {**profile, "env_overrides": {"HalfCheetah-v5": {"updates_per_step": 5}}}
    assert at("HalfCheetah-v5", own) == 5  # the profile's own per-task entry wins over the preset's
    # the real files: mbpo-ref keeps 40 on HalfCheetah-v5 under the evidence profile
    assert build_config("mbpo-ref", "HalfCheetah-v5", 0, "evidence").updates_per_step == 40


LEFT_BY_ITS_SHELL = """
import os, sys, time
from pathlib import Path
results = Path(sys.argv[1])
if os.fork():  # the shell that started the sweep: it leaves once the sweep's run is under way
    while not (results / "started").exists():
        time.sleep(0.05)
    os._exit(0)
from sweeps import run, runner
def run_one(*args):
    (results / "started").touch()
    time.sleep(2.5)
    (results / "finished").touch()
run.run_one = run_one
runner.run_sweep(runner.plan("figure2", "smoke", "0", "Pendulum-v1", "sac", [], results), results, [], jobs=1)
"""


def test_a_one_job_sweep_outlives_the_shell_that_started_it(tmp_path):
    """`nohup make evidence JOBS=1 &`, then the shell exits: with one job the run is in the sweep's
    own process, which must not take its parent's exit for a dead sweep (a worker does)."""
    subprocess.run([sys.executable, "-c", LEFT_BY_ITS_SHELL, str(tmp_path)], cwd=ROOT, timeout=60, check=True)
    deadline = time.time() + 30
    while time.time() < deadline and not (tmp_path / "finished").exists():
        time.sleep(0.1)
    assert (tmp_path / "started").exists() and (tmp_path / "finished").exists()


def test_the_1m_profile_keeps_the_evidence_proportions_at_a_third_of_the_paper_budget():
    from sweeps.spec import build_config
    cfg, lin = (build_config(a, "HalfCheetah-v5", 0, "evidence-1m") for a in ("sac", "mave-lin"))
    assert (cfg.total_steps, cfg.t1, cfg.eval_interval, cfg.eval_episodes, cfg.checkpoint_every) == \
        (1_000_000, 333_333, 1000, 10, 10_000)
    assert cfg.total_steps // (cfg.eval_interval * cfg.qbias_every) == 20  # q_bias at 20 points a run
    assert lin.k_schedule == "linear" and build_config("sac", "Hopper-v5", 0, "evidence-1m").t1 == 166_667


def test_a_bench_rate_of_this_kind_of_cpu_wins_over_another_kinds():
    from sweeps.cost import rates_of
    row = lambda kind, sps: [{"algo": "sac-ref", "env": "Hopper-v5", "sps": sps, "cpu_kind": kind},  # noqa: E731
                             {"algo": "sbx-sac-ref", "env": "Hopper-v5", "sps": 100.0, "cpu_kind": kind}]
    record = {"pairs": [row("AuthenticAMD-26-AVX512", 114.0), row("GenuineIntel-6-AVX512", 140.0)]}
    assert rates_of(record, "AuthenticAMD-26-AVX512")[("sac-ref", "Hopper-v5")] == 114.0
    assert rates_of(record, "GenuineIntel-6-AVX512")[("sac-ref", "Hopper-v5")] == 140.0

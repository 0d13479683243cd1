"""Whole runs at the smoke profile: the files of docs/USAGE.md "What a run writes", the off-line phase, resume."""
import csv
import json
import re
from pathlib import Path

import pytest
import torch

from baselines.registry import AGENTS
from mave.loop import Trainer
from mave.runlog import COLUMNS
from sweeps.cli import run_one
from sweeps.spec import build_config, run_dir


def read_rows(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def test_mave_smoke_run_writes_the_contract(tmp_path):
    folder = run_one("mave", "Hopper-v5", 0, "smoke", None, [], tmp_path)
    assert folder == tmp_path / "smoke" / "mave" / "Hopper-v5" / "seed_0"
    header, rows = read_rows(folder / "eval.csv")
    assert header == COLUMNS
    assert len(rows) >= 2
    for col in ("k", "q_bias", "model_state_mse", "model_reward_mse", "return_mean"):
        assert all(r[col] != "" for r in rows), col
    assert rows[-1]["critic_loss"] != "" and rows[-1]["actor_loss"] != ""
    assert [int(r["step"]) for r in rows] == [200, 400, 600]
    assert (folder / "DONE").exists()
    meta = json.loads((folder / "config.json").read_text())
    assert meta["config"]["algo"] == "mave" and meta["config"]["hidden"] == 64
    assert meta["versions"]["torch"]
    assert re.fullmatch(r".+ \((DEFAULT|AVX2|AVX512|VSX|ZVECTOR|SVE\d*)\)", meta["versions"]["cpu"])
    assert re.fullmatch(r"[^-]+-[^-]+-(DEFAULT|AVX2|AVX512|VSX|ZVECTOR|SVE\d*)", meta["versions"]["cpu_kind"])
    # a finished run is not trained again
    mtime = (folder / "eval.csv").stat().st_mtime_ns
    run_one("mave", "Hopper-v5", 0, "smoke", None, [], tmp_path)
    assert (folder / "eval.csv").stat().st_mtime_ns == mtime


def test_sac_leaves_model_columns_empty(tmp_path):
    folder = run_one("sac", "Hopper-v5", 0, "smoke", 400, [], tmp_path)
    _, rows = read_rows(folder / "eval.csv")
    assert all(r["model_state_mse"] == r["model_reward_mse"] == r["k"] == "" for r in rows)
    assert all(r["q_bias"] != "" for r in rows)


@pytest.mark.parametrize("algo", ["mave-r", "mave-p", "mave-q"])
def test_ablations_run(tmp_path, algo):
    folder = run_one(algo, "Hopper-v5", 0, "smoke", 400, [], tmp_path)
    _, rows = read_rows(folder / "eval.csv")
    assert len(rows) == 2 and rows[-1]["critic_loss"] != ""


class CountingEnv:
    """Counts the steps of the training env it wraps."""

    def __init__(self, env):
        self.env, self.steps = env, 0

    def __getattr__(self, name):
        return getattr(self.env, name)

    def step(self, action):
        self.steps += 1
        return self.env.step(action)


def test_offline_phase_adds_nothing_and_steps_no_env(tmp_path):
    cfg = build_config("mave-offline", "Hopper-v5", 0, "smoke", overrides={"t1": 400})
    trainer = Trainer(cfg, run_dir(tmp_path, cfg), AGENTS[cfg.agent])
    trainer.env = CountingEnv(trainer.env)
    trainer.run()
    assert trainer.env.steps == cfg.t1
    assert trainer.buffer.size == cfg.t1
    assert trainer.agent.updates == cfg.total_steps - cfg.warmup_steps
    _, rows = read_rows(run_dir(tmp_path, cfg) / "eval.csv")
    assert [r["phase"] for r in rows] == ["online", "online", "offline"]
    assert float(rows[-1]["k"]) == 1.0


@pytest.mark.parametrize("algo,offline", [("mave-lin", False), ("mave-lin-offline", True)])
def test_mave_lin_k_is_t_over_t1_online_and_1_offline(tmp_path, algo, offline):
    folder = run_one(algo, "Hopper-v5", 0, "smoke", None, ["t1=500", "eval_interval=100"], tmp_path)
    _, rows = read_rows(folder / "eval.csv")
    for r in rows:
        step = int(r["step"])
        expect = 1.0 if step >= 500 else step / 500
        assert float(r["k"]) == pytest.approx(expect), (step, r["k"])
        assert r["phase"] == ("offline" if offline and step - 1 >= 500 else "online")


def test_policy_std_is_filled_for_stochastic_agents_and_empty_for_td3(tmp_path):
    for algo in ("sac", "mave-lin", "td3"):
        folder = run_one(algo, "Hopper-v5", 0, "smoke", 400, [], tmp_path)
        _, rows = read_rows(folder / "eval.csv")
        stds = [r["policy_std"] for r in rows]
        if algo == "td3":
            assert stds == ["", ""]
        else:
            assert all(0.0 < float(x) < 50.0 for x in stds), stds


VOLATILE = {"wall_time_s", "sps"}


# the compiled update too: its Adam state goes through the same checkpoint
@pytest.mark.parametrize("algo,compile", [("mave", "off"), ("mbpo", "off"), ("sac-ref", "off"), ("mave", "default")])
def test_killed_run_resumes_with_the_same_rows(tmp_path, monkeypatch, algo, compile):
    sets = ["eval_interval=100", "checkpoint_every=200", "mbpo_rollouts_per_step=20", "mbpo_train_every=50",
            f"compile={compile}"]
    whole = run_one(algo, "Hopper-v5", 0, "smoke", None, sets, tmp_path / "whole")
    _, expected = read_rows(whole / "eval.csv")

    cut = cut_after_sixth_evaluation(monkeypatch, algo, sets, tmp_path / "cut")
    _, partial = read_rows(cut / "eval.csv")
    assert len(partial) == 5 and not (cut / "DONE").exists()
    run_one(algo, "Hopper-v5", 0, "smoke", None, sets, tmp_path / "cut")
    _, resumed = read_rows(cut / "eval.csv")
    assert len(resumed) == len(expected) == 6
    strip = lambda rows: [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]  # noqa: E731
    assert strip(resumed) == strip(expected)
    if algo == "mbpo":  # its model fits: one row each, the redone ones replaced, not repeated
        _, fits = read_rows(whole / "model_fits.csv")
        assert read_rows(cut / "model_fits.csv")[1] == fits
        assert [int(r["step"]) for r in fits] == list(range(100, 600, 50))  # warm-up 100, a fit every 50
        assert all(int(r["model_steps"]) >= int(r["rollouts"]) and float(r["elite_holdout_mse"]) > 0 for r in fits)


def test_mbpo_run_killed_after_a_checkpoint_keeps_every_model_fit(tmp_path, monkeypatch):
    """A kill between a checkpoint and the next evaluation: the fits made since that evaluation
    were only in memory, and the resumed run starts after them (the checkpoint falls at an episode's
    end past step 200, so the fit at 200 lies between the evaluation at 200 and the checkpoint)."""
    sets = ["eval_interval=100", "checkpoint_every=200", "mbpo_rollouts_per_step=20", "mbpo_train_every=50"]
    whole = run_one("mbpo", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "whole")
    _, fits = read_rows(whole / "model_fits.csv")
    original = Trainer.save_checkpoint

    def dies_after_first(self):
        original(self)
        if self.t < self.cfg.total_steps:
            raise KeyboardInterrupt(self.t)

    monkeypatch.setattr(Trainer, "save_checkpoint", dies_after_first)
    with pytest.raises(KeyboardInterrupt) as killed:
        run_one("mbpo", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "cut")
    assert 200 < killed.value.args[0] < 300
    monkeypatch.setattr(Trainer, "save_checkpoint", original)
    cut = run_one("mbpo", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "cut")
    assert read_rows(cut / "model_fits.csv")[1] == fits


def test_diverging_run_stops_with_its_reason_and_no_garbage_row(tmp_path):
    from mave.errors import DivergedError
    with pytest.raises(DivergedError, match="non-finite"):
        run_one("sac", "Pendulum-v1", 0, "smoke", None, ["lr_critic=1e30", "lr_actor=1e30", "warmup_steps=200"],
                tmp_path)
    folder = tmp_path / "smoke" / "sac" / "Pendulum-v1" / "seed_0"
    _, written = read_rows(folder / "eval.csv")
    assert all(r["critic_loss"] in ("",) or float(r["critic_loss"]) < 1e30 for r in written)
    assert "DivergedError" in (folder / "error.txt").read_text() and not (folder / "DONE").exists()


@pytest.mark.parametrize("algo", ["td3", "brac", "mbpo", "sac-ref", "td3-ref", "sb3-sac", "sb3-td3"])
def test_baselines_write_the_contract(tmp_path, algo):
    folder = run_one(algo, "Hopper-v5", 0, "smoke", None, ["mbpo_rollouts_per_step=20"], tmp_path)
    header, rows = read_rows(folder / "eval.csv")
    assert header == COLUMNS and len(rows) == 3
    model_cols = [r["model_state_mse"] != "" for r in rows]
    assert all(model_cols) if algo == "mbpo" else not any(model_cols)
    assert all(r["policy_std"] == "" for r in rows) == (algo in ("td3", "td3-ref", "sb3-td3"))
    assert all(r["k"] == "" for r in rows)  # k belongs to MAVE's target alone
    assert rows[-1]["actor_loss"] != "" and all(r["q_bias"] != "" for r in rows)


def cut_after_sixth_evaluation(monkeypatch, algo, sets, results):
    """A run killed at its sixth evaluation: rows 100..500 written, checkpoints after 200 and 400."""
    calls = {"n": 0}
    original = Trainer.evaluate_and_log

    def dies_at_sixth(self):
        calls["n"] += 1
        if calls["n"] == 6:
            raise KeyboardInterrupt
        original(self)

    monkeypatch.setattr(Trainer, "evaluate_and_log", dies_at_sixth)
    with pytest.raises(KeyboardInterrupt):
        run_one(algo, "Hopper-v5", 0, "smoke", None, sets, results)
    monkeypatch.setattr(Trainer, "evaluate_and_log", original)
    return run_dir(results, build_config(algo, "Hopper-v5", 0, "smoke"))


def truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def flip_middle_bytes(path):
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid: mid + 16] = bytes(b ^ 0xFF for b in data[mid: mid + 16])
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", [truncate, flip_middle_bytes])
def test_damaged_checkpoint_resumes_from_the_previous_one_to_the_same_rows(tmp_path, monkeypatch, capsys, damage):
    sets = ["eval_interval=100", "checkpoint_every=200"]
    whole = run_one("sac", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "whole")
    _, expected = read_rows(whole / "eval.csv")
    cut = cut_after_sixth_evaluation(monkeypatch, "sac", sets, tmp_path / "cut")
    newest, previous = cut / "checkpoint" / "state.pt", cut / "checkpoint" / "state.prev.pt"
    assert newest.exists() and previous.exists()
    damage(newest)
    capsys.readouterr()
    run_one("sac", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "cut")
    warning = [line for line in capsys.readouterr().err.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1 and str(newest) in warning[0] and str(previous) in warning[0]
    _, resumed = read_rows(cut / "eval.csv")
    strip = lambda rows: [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]  # noqa: E731
    assert strip(resumed) == strip(expected)


def test_no_readable_checkpoint_is_one_error_and_changes_nothing(tmp_path, monkeypatch):
    import subprocess
    import sys
    sets = ["eval_interval=100", "checkpoint_every=200"]
    cut = cut_after_sixth_evaluation(monkeypatch, "sac", sets, tmp_path)
    for name in ("state.pt", "state.prev.pt"):
        truncate(cut / "checkpoint" / name)
    before = {p: p.read_bytes() for p in cut.rglob("*") if p.is_file()}
    cmd = [sys.executable, "-m", "sweeps.cli", "run", "--algo", "sac", "--profile", "smoke",
           "--results", str(tmp_path)] + [x for s in sets for x in ("--set", s)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith("error: no readable checkpoint") and str(cut) in lines[0]
    assert {p: p.read_bytes() for p in cut.rglob("*") if p.is_file()} == before


def test_a_checkpoint_holding_a_pickled_object_is_refused(tmp_path):
    from mave.loop import read_checkpoint
    path = tmp_path / "state.pt"
    torch.save({"t": 1, "evil": Trainer}, path)  # a class: unpickling it would import and run code
    with pytest.raises(Exception, match="Weights only load failed"):
        read_checkpoint(path)
    torch.save({"t": torch.zeros(2), "rng": {"state": 2 ** 100}}, path)
    assert read_checkpoint(path)["rng"]["state"] == 2 ** 100


def test_sb3_q_bias_is_seeded_like_ours_and_leaves_torchs_stream_alone(tmp_path):
    import numpy as np

    from baselines.sb3 import SB3View, build_model
    from mave.envs import make_env
    cfg = build_config("sb3-sac", "Hopper-v5", 0, "smoke")
    env = make_env(cfg.env)
    view = SB3View(build_model(cfg, env), soft=True)
    obs = np.random.default_rng(0).standard_normal((8, env.observation_space.shape[0]))
    torch.manual_seed(1)
    state = torch.get_rng_state()
    a1, logp1 = view.evaluation_sampler(np.random.default_rng(7))(obs)
    assert torch.equal(torch.get_rng_state(), state)  # SB3's own training stream is untouched
    torch.manual_seed(99)
    a2, logp2 = view.evaluation_sampler(np.random.default_rng(7))(obs)
    a3, _ = view.evaluation_sampler(np.random.default_rng(8))(obs)
    assert np.array_equal(a1, a2) and np.array_equal(logp1, logp2) and not np.array_equal(a1, a3)
    # the log-prob is SB3's own for the action drawn
    _, log_std, _ = view.model.actor.get_action_dist_params(torch.as_tensor(obs, dtype=torch.float32))
    mean = view.model.actor.get_action_dist_params(torch.as_tensor(obs, dtype=torch.float32))[0]
    dist = view.model.actor.action_dist.proba_distribution(mean, log_std)
    theirs = dist.log_prob(torch.as_tensor(a1)).detach().numpy()
    assert np.allclose(logp1, theirs, atol=1e-3)


def test_sb3_runs_with_one_seed_give_the_same_q_bias(tmp_path):
    rows = []
    for name in ("a", "b"):
        folder = run_one("sb3-sac", "Hopper-v5", 0, "smoke", None, [], tmp_path / name)
        rows.append([r["q_bias"] for r in read_rows(folder / "eval.csv")[1]])
    assert rows[0] == rows[1] and all(q != "" for q in rows[0])


@pytest.mark.parametrize("algo, sets, needle", [("sb3-td3", ["tau_actor=1.0"], "one tau"),
                                                 ("sb3-td3", ["lr_critic=0.001"], "one learning rate"),
                                                 ("sb3-sac", ["lr_actor=0.001"], "one learning rate")])
def test_sb3_refuses_what_it_cannot_run(algo, sets, needle, tmp_path):
    from mave.errors import ConfigError
    with pytest.raises(ConfigError, match=needle):
        run_one(algo, "Hopper-v5", 0, "smoke", None, sets, tmp_path)
    assert not any(tmp_path.iterdir())


def test_mbpo_ref_on_ant_writes_the_contract(tmp_path):
    folder = run_one("mbpo-ref", "Ant-v5", 0, "smoke", None, ["mbpo_rollouts_per_step=20", "updates_per_step=2"],
                     tmp_path)
    header, rows = read_rows(folder / "eval.csv")
    assert header == COLUMNS and len(rows) == 3 and all(r["model_state_mse"] != "" for r in rows)
    config = json.loads((folder / "config.json").read_text())["config"]
    # the authors' truncated Ant (27 dims) for policy, critic and model, recorded as gym.make's kwargs
    assert config["env_kwargs"] == {"include_cfrc_ext_in_observation": False} and config["target_entropy"] == "-4"


def test_terminals_reads_a_mave_runs_checkpoint_and_refuses_a_model_free_one(tmp_path, capsys):
    from sweeps.cli import main
    folder = run_one("mave-lin", "Hopper-v5", 0, "smoke", None, [], tmp_path)
    main(["terminals", str(folder)])
    header, row = (folder / "model_terminals.csv").read_text().splitlines()
    values = dict(zip(header.split(","), row.split(",")))
    assert int(values["terminal_transitions"]) + int(values["live_transitions"]) == int(values["step"])
    assert int(values["step"]) == build_config("mave-lin", "Hopper-v5", 0, "smoke").total_steps  # the final agent
    assert 0.0 <= float(values["terminal_at_buffer_action"]) <= 1.0
    sac = run_one("sac", "Pendulum-v1", 0, "smoke", None, [], tmp_path)
    with pytest.raises(SystemExit) as err:
        main(["terminals", str(sac)])
    assert err.value.code == 2 and "is a sac run" in capsys.readouterr().err
    assert not (sac / "model_terminals.csv").exists()


def test_std_forces_reads_a_runs_checkpoint_and_refuses_a_deterministic_actor(tmp_path, capsys):
    from sweeps.cli import main
    folder = run_one("sac", "Pendulum-v1", 0, "smoke", None, [], tmp_path)
    main(["std-forces", str(folder)])
    header, *rows = (folder / "std_forces.csv").read_text().splitlines()
    rows = [dict(zip(header.split(","), row.split(","))) for row in rows]
    assert [r["dim"] for r in rows] == ["0", "all"]  # Pendulum: one action, then all at once
    assert int(rows[0]["states"]) == min(2000, int(rows[0]["step"])) and float(rows[0]["std_mean"]) > 0
    assert float(rows[0]["q_push"]) == pytest.approx(float(rows[1]["q_push"]))
    assert 0.0 <= float(rows[0]["q_push_up_share"]) <= 1.0 and "action all: mean at a bound" in capsys.readouterr().out
    td3 = run_one("td3", "Pendulum-v1", 0, "smoke", None, [], tmp_path)
    with pytest.raises(SystemExit) as err:
        main(["std-forces", str(td3)])
    assert err.value.code == 2 and "clipped-Normal" in capsys.readouterr().err
    assert not (td3 / "std_forces.csv").exists()


def test_the_installed_simulator_is_the_pinned_one():
    """`make install` holds the packages of constraints.txt at their pins, so a grid trained over
    several sessions does not mix simulator versions (an unpinned rebuild once took a newer mujoco
    mid-grid); a venv built another way is named here rather than training on something else."""
    from importlib.metadata import version
    text = (Path(__file__).resolve().parent.parent / "constraints.txt").read_text()
    pins = [line.split("==") for line in text.splitlines() if line.strip() and not line.startswith("#")]
    assert {name for name, _ in pins} >= {"mujoco", "gymnasium", "numpy"}
    wrong = {name: (version(name), pin) for name, pin in pins if version(name) != pin}
    assert not wrong, f"installed (found, pinned): {wrong}; run `make install`"


def test_a_resume_under_other_package_versions_says_so(tmp_path, monkeypatch, capsys):
    """config.json keeps the versions and CPU of a run's first start; a resume in a venv with another
    simulator release, or on another kind of CPU, writes one warning naming what changed (and none
    when nothing did)."""
    sets = ["eval_interval=100", "checkpoint_every=200"]
    cut = cut_after_sixth_evaluation(monkeypatch, "sac", sets, tmp_path)
    meta = json.loads((cut / "config.json").read_text())
    real, real_cpu = meta["versions"]["mujoco"], meta["versions"]["cpu"]
    meta["versions"]["mujoco"], meta["versions"]["cpu"] = "0.0.1", "Other CPU (SVE)"
    (cut / "config.json").write_text(json.dumps(meta))
    capsys.readouterr()
    run_one("sac", "Hopper-v5", 0, "smoke", None, sets, tmp_path)
    warning = [line for line in capsys.readouterr().err.splitlines() if "other versions" in line]
    assert warning == [f"warning: {cut} resumes under other versions than it started with: "
                       f"cpu Other CPU (SVE) -> {real_cpu}, mujoco 0.0.1 -> {real}"]
    assert json.loads((cut / "config.json").read_text())["versions"]["mujoco"] == "0.0.1"  # kept as started


def test_a_resume_adds_its_step_and_commit_to_config_json(tmp_path, monkeypatch):
    """config.json's `resumes` names the step and the commit of each resume (a run trained over
    several sessions may run at several commits); the start's keys stay as written."""
    from mave import runlog
    sets = ["eval_interval=100", "checkpoint_every=200"]
    cut = cut_after_sixth_evaluation(monkeypatch, "sac", sets, tmp_path)
    started = json.loads((cut / "config.json").read_text())
    assert "resumes" not in started
    monkeypatch.setattr(runlog, "git_commit", lambda: "f" * 40)
    run_one("sac", "Hopper-v5", 0, "smoke", None, sets, tmp_path)
    meta = json.loads((cut / "config.json").read_text())
    [resume] = meta["resumes"]  # from the checkpoint after 400 (written at the episode's end)
    assert 400 <= resume["step"] < 500 and resume["git_commit"] == "f" * 40
    assert {k: v for k, v in meta.items() if k != "resumes"} == started


def test_a_gpu_runs_checkpoint_reads_on_a_machine_without_one(tmp_path, monkeypatch):
    """load_run builds the agent and buffer where the reading machine can, the checkpoint's tensors
    mapped there: a run whose config says cuda reads on a CPU."""
    from mave import diagnostics, loop
    folder = run_one("mave-lin", "Hopper-v5", 0, "smoke", None, [], tmp_path)
    meta = json.loads((folder / "config.json").read_text())
    meta["config"]["device"] = "cuda"
    (folder / "config.json").write_text(json.dumps(meta))
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    seen = []
    real = loop.read_checkpoint
    monkeypatch.setattr(diagnostics, "read_checkpoint", lambda path, map_location=None: seen.append(map_location) or real(path, map_location))
    cfg, agent, buffer, step = diagnostics.load_run(folder)
    assert cfg.device == "cpu" and seen == ["cpu"] and buffer.device.type == "cpu" and buffer.size == step
    assert next(agent.actor.parameters()).device.type == "cpu" and agent.device.type == "cpu"


def test_every_place_that_builds_a_runs_task_gives_it_the_configs_env_kwargs(monkeypatch):
    """env_of/dims_of are the one way a run's task is built: mbpo-ref's Ant is the authors'
    27-dim one there, and the bench's evaluation builds its agent and its episodes with it."""
    from bench import evaluation
    from mave import evaluate as ev
    from mave.envs import dims_of, env_of
    cfg = build_config("mbpo-ref", "Ant-v5", 0, "smoke")
    env = env_of(cfg)
    assert env.observation_space.shape == (27,) and dims_of(cfg) == (27, 8)
    env.close()

    class Built(Exception):
        pass

    def runner(self, env_id, n, **kwargs):
        raise Built(kwargs)
    monkeypatch.setattr(ev.EpisodeRunner, "__init__", runner)
    monkeypatch.setattr("sweeps.spec.build_config", lambda algo, env, seed, profile: build_config(algo, env, seed, "smoke"))
    with pytest.raises(Built) as built:
        evaluation.measure_eval("Ant-v5", "mbpo-ref", repeats=1)
    assert built.value.args[0]["include_cfrc_ext_in_observation"] is False

"""Bad input: one clear line, a non-zero exit, nothing written (docs/DESIGN.md "Reliability")."""
import subprocess
import sys

import pytest


def mave(*args, cwd):
    return subprocess.run([sys.executable, "-m", "sweeps.cli", "run", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("args,needle", [
    (["--algo", "nope"], "unknown algorithm 'nope'"),
    (["--env", "Nope-v0"], "unknown environment 'Nope-v0'"),
    (["--set", "hidden"], "--set takes key=value"),
    (["--set", "nope=1"], "unknown config key 'nope'"),
    (["--set", "hidden=abc"], "'hidden' takes a whole number"),
    (["--set", "k_schedule=cubic"], "'k_schedule' takes one of"),
    (["--profile", "huge"], "unknown profile 'huge'"),
    (["--seed", "x"], "SEED and STEPS take whole numbers"),
])
def test_bad_input_fails_with_one_line_and_writes_nothing(tmp_path, args, needle):
    res = mave("--profile", "smoke", *args, "--results", str(tmp_path / "results"), cwd=tmp_path)
    assert res.returncode == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], res.stderr
    assert not (tmp_path / "results").exists()


def test_unwritable_results(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    res = mave("--profile", "smoke", "--results", str(blocker / "results"), cwd=tmp_path)
    assert res.returncode == 2 and "cannot be written" in res.stderr
    assert blocker.read_text() == "not a folder"


def test_changed_settings_refuse_an_existing_run_folder(tmp_path):
    from sweeps.cli import run_one
    from mave.errors import RunFolderError
    run_one("sac", "Pendulum-v1", 0, "smoke", 200, [], tmp_path)
    with pytest.raises(RunFolderError, match="other settings"):
        run_one("sac", "Pendulum-v1", 0, "smoke", 200, ["hidden=32"], tmp_path)


def test_a_key_added_since_a_run_counts_as_unchanged_at_its_default():
    from mave.config import Config
    from sweeps.run import changed_keys
    current = Config(hidden=64).to_dict()
    previous = {k: v for k, v in current.items() if k != "std_bound"}  # written before the key existed
    assert changed_keys(previous, current) == []
    assert changed_keys(previous, {**current, "std_bound": "sigmoid"}) == ["std_bound"]
    assert changed_keys({**previous, "hidden": 128}, current) == ["hidden"]
    # compiling changes how the update runs, not what it computes: an eager run resumes compiled
    assert changed_keys({**previous, "compile": "off"}, {**current, "compile": "default"}) == []


BAD_SWEEP_INPUT = [
    ("--profile", "nope", "unknown profile 'nope'"),
    ("--grid", "nope", "unknown grid 'nope'"),
    ("--seeds", "9-0", "SEEDS range '9-0'"),
    ("--tasks", "Nope-v5", "unknown environment 'Nope-v5'"),
    ("--algos", "nope", "unknown algorithm 'nope'"),
    ("--jobs", "two", "JOBS takes a whole number"),
]


# status takes no JOBS
@pytest.mark.parametrize("verb,flag,value,needle", [(verb, *bad) for verb in ("plan", "status") for bad in BAD_SWEEP_INPUT
                                                    if not (verb == "status" and bad[0] == "--jobs")])
def test_plan_and_status_name_each_bad_input(tmp_path, capsys, verb, flag, value, needle):
    """Each bad value is named as itself (not as a JOBS error), in one line."""
    from sweeps.cli import main
    args = {"--profile": "smoke", "--grid": "figure2", flag: value}
    argv = [verb, *[x for kv in args.items() for x in kv], "--results", str(tmp_path / "results")]
    with pytest.raises(SystemExit) as err:
        main(argv)
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert err.value.code == 2 and len(lines) == 1 and needle in lines[0], lines
    assert not (tmp_path / "results").exists()


def test_plan_names_a_bad_slurm_walltime_in_one_line(tmp_path, capsys):
    from sweeps.cli import main
    with pytest.raises(SystemExit) as err:
        main(["plan", "--profile", "smoke", "--cluster", "slurm", "--cluster-walltime", "two days",
              "--results", str(tmp_path / "results")])
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert err.value.code == 2 and len(lines) == 1 and "--cluster-walltime 'two days'" in lines[0], lines
    assert not (tmp_path / "results").exists()


"""One run's entry point, below both the console script (cli.py) and the sweep runner (runner.py)."""
from __future__ import annotations

import traceback
from pathlib import Path


# how a run executes, not what it computes: compiled and eager agree (tests/test_speed.py), so a run
# started eager may resume compiled; recording the std's forces touches no training number or RNG
# (tests/test_std_forces.py), so a run may resume with it on
EXECUTION_KEYS = ("compile", "record_std_forces")


def changed_keys(previous: dict, current: dict) -> list[str]:
    """The settings in which a run folder's config.json differs from `current`.

    A key the earlier run did not know (added to the harness since) counts as unchanged when it
    holds its default, so a harness update does not orphan finished runs; EXECUTION_KEYS never count.
    """
    from mave.config import Config
    defaults = Config().to_dict()
    out = []
    for key in sorted(set(previous) | set(current)):
        if key in EXECUTION_KEYS or (key not in previous and current.get(key) == defaults.get(key)):
            continue
        if previous.get(key) != current.get(key):
            out.append(key)
    return out


def run_one(algo: str, env: str, seed: int, profile: str, steps: int | None, sets: list[str],
            results: Path) -> Path:
    """Validate everything, then train one run into its folder (resuming if it was cut short).

    A failure leaves its traceback in the folder's error.txt and propagates.
    """
    from mave import runlog
    from mave.config import parse_set
    from mave.errors import RunFolderError

    from .spec import build_config, check_writable, run_dir

    cfg = build_config(algo, env, seed, profile, steps, parse_set(sets))
    check_writable(results)
    # torch loads only once the input is known good, so a mistake is answered at once
    from baselines.registry import make_run

    folder = run_dir(results, cfg)
    previous = runlog.read_config(folder)
    changed = changed_keys(previous, cfg.to_dict()) if previous is not None else []
    if changed:
        raise RunFolderError(f"{folder} holds a run with other settings ({', '.join(changed)}); "
                             "remove it or choose another RESULTS")
    if runlog.is_done(folder):
        print(f"{folder} is complete; nothing to do")
        return folder
    trainer = make_run(cfg, folder)
    with runlog.exclusive(folder):
        if runlog.is_done(folder):  # finished by another process while this one waited
            return folder
        trainer.prepare()  # reads the checkpoint: a damaged folder is refused before anything changes
        (folder / "error.txt").unlink(missing_ok=True)
        try:
            trainer.run()
        except Exception:
            runlog.atomic_write(folder / "error.txt", traceback.format_exc())
            raise
    return folder

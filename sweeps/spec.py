"""From names on the command line to a resolved Config: profiles and algorithms are data files."""
from __future__ import annotations

import os
from pathlib import Path

import yaml

from baselines.checks import check as agent_check
from mave.config import Config, resolve
from mave.errors import ConfigError
from mave.envs import check_env_id

HERE = Path(__file__).resolve().parent
PROFILES = HERE / "profiles"


def _read_yaml(path: Path) -> dict:
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path} must hold a mapping of config keys")
    return data


def algorithms() -> dict[str, dict]:
    return _read_yaml(HERE / "algorithms.yaml")


def profile_names() -> list[str]:
    return sorted(p.stem for p in PROFILES.glob("*.yaml"))


def load_profile(name: str) -> dict:
    """A profile's config keys, without its `sweep:` section (the default scope of a sweep)."""
    return {k: v for k, v in _profile_file(name).items() if k != "sweep"}


def profile_sweep_scope(name: str) -> dict:
    """The profile's default `tasks` / `seeds` for a sweep, where it narrows the grid's."""
    return _profile_file(name).get("sweep", {}) or {}


def _profile_file(name: str) -> dict:
    path = PROFILES / f"{name}.yaml"
    if not path.exists():
        raise ConfigError(f"unknown profile '{name}'; choose one of: {', '.join(profile_names())}")
    return _read_yaml(path)


def grid_names() -> list[str]:
    return sorted(p.stem for p in (HERE / "grids").glob("*.yaml"))


def load_grid(name: str) -> dict:
    path = HERE / "grids" / f"{name}.yaml"
    if not path.exists():
        raise ConfigError(f"unknown grid '{name}'; choose one of: {', '.join(grid_names())}")
    return _read_yaml(path)


def load_readings(name: str) -> dict:
    """A file of sweeps/readings/: one grid and profile swept under several sets of --set keys."""
    path = HERE / "readings" / f"{name}.yaml"
    if not path.exists():
        names = sorted(p.stem for p in (HERE / "readings").glob("*.yaml"))
        raise ConfigError(f"unknown readings file '{name}'; choose one of: {', '.join(names)}")
    return _read_yaml(path)


def check_algo(algo: str) -> dict:
    table = algorithms()
    if algo not in table:
        raise ConfigError(f"unknown algorithm '{algo}'; choose one of: {', '.join(table)}")
    return table[algo]


def build_config(algo: str, env: str, seed: int, profile: str, steps: int | None = None,
                 overrides: dict | None = None) -> Config:
    """The run's Config. Keys apply in this order, each later one winning over the ones before:
    1. Table 1 (mave/config.py's defaults);
    2. the algorithm's preset (sweeps/algorithms.yaml);
    3. the profile (sweeps/profiles/);
    4. STEPS (`total_steps`);
    5. the per-task overrides (`env_overrides`) of the run's task, the preset's and the profile's
       merged (the profile's entry for a key wins over the preset's): so a preset's per-task key
       wins over the profile's plain key (mbpo-ref's HalfCheetah-v5 `updates_per_step: 40` stands
       under any profile);
    6. --set;
    then what is derived: `t1_fraction` sets t1, `warmup_scale` scales warmup_steps."""
    preset = check_algo(algo)
    check_env_id(env)
    layers = [{"algo": algo, "env": env, "seed": seed, "profile": profile}, preset, load_profile(profile)]
    if steps is not None:
        layers.append({"total_steps": steps})
    cfg = resolve(*layers, last=overrides)
    agent_check(cfg)  # what the agent itself supports (baselines/checks.py)
    return cfg


def run_folder(results: Path, profile: str, algo: str, env: str, seed: int) -> Path:
    """docs/USAGE.md "What a run writes": <results>/<profile>/<algo>/<env>/seed_<n>/."""
    return Path(results) / profile / algo / env / f"seed_{seed}"


def run_dir(results: Path, cfg: Config) -> Path:
    return run_folder(results, cfg.profile, cfg.algo, cfg.env, cfg.seed)


def check_writable(results: Path) -> None:
    """RESULTS must be creatable and writable; checked before anything is written."""
    path = Path(results).absolute()
    probe = path
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(f"results folder '{results}' cannot be written ({probe} is not a writable folder); "
                          "choose another RESULTS")

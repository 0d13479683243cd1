"""Find every eval.csv under a results folder and return one tidy DataFrame.

Each run carries its identity (profile, algo, env, seed, decided by `run_identity` alone), its
state (`complete` with DONE, `failed` with error.txt, else `unfinished`: in progress, or stopped
before its end) and what its config.json says of T1 and its budget, so statistics can count
complete runs only (docs/DESIGN.md "Reliability").
"""
from __future__ import annotations

import csv
import io
import json
import multiprocessing
import os
import sys
import warnings
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
from pandas.api.types import union_categoricals

# docs/USAGE.md "What a run writes"; tests/test_analysis.py checks it against the writer's list.
COLUMNS = ["algo", "env", "seed", "step", "phase", "return_mean", "return_std", "return_min",
           "return_max", "length_mean", "k", "q_bias", "model_state_mse", "model_reward_mse",
           "critic_loss", "actor_loss", "wall_time_s", "sps", "policy_std"]
# the columns before policy_std was added: such a file is named as old, not as corrupt
OLD_COLUMNS = COLUMNS[:-1]
STRINGS = ("algo", "env", "phase")  # categorical columns: cheap to concatenate and to group by
NUMERIC = [c for c in COLUMNS if c not in STRINGS]
PARALLEL_FROM = 64  # files; fewer are read in this process, where starting workers would cost more
RUN_COLUMNS = ["profile", "status", "t1", "total_steps"]  # added per run by load_runs


class SkippedFile(UserWarning):
    """A file that is not a valid eval.csv; named, then left out."""


class DuplicateRun(UserWarning):
    """Two folders that hold the same (profile, algo, env, seed); the first is kept."""


def check_columns(header: list[str]) -> None:
    """ValueError naming what is wrong with a header: an old file, missing, extra or reordered columns."""
    if header == COLUMNS:
        return
    if header == OLD_COLUMNS:
        raise ValueError("written by an older harness, without the policy_std column (docs/USAGE.md, What a run writes); "
                         "rerun it, or append an empty policy_std column to draw it")
    missing = [c for c in COLUMNS if c not in header]
    extra = [c for c in header if c not in COLUMNS]
    parts = ([f"missing {', '.join(missing)}"] if missing else []) + ([f"extra {', '.join(extra)}"] if extra else [])
    raise ValueError("columns are not those of docs/USAGE.md, What a run writes: " + ("; ".join(parts) if parts else
                                                        "the right names in another order"))


def read_eval_csv(path: Path) -> pd.DataFrame:
    """One run's rows, or ValueError saying what is wrong with the file.

    pandas' C parser reads the file; a row with a missing field (which pandas would pad with NaN)
    is caught by counting the separators, a row with one too many by the parser itself.
    """
    try:
        data = Path(path).read_bytes()
        data = data[3:] if data.startswith(b"\xef\xbb\xbf") else data  # a BOM is not part of a name
        header_end = data.find(b"\n")
        header = data[: header_end if header_end >= 0 else len(data)].decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"unreadable ({type(err).__name__})") from None
    if not data.strip():
        raise ValueError("empty file")
    if not data.endswith(b"\n"):
        raise ValueError("the last line is incomplete (half-written?)")
    data = data.rstrip() + b"\n"  # trailing blank lines carry nothing
    check_columns(next(csv.reader([header.rstrip("\r")])))
    body = data[header_end + 1:]
    if not body:
        raise ValueError("no rows")
    if body.count(b",") != (len(COLUMNS) - 1) * body.count(b"\n"):  # the slow search only when broken
        lines = body.split(b"\n")
        short = next((i for i, line in enumerate(lines, start=2) if line.count(b",") != len(COLUMNS) - 1), 2)
        raise ValueError(f"line {short} is incomplete (half-written?)")
    try:
        df = pd.read_csv(io.BytesIO(data), dtype={c: "category" for c in STRINGS},
                         keep_default_na=False, na_values=[""], engine="c")
    except (pd.errors.ParserError, ValueError, UnicodeDecodeError) as err:
        raise ValueError(f"unparseable ({str(err).splitlines()[0]})") from None
    for col, dtype in df.dtypes[NUMERIC].items():
        if dtype.kind not in "fiub":
            raise ValueError(f"non-numeric value in column '{col}' (half-written?)")
    if df[["algo", "env", "seed", "step", "return_mean"]].isna().any().any():
        raise ValueError("a row lacks algo, env, seed, step or return_mean (half-written?)")
    return df  # seed and step become ints once, in assemble


class RunTable(NamedTuple):
    """One run's rows as load_runs stacks them: the numeric columns as one (columns, rows) array,
    the string ones as categoricals. Cheap to send back from a worker, and to stack."""
    numeric: np.ndarray
    strings: dict


def read_or_reason(path: Path) -> RunTable | str:
    """read_eval_csv's rows as a RunTable, or what is wrong with the file."""
    try:
        df = read_eval_csv(path)
    except ValueError as err:
        return str(err)
    return RunTable(np.stack([df[c].to_numpy(dtype=float) for c in NUMERIC]), {c: df[c].array for c in STRINGS})


def read_all(paths: list[Path]) -> list[RunTable | str]:
    """read_or_reason for each path, in order; a large grid is parsed on every core (pandas' parser
    holds the GIL, so threads would not help: 400 files took 5.7 s in one process here, 2.6 s in two)."""
    workers = min(os.cpu_count() or 1, 8)
    if len(paths) < PARALLEL_FROM or workers < 2:
        return [read_or_reason(p) for p in paths]
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        return list(pool.map(read_or_reason, paths, chunksize=max(1, len(paths) // (4 * workers))))


def run_identity(path: Path, results: Path) -> tuple[str, str, str, int] | None:
    """(profile, algo, env, seed) of an eval.csv from the layout of docs/USAGE.md "What a run writes"
    <profile>/<algo>/<env>/seed_<n>/eval.csv; RESULTS may be the profile's own folder.
    None for a file outside that layout."""
    results = Path(results)
    parts = Path(path).relative_to(results).parts
    if len(parts) >= 5:
        profile, algo, env, seed_dir = parts[-5:-1]
    elif len(parts) == 4:
        (algo, env, seed_dir), profile = parts[:3], results.resolve().name
    else:
        return None
    if not seed_dir.startswith("seed_") or not seed_dir[5:].isdigit():
        return None
    return profile, algo, env, int(seed_dir[5:])


def run_state(folder: Path) -> str:
    if (folder / "DONE").exists():
        return "complete"
    return "failed" if (folder / "error.txt").exists() else "unfinished"


def complete_runs(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of complete runs (DONE written), the only ones statistics use (docs/DESIGN.md "Reliability")."""
    return df[df["status"] == "complete"] if "status" in df else df


def run_meta(folder: Path) -> dict | None:
    """A run's config.json (runlog.write_config) as a dict, or None where it is missing or unreadable."""
    try:
        meta = json.loads((folder / "config.json").read_text())
    except (OSError, ValueError):
        return None
    return meta if isinstance(meta, dict) else None


def run_config(folder: Path) -> dict:
    return (run_meta(folder) or {}).get("config") or {}


def run_configs(results: Path, profile: str) -> dict[tuple[str, str, int], dict]:
    """{(algo, env, seed): the config its config.json recorded} for the runs of `profile`."""
    found = {}
    for path in sorted((Path(results) / profile).glob("*/*/seed_*/config.json")):
        algo, env, seed = path.parts[-4], path.parts[-3], int(path.parts[-2].removeprefix("seed_"))
        found[(algo, env, seed)] = run_config(path.parent)
    return found


# config keys in which runs of one algorithm may differ: which code trains a run, how the same
# update is executed, and the run's seed
NOT_SETTINGS = frozenset({"algo", "agent", "seed", "compile", "device"})


def recorded_settings(configs: list[dict]) -> dict[str, set[str]]:
    """{setting: the values (as JSON) the runs recorded}, NOT_SETTINGS aside; a key that only some
    runs recorded (added to the config after the others ran) has the values of those that did."""
    values: dict[str, set[str]] = {}
    for cfg in configs:
        for key, value in cfg.items():
            if key not in NOT_SETTINGS:
                values.setdefault(key, set()).add(json.dumps(value, sort_keys=True))
    return values


def version_counts(results: Path) -> dict[str, dict[str, int]]:
    """Per package (and "cpu"), how many runs' config.json recorded each version (runlog.write_config):
    those of the machine that trained each run, which a record trained over several sessions may
    mix. A run that recorded no version of a package some other run did counts as "not recorded"."""
    metas = [run_meta(path.parent) for path in sorted(Path(results).rglob("config.json"))]
    recorded = [meta.get("versions") or {} for meta in metas if meta is not None]
    packages = {package for versions in recorded for package, version in versions.items() if version}
    counts: dict[str, Counter] = {package: Counter() for package in packages}
    for versions in recorded:
        for package in packages:
            counts[package][str(versions.get(package) or "not recorded")] += 1
    return {package: dict(found) for package, found in counts.items()}


def versions_words(results: Path) -> str:
    """"gymnasium 1.4.0, mujoco 4.0.1 (7 runs) and 4.1.0 (28 runs), ...", or "not recorded"."""
    parts = []
    for package, found in sorted(version_counts(results).items()):
        if len(found) == 1:
            parts.append(f"{package} {next(iter(found))}")
        else:
            parts.append(f"{package} " + " and ".join(f"{v} ({n} runs)" for v, n in sorted(found.items())))
    return ", ".join(parts) or "not recorded"


COSTS_FILE = "plan_costs.csv"  # `mave plan --costs`: one run's core-hours per (algorithm, task)


def read_costs(results: Path, profile: str) -> dict[tuple[str, str], float]:
    """One run's core-hours by make plan per (algorithm, task), which a figure names beside a curve
    it has no run of: <results>/<profile>/plan_costs.csv where `mave plan --costs` wrote one, else empty."""
    path = Path(results) / profile / COSTS_FILE
    if not path.exists():
        return {}
    costs = pd.read_csv(path).dropna(subset=["core_hours_a_run"])
    return {(r.algo, r.env): float(r.core_hours_a_run) for r in costs.itertuples()}


def profiles_present(results: Path) -> list[str]:
    """The profiles of the runs below `results`, as `run_identity` reads them."""
    found = {run_identity(p, results) for p in Path(results).rglob("eval.csv")}
    return sorted({ident[0] for ident in found if ident})


def load_runs(results: str | Path, profile: str | None = None, strict: bool = False) -> pd.DataFrame:
    """Every valid eval.csv below `results` (optionally of one profile), with RUN_COLUMNS added.

    A malformed file is named in a SkippedFile warning and left out, or with `strict` raises
    ValueError naming it. A second copy of a run is named in a DuplicateRun warning and left out.
    """
    results = Path(results)
    found = [(path, run_identity(path, results)) for path in sorted(results.rglob("eval.csv"))]
    found = [(path, ident) for path, ident in found
             if ident is not None and (profile is None or ident[0] == profile)]
    tables, seen, runs = [], {}, []
    for (path, ident), table in zip(found, read_all([path for path, _ in found])):
        if isinstance(table, str):
            if strict:
                raise ValueError(f"{path}: {table}")
            warnings.warn(f"skipping {path}: {table}", SkippedFile, stacklevel=2)
            continue
        if ident in seen:
            warnings.warn(f"skipping {path}: a second copy of {'/'.join(map(str, ident))}, "
                          f"already read from {seen[ident]}", DuplicateRun, stacklevel=2)
            continue
        seen[ident] = path
        cfg = run_config(path.parent)
        tables.append(table)
        runs.append((ident[0], run_state(path.parent), cfg.get("t1"), cfg.get("total_steps"),
                     table.numeric.shape[1]))
    if not tables:
        return pd.DataFrame(columns=["profile", *COLUMNS, *RUN_COLUMNS[1:]])
    return assemble(tables, runs)


def assemble(tables: list[RunTable], runs: list[tuple]) -> pd.DataFrame:
    """One frame from the runs': the numeric columns stacked as one block, the categorical ones
    united, and the per-run columns repeated over each run's rows as codes (plain concat would
    turn categoricals into objects, and is several times slower)."""
    lengths = np.array([r[-1] for r in runs])
    # one (columns, rows) array, which pandas takes as its block without copying it again
    block = np.concatenate([t.numeric for t in tables], axis=1)
    df = pd.DataFrame(block.T, columns=NUMERIC, copy=False)
    df["seed"] = df["seed"].astype(int)
    df["step"] = df["step"].astype(int)

    def per_run(values: list) -> pd.Categorical:
        categories = sorted(set(values))
        codes = np.repeat([categories.index(v) for v in values], lengths)
        return pd.Categorical.from_codes(codes, categories)
    # inserted one by one: building a new frame from columns would copy the float block again
    df.insert(0, "profile", per_run([r[0] for r in runs]))
    for col in STRINGS:
        df.insert(COLUMNS.index(col) + 1, col, union_categoricals([t.strings[col] for t in tables], ignore_order=True))
    df["status"] = per_run([r[1] for r in runs])
    for i, col in ((2, "t1"), (3, "total_steps")):
        df[col] = np.repeat(np.array([np.nan if r[i] is None else r[i] for r in runs], dtype=float), lengths)
    return df


RECORD_FILES = ("eval.csv", "config.json", "run.log", "DONE", "model_terminals.csv", "std_forces.csv", "model_fits.csv")


def copy_record(results: Path, dest: Path, profile: str, done_only: bool = False) -> int:
    """A run's record files (RECORD_FILES, never a checkpoint) for every run of the profile, into
    dest under the same layout (docs/validation, docs/evidence); with `done_only`, finished runs only.
    An unfinished run that has got less far than the record's copy of it (a run restarted from step
    0 after its checkpoint was lost) leaves the record's copy as it is, with a warning."""
    import shutil
    n = 0
    for path in sorted((Path(results) / profile).glob("*/*/seed_*/eval.csv")):
        run = path.parent
        done = (run / "DONE").exists()
        if done_only and not done:
            continue
        target = Path(dest) / run.relative_to(results)
        if target.resolve() == run.resolve():
            n += 1
            continue
        kept, got = (0 if done else last_step(target / "eval.csv")), last_step(path)
        if kept > got:
            print(f"warning: kept {target}: it reached step {kept}, the unfinished {run} only {got}", file=sys.stderr)
            continue
        target.mkdir(parents=True, exist_ok=True)
        for name in RECORD_FILES:
            if (run / name).exists():
                shutil.copy2(run / name, target / name)
        n += 1
    return n


def last_row(path: Path) -> dict | None:
    """An eval.csv's last row as read (strings), or None for a missing, unreadable or empty file."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error):
        return None
    return rows[-1] if rows else None


def last_step(path: Path) -> int:
    """The step of an eval.csv's last row (0 for a missing or empty file)."""
    row = last_row(path)
    return int(float(row["step"])) if row else 0

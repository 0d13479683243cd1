"""What a run writes (docs/USAGE.md "What a run writes"): eval.csv, config.json, DONE; every file through temp + rename."""
from __future__ import annotations

import contextlib
import csv
import fcntl
import io
import json
import math
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

from .errors import RunFolderError

COLUMNS = ["algo", "env", "seed", "step", "phase", "return_mean", "return_std", "return_min",
           "return_max", "length_mean", "k", "q_bias", "model_state_mse", "model_reward_mse",
           "critic_loss", "actor_loss", "wall_time_s", "sps", "policy_std"]


def atomic_write(path: Path, data: bytes | str) -> None:
    """Write to a temp file beside `path`, then rename over it: readers never see half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def format_cell(value) -> str:
    """Empty for a column that does not apply, never a made-up number."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(float(value)) if math.isfinite(value) else ""
    return str(value)


def write_table(path: Path, columns: list[str], rows: list[dict]) -> None:
    """A small CSV of `rows` (values through format_cell), written atomically."""
    lines = [",".join(columns)] + [",".join(format_cell(row[c]) for c in columns) for row in rows]
    atomic_write(path, "\n".join(lines) + "\n")


def record_by_step(path: Path, columns: list[str], rows: list[dict]) -> None:
    """`rows` into the CSV at `path`, replacing any rows of the same step: a run resumed from a
    checkpoint redoes the steps after it, and so writes their rows again."""
    steps = {str(row["step"]) for row in rows}
    kept = []
    if path.exists():
        with open(path, newline="") as f:
            kept = [r for r in csv.DictReader(f) if r["step"] not in steps]
    write_table(path, columns, kept + rows)  # kept rows are strings already: format_cell keeps them


def cpu_fields(cpuinfo: str | None = None) -> dict[str, str]:
    """The first processor's fields of /proc/cpuinfo (or of `cpuinfo`), {} where there is none."""
    if cpuinfo is None:
        cpuinfo = ""
        with contextlib.suppress(OSError):
            cpuinfo = Path("/proc/cpuinfo").read_text()
    fields: dict[str, str] = {}
    for line in cpuinfo.splitlines():
        if not line.strip():
            break
        key, sep, value = line.partition(":")
        if sep:
            fields.setdefault(key.strip(), value.strip())
    return fields


def instruction_set() -> str:
    """"AVX2", "AVX512": the instruction set ATen's CPU kernels dispatch to on this machine."""
    import torch
    return torch.backends.cpu.get_cpu_capability()


def cpu_words(fields: dict[str, str] | None = None) -> str:
    """"AMD EPYC (AVX2)": the CPU and the instruction set torch's kernels use, which moves a run's
    float32 digits (a run repeats exactly on one kind of CPU only)."""
    fields = fields if fields is not None else cpu_fields()
    model = fields.get("model name") or platform.processor() or platform.machine()
    return f"{model} ({instruction_set()})"


def cpu_kind(fields: dict[str, str] | None = None) -> str:
    """"GenuineIntel-6-AVX512": vendor, family and ATen's instruction set, which together fix the
    BLAS kernels and so a run's last digits: two runs of one config repeat exactly on one kind."""
    fields = fields if fields is not None else cpu_fields()
    return f"{fields.get('vendor_id', 'unknown')}-{fields.get('cpu family', 'unknown')}-{instruction_set()}"


def package_versions() -> dict:
    """What a run's numbers depend on besides its config: python, the packages and the CPU."""
    from importlib.metadata import PackageNotFoundError, version
    fields = cpu_fields()
    out = {"python": platform.python_version(), "cpu": cpu_words(fields), "cpu_kind": cpu_kind(fields)}
    for name in ("torch", "numpy", "gymnasium", "mujoco", "stable-baselines3"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


def git_commit() -> str | None:
    try:
        res = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).resolve().parent)
        return res.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


class RunLog:
    """The rows of one run's eval.csv, kept in memory and rewritten whole after each append."""

    def __init__(self, run_dir: Path):
        self.run_dir = Path(run_dir)
        self.csv_path = self.run_dir / "eval.csv"
        self.rows: list[dict] = []

    def load(self, keep: int) -> None:
        """On resume: the first `keep` rows already written (those the checkpoint knows of)."""
        with open(self.csv_path, newline="") as f:
            rows = list(csv.DictReader(f))
        if len(rows) < keep:
            raise RuntimeError(f"{self.csv_path} has {len(rows)} rows but its checkpoint expects {keep}")
        self.rows = rows[:keep]

    def append(self, row: dict) -> None:
        self.rows.append({c: format_cell(row.get(c)) for c in COLUMNS})
        self.flush()

    def flush(self) -> None:
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(self.rows)
        atomic_write(self.csv_path, buf.getvalue())


def write_config(run_dir: Path, config: dict, **extra) -> None:
    """config.json at a run's start: its config, versions, commit, and what `extra` adds (the products' backend)."""
    write_meta(run_dir, {"config": config, "versions": package_versions(), "git_commit": git_commit(), **extra})


def write_meta(run_dir: Path, meta: dict) -> None:
    atomic_write(Path(run_dir) / "config.json", json.dumps(meta, indent=2, sort_keys=True) + "\n")


def record_resume(run_dir: Path, step: int) -> None:
    """A resume's step and commit, added to config.json's `resumes` (the rest stays as started), so
    a run trained over several sessions names every commit it ran at."""
    meta = read_meta(run_dir)
    if meta is None:
        return
    meta.setdefault("resumes", []).append({"step": int(step), "git_commit": git_commit(),
                                           "at": time.strftime("%Y-%m-%d %H:%M:%S")})
    write_meta(run_dir, meta)


def versions_changed(run_dir: Path) -> str:
    """"mujoco 4.0.1 -> 4.1.0, ..." where this process's versions (or CPU) differ from those the
    run's config.json recorded at its start (a resume in a rebuilt venv), else ""."""
    try:
        started = (read_meta(run_dir) or {}).get("versions") or {}
    except (OSError, ValueError):
        return ""
    now = package_versions()
    return ", ".join(f"{k} {v} -> {now.get(k)}" for k, v in sorted(started.items()) if now.get(k) != v)


def read_meta(run_dir: Path) -> dict | None:
    """The whole of a run's config.json (its config, versions and start), or None without one."""
    path = Path(run_dir) / "config.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())


def read_config(run_dir: Path) -> dict | None:
    """A run's resolved config from its config.json, or None without one."""
    meta = read_meta(run_dir)
    return None if meta is None else meta["config"]


def write_heartbeat(run_dir: Path, step: int, total_steps: int, phase: str, sps: float | None,
                    wall_time_s: float) -> None:
    """heartbeat.json: how far a run has got, rewritten atomically at every evaluation (and at
    its start), so a sweep's bar and `mave status` see progress inside runs."""
    beat = {"step": step, "total_steps": total_steps, "phase": phase, "sps": sps,
            "wall_time_s": round(wall_time_s, 3), "updated": time.time()}
    atomic_write(Path(run_dir) / "heartbeat.json", json.dumps(beat, sort_keys=True) + "\n")


def read_heartbeat(run_dir: Path) -> dict | None:
    try:
        return json.loads((Path(run_dir) / "heartbeat.json").read_text())
    except (OSError, ValueError):
        return None


def mark_done(run_dir: Path, summary: dict) -> None:
    atomic_write(Path(run_dir) / "DONE", json.dumps(summary, sort_keys=True) + "\n")


def is_done(run_dir: Path) -> bool:
    return (Path(run_dir) / "DONE").exists()


@contextlib.contextmanager
def exclusive(run_dir: Path, wait_s: float = 30.0):
    """Hold the run folder's lock, so two processes never train one run at once.

    The kernel drops the lock when its holder dies, even by SIGKILL; waiting a little lets a
    rerun start while a killed sweep's workers are still exiting.
    """
    Path(run_dir).mkdir(parents=True, exist_ok=True)
    with open(Path(run_dir) / ".lock", "w") as handle:
        deadline = time.monotonic() + wait_s
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise RunFolderError(f"{run_dir} is being trained by another process") from None
                time.sleep(0.5)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)

"""SEEDS=0-9, 0,3,5 or 2, and a grid's per-arm seeds (`seeds_of`) and planned runs."""
from __future__ import annotations

from mave.errors import ConfigError


def parse_seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in str(text).split(","):
        part = part.strip()
        lo, dash, hi = part.partition("-")
        try:
            first, last = (int(lo), int(hi)) if dash else (int(part), int(part))
        except ValueError:
            raise ConfigError(f"SEEDS takes forms like 0-9, 0,3,5 or 2; got {text!r}") from None
        if first < 0 or last < first:
            raise ConfigError(f"SEEDS range {part!r} is empty or negative; write it low-high, e.g. 0-9")
        out.extend(s for s in range(first, last + 1) if s not in out)
    return out


def seeds_of(table: dict) -> dict[str, dict[str, set[int]]]:
    """A grid's `seeds_of`: algorithm -> task -> its seeds ("*": every task of the grid).

    `algo: 0-2` narrows an algorithm to those seeds on every task; `algo: {Hopper-v5: 0-9}` runs it
    on the tasks named alone, each with its own seeds.
    """
    out = {}
    for algo, value in (table.get("seeds_of") or {}).items():
        if isinstance(value, dict):
            out[algo] = {task: set(parse_seeds(str(v))) for task, v in value.items()}
        else:
            out[algo] = {"*": set(parse_seeds(str(value)))}
    return out


def arm_seeds(narrowed: dict[str, dict[str, set[int]]], algo: str, task: str, every) -> set[int]:
    """The seeds `algo` runs on `task`: its `seeds_of` entry (`narrowed`), else `every`."""
    if algo not in narrowed:
        return set(every)
    return narrowed[algo].get(task, narrowed[algo].get("*", set()))


def planned_runs(grid: dict) -> dict[tuple[str, str], int]:
    """(arm, task) -> the runs a grid plans for it: its `seeds_of`, else the grid's seeds."""
    narrowed, every = seeds_of(grid), parse_seeds(str(grid.get("seeds", "0")))
    return {(algo, env): len(arm_seeds(narrowed, algo, env, every))
            for algo in grid.get("algos", []) for env in grid.get("tasks", [])}

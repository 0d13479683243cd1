"""SEEDS=0-9, 0,3,5 or 2."""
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

"""The generated parts of the docs pages: a table as Markdown, and a marked section put in place."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


def markdown(df: pd.DataFrame, digits: int = 1) -> str:
    """A DataFrame as a GitHub Markdown table (pandas' to_markdown needs tabulate)."""
    def cell(v):
        if isinstance(v, tuple):
            return "[" + ", ".join(cell(x) for x in v) + "]"
        if isinstance(v, (float, np.floating)):
            return "" if np.isnan(v) else f"{v:.{digits}f}"
        return str(v)
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def steps_words(steps: float) -> str:
    """A budget in words: "100k steps", "1M steps", "1.5M steps"."""
    return f"{steps / 1e6:g}M steps" if steps >= 1e6 else f"{steps / 1000:g}k steps"


def plural(n: int, noun: str) -> str:
    """`noun` as counted by `n`: "run" for 1, "runs" otherwise."""
    return noun if n == 1 else noun + "s"


def hours_words(hours: float) -> str:
    """Core-hours in two significant digits below 100 and whole above: "0.13", "6.6", "125"."""
    return f"{hours:.2g}" if hours < 100 else f"{hours:.0f}"


def put_marked(text: str, begin: str, end: str, section: str) -> str:
    """`text` with `section` (which starts with `begin` and ends with `end`) in place of its marked
    part, or appended where it has none."""
    if begin in text and end in text:
        before, rest = text.split(begin, 1)
        return before + section + rest.split(end, 1)[1]
    return text.rstrip("\n") + ("\n\n" if text.strip() else "") + section + "\n"


def write_atomic(doc: Path, text: str) -> None:
    """Written to a temporary file and renamed, so no reader sees half a page."""
    doc = Path(doc)
    doc.parent.mkdir(parents=True, exist_ok=True)
    tmp = doc.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(doc)


def update_marked(doc: Path | None, begin: str, end: str, section: str) -> bool:
    """Put `section` in place of the marked part of `doc` where `doc` exists and has its markers
    (the README's generated bullets); otherwise leave it alone. Whether it was written."""
    text = Path(doc).read_text() if doc is not None and Path(doc).exists() else ""
    if begin not in text or end not in text:
        return False
    write_atomic(doc, put_marked(text, begin, end, section))
    return True


def replace_marked(doc: Path, begin: str, end: str, section: str, head: str = "") -> None:
    """Put `section` in place of the marked part of `doc`, keeping the hand-written text around it;
    appended, after `head` for a new file, where there is none (`put_marked`, `write_atomic`)."""
    doc = Path(doc)
    write_atomic(doc, put_marked(doc.read_text() if doc.exists() else head, begin, end, section))

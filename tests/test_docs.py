"""The README and docs/USAGE.md cannot go stale silently: every `make` target they name exists,
and every example marked `# seconds` runs (with RESULTS and FIGURES moved to a temporary folder)."""
import re
import shlex
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "docs" / "USAGE.md"]


def code_lines(path: Path) -> list[str]:
    """The lines inside the ``` blocks of a Markdown file."""
    out, inside = [], False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            inside = not inside
        elif inside:
            out.append(line)
    return out


def make_targets() -> set[str]:
    text = (ROOT / "Makefile").read_text()
    targets = set()
    for line in text.splitlines():
        m = re.match(r"^([A-Za-z0-9][A-Za-z0-9 _.-]*):(?!=)", line)
        if m:
            targets.update(m.group(1).split())
    return targets


def named_targets(path: Path) -> set[str]:
    """`make X` in code blocks and in `inline code` anywhere in the file."""
    text = path.read_text()
    return set(re.findall(r"(?:^|`|\s)make ([a-z][a-z0-9-]*)", text, flags=re.M))


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_make_target_named_exists(doc):
    missing = named_targets(doc) - make_targets()
    assert not missing, f"{doc.name} names make targets the Makefile lacks: {sorted(missing)}"
    assert named_targets(doc), "the test found no make command in the file"


def quick_examples() -> list[tuple[str, str]]:
    return [(doc.name, line.split("#")[0].strip()) for doc in DOCS for line in code_lines(doc)
            if line.rstrip().endswith("# seconds")]


def test_the_quick_examples_run_in_document_order(tmp_path):
    examples = quick_examples()
    assert len(examples) >= 4, examples
    for doc, command in examples:
        args = shlex.split(command) + [f"RESULTS={tmp_path / 'results'}", f"FIGURES={tmp_path / 'figures'}"]
        res = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, f"{doc}: {command}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}"
    assert (tmp_path / "results" / "smoke" / "mave" / "Hopper-v5" / "seed_0" / "DONE").exists()
    assert (tmp_path / "figures" / "figure2.png").exists()

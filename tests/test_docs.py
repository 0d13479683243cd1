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


def committed_figures() -> dict[str, int]:
    return {str(p): p.stat().st_mtime_ns for p in (ROOT / "paper_figures").rglob("*") if p.is_file()}


def test_the_quick_examples_run_in_document_order_and_leave_the_committed_figures_alone(tmp_path):
    """Each `# seconds` example runs as written (RESULTS moved to a temporary folder, FIGURES left
    unset): the smoke sweep draws beside its runs and never over paper_figures/."""
    examples = quick_examples()
    assert len(examples) >= 4, examples
    before = committed_figures()
    for doc, command in examples:
        args = shlex.split(command) + [f"RESULTS={tmp_path / 'results'}"]
        res = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, f"{doc}: {command}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}"
    assert (tmp_path / "results" / "smoke" / "mave" / "Hopper-v5" / "seed_0" / "DONE").exists()
    assert (tmp_path / "results" / "smoke" / "figures" / "figure2.png").exists()
    assert committed_figures() == before and before


def tracked_text_files() -> list[Path]:
    """The repository's own text: code, configs and pages (not the run records' CSVs and logs)."""
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    keep = (".py", ".md", ".yaml", ".toml", ".ipynb", ".txt", ".cfg")
    skip = ("docs/evidence/", "docs/validation/", "docs/fidelity", "docs/bench-runs/", "tests/data/")
    return [ROOT / n for n in names if (n.endswith(keep) or n in ("Makefile", ".gitignore", ".ci/run"))
            and not n.startswith(skip) and (ROOT / n).exists()]


def test_the_repository_stands_alone():
    """No file points outside the clone: the team's workspace, its design sections or its issues."""
    outside = re.compile(r"\.\./" + "shared|" + r"\bDESIGN(?:\.md)? (?:section )?\d|\bissues? #?\d+", re.I)
    found = [f"{p.relative_to(ROOT)}:{i}: {line.strip()[:80]}" for p in tracked_text_files()
             for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1) if outside.search(line)]
    assert not found, "references a reader of the clone cannot open:\n" + "\n".join(found)


def anchor(heading: str) -> str:
    """GitHub's anchor for a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def headings(page: Path) -> list[str]:
    return [line.lstrip("#").strip() for line in page.read_text().splitlines() if line.startswith("#")]


def numbered(heading: str) -> range:
    """The reading numbers a heading covers: "8. The policy" 8, "14.-16. Baselines" 14-16."""
    m = re.match(r"(\d+)\.(?:-(\d+)\.)?", heading)
    return range(int(m.group(1)), int(m.group(2) or m.group(1)) + 1) if m else range(0)


def test_every_link_and_section_reference_resolves():
    """Markdown links to files (and their anchors) exist, and a page named with a section number or
    a quoted heading (as the code cites docs/REPRODUCTION.md 8) has that section."""
    broken = []
    for page in tracked_text_files():
        text = page.read_text(errors="replace")
        if page.suffix == ".md":
            for target in re.findall(r"\]\(([^)\s]+)\)", text):
                if re.match(r"[a-z]+://|mailto:", target):
                    continue
                path, _, frag = target.partition("#")
                dest = (page.parent / path).resolve() if path else page
                if not dest.exists():
                    broken.append(f"{page.name}: link {target}")
                elif frag and dest.suffix == ".md" and frag not in {anchor(h) for h in headings(dest)}:
                    broken.append(f"{page.name}: anchor {target}")
        for name, number, title in re.findall(r"docs/([A-Z]+)\.md,? (?:(\d+)\b|\"([^\"]+)\")", text):
            dest = ROOT / "docs" / f"{name}.md"
            if not dest.exists():
                broken.append(f"{page.name}: docs/{name}.md")
                continue
            heads = headings(dest)
            if number and not any(int(number) in numbered(h) for h in heads):
                broken.append(f"{page.name}: docs/{name}.md {number}")
            bare = [re.sub(r"^\d+\.(?:-\d+\.)? ", "", h) for h in heads]
            if title and not any(h.startswith(title.rstrip(".")) for h in heads + bare):
                broken.append(f'{page.name}: docs/{name}.md "{title}"')
    assert not broken, "\n".join(sorted(set(broken)))


# The records this harness still adds to. The 30k validation and fidelity records were committed
# before run logs were kept, and their logs are gone.
RECORDS_WITH_LOGS = [ROOT / "docs" / "evidence", ROOT / "docs" / "validation" / "validate-100k"]


def test_every_committed_run_keeps_its_files_and_no_checkpoint():
    """A committed run holds eval.csv, config.json and run.log; no record holds a checkpoint or a lock."""
    runs = [p.parent for record in RECORDS_WITH_LOGS for p in record.rglob("eval.csv")]
    assert len(runs) > 80
    missing = [f"{run.relative_to(ROOT)}/{name}" for run in runs for name in ("config.json", "run.log")
               if not (run / name).is_file()]
    assert not missing, f"committed runs without their files: {missing[:5]}"
    left = [p for p in (ROOT / "docs").rglob("*") if p.name in ("checkpoint", ".lock", "state.pt")]
    assert not left, f"checkpoints or locks in the record: {left[:5]}"


def equation_map() -> list[tuple[str, list[str]]]:
    """docs/REPRODUCTION.md's equation map: (the paper's cell, the functions named) per row."""
    text = (ROOT / "docs" / "REPRODUCTION.md").read_text()
    section = text.split("## The equations and Algorithm 1 in the code", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1:-1] for line in section.splitlines() if line.startswith("| ") and "`" in line]
    return [(cells[0].strip(), re.findall(r"`([\w.]+)`", cells[2])) for cells in rows]


def resolve(dotted: str):
    import importlib
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


def test_the_equation_map_names_live_functions_whose_docstrings_cite_the_same_number():
    rows = equation_map()
    equations, lines = set(), set()
    for paper, names in rows:
        assert names, paper
        if paper.startswith("Eq."):
            cite = paper.removeprefix("Eq. ")  # "(12)" or "(12)-(14)"
            equations.update(int(n) for n in re.findall(r"\d+", cite))
        else:
            cite = paper
            for a, b in re.findall(r"(\d+)(?:-(\d+))?", paper):
                lines.update(range(int(a), int(b or a) + 1))
        for name in names:
            doc = (resolve(name).__doc__ or "").lower()
            assert cite.lower() in doc, f"{name}'s docstring does not cite {paper}"
    assert equations == set(range(8, 17))  # Eq. (8)-(16)
    assert lines == set(range(1, 23))  # Algorithm 1's 22 lines


def test_the_add_a_variant_example_runs_as_written(tmp_path):
    """docs/USAGE.md "Add a variant", step by step, in a copy of the checkout: its Python block
    appended to mave/ablations.py, its YAML block to sweeps/algorithms.yaml, its make line run."""
    import shutil
    import sys

    usage = (ROOT / "docs" / "USAGE.md").read_text().split("## Add a variant", 1)[1].split("\n## ", 1)[0]
    python_block = usage.split("```python\n", 1)[1].split("```", 1)[0]
    yaml_block = usage.split("```yaml\n", 1)[1].split("```", 1)[0]
    command = next(line for line in usage.splitlines() if line.startswith("make "))
    copy = tmp_path / "checkout"
    for package in ("mave", "baselines", "sweeps", "analysis"):
        shutil.copytree(ROOT / package, copy / package, ignore=shutil.ignore_patterns("__pycache__"))
    with open(copy / "mave" / "ablations.py", "a") as f:
        f.write("\n\n" + python_block)
    with open(copy / "sweeps" / "algorithms.yaml", "a") as f:
        f.write(yaml_block)
    words = dict(w.split("=", 1) for w in shlex.split(command)[2:])
    assert shlex.split(command)[1] == "ablations" and words["SEEDS"] == "0-2"
    env = {**__import__("os").environ, "PYTHONPATH": str(copy), "OMP_NUM_THREADS": "1"}
    res = subprocess.run([sys.executable, "-m", "sweeps.cli", "ablations", "--profile", words["PROFILE"],
                          "--algos", words["ALGOS"], "--tasks", words["TASKS"], "--seeds", words["SEEDS"],
                          "--jobs", "2", "--results", str(tmp_path / "results")],
                         cwd=copy, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    runs = tmp_path / "results" / "smoke" / "mave-lin-rs" / "Hopper-v5"
    assert sorted(p.name for p in runs.glob("seed_*") if (p / "DONE").exists()) == ["seed_0", "seed_1", "seed_2"]
    config = __import__("json").loads((runs / "seed_0" / "config.json").read_text())["config"]
    assert config["ablation"] == "reward_at_real_next_state"
    assert (tmp_path / "results" / "smoke" / "figures" / "figure4.png").exists()

"""One command surface: every make target a user runs is a `mave` verb, and each verb does its target's job."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def make_user_targets() -> dict[str, str]:
    """The Makefile's .PHONY targets a user runs (not install and the tests), with their recipes."""
    text = (ROOT / "Makefile").read_text()
    phony = re.search(r"^\.PHONY: (.+)$", text, re.M).group(1).split()
    recipes = {}
    for target in phony:
        if target in ("install", "test", "test-fast"):
            continue
        m = re.search(rf"^(?:[\w-]+ )*{re.escape(target)}(?: [\w-]+)*:.*\n((?:\t.*\n)+)", text, re.M)
        recipes[target] = m.group(1)
    return recipes


def test_every_make_target_is_a_mave_verb_and_its_recipe_calls_it():
    from sweeps.cli import verbs
    table = verbs()
    for target, recipe in make_user_targets().items():
        assert target in table, f"make {target} has no mave verb"
        assert re.search(rf"mave (\$@|{re.escape(target)})(?=\s)", recipe), f"make {target} does not call mave {target}"


def test_mave_evidence_copies_the_record_prices_what_is_missing_and_draws(tmp_path, monkeypatch):
    """The verb's steps after training (training stubbed here: the sweeps' own tests train)."""
    from synthetic import write_run

    from sweeps import record
    from sweeps.cli import main
    results, kept, drawn, pages = tmp_path / "results", tmp_path / "record", tmp_path / "figures", []
    for seed in range(3):
        write_run(results, "sac", "Hopper-v5", seed, [10000, 20000], [100.0, 300.0 + seed], profile="evidence")
    write_run(results, "sac", "Hopper-v5", 3, [10000], [100.0], profile="evidence", done=False)
    monkeypatch.setattr(record, "train", lambda grid, args: 0)
    monkeypatch.setattr(record, "claims_page", lambda where: pages.append(where))
    with pytest.raises(SystemExit) as end:
        main(["evidence", "--results", str(results), "--record", str(kept), "--record-figures", str(drawn)])
    assert end.value.code == 0
    assert sorted(p.name for p in (kept / "evidence" / "sac" / "Hopper-v5").iterdir()) == ["seed_0", "seed_1", "seed_2"]
    from analysis.load import read_costs
    costs = read_costs(kept, "evidence")
    # every curve of the evidence figures on every task, those the grid keeps to Hopper-v5 included
    for algo in ("mbpo", "mave-offline-mid", "sac-offline-mid", "sac-ref", "mave-lin-q", "td3"):
        assert all((algo, t) in costs for t in ("Ant-v5", "Walker2d-v5", "Humanoid-v5")), algo
    assert (drawn / "evidence" / "figure2.png").exists() and pages == [str(kept)]


@pytest.mark.parametrize("grid", sorted(p.stem for p in (ROOT / "sweeps" / "grids").glob("*.yaml")))
def test_algos_tasks_and_seeds_replace_every_grids_lists_and_seeds_of_still_holds(grid, tmp_path):
    """The same words in every grid: ALGOS, TASKS and SEEDS replace the grid's lists (an algorithm
    or task the grid lacks is run); an arm the grid gives its own seeds (`seeds_of`) keeps to them."""
    import yaml

    from sweeps.runner import plan
    from sweeps.seeds import arm_seeds, seeds_of

    table = yaml.safe_load((ROOT / "sweeps" / "grids" / f"{grid}.yaml").read_text())
    narrowed = seeds_of(table)
    algos = ["sac", "td3"]  # td3 is in no validation grid's list, sac in several
    tasks = [table["tasks"][0], "Pendulum-v1"]  # one of the grid's tasks, one it lacks
    p = plan(grid, "smoke", "0-1", ",".join(tasks), ",".join(algos), [], tmp_path)
    want = {(a, t, s) for a in algos for t in tasks for s in (0, 1) if s in arm_seeds(narrowed, a, t, [0, 1])}
    assert {(j.algo, j.env, j.seed) for j in p.jobs} == want
    if not narrowed:
        assert len(want) == 8

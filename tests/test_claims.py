"""docs/CLAIMS.md's command on synthetic CSVs: a claim reproduced, one contradicted, one with too
few runs to decide, unfinished runs ignored, the generated section replaced in place."""
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis import claims, claims_plan, claims_registry, claims_rows, claims_runs
from synthetic import write_run

ROOT = Path(__file__).resolve().parent.parent
STEPS = list(range(1000, 11000, 1000))


def record(tmp_path):
    for seed in range(3):
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [1000.0 + 10 * seed] * 10, profile="evidence",
                  q_bias=[-5.0 - seed] * 10, model_state_mse=[0.002] * 10, model_reward_mse=[0.01] * 10,
                  k=[min(1.0, s / 5000) for s in STEPS], policy_std=[0.5, 3.0 + seed] + [0.2] * 8)
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [500.0 + 20 * seed] * 10, profile="evidence",
                  q_bias=[8.0 + seed] * 10)
        write_run(tmp_path, "td3", "Hopper-v5", seed, STEPS, [2000.0 + 5 * seed] * 10, profile="evidence")
        # an unfinished arm: never counted
        write_run(tmp_path, "mbpo", "Hopper-v5", seed, STEPS[:4], [9000.0] * 4, profile="evidence", done=False)
        # off-line after step 5000: the return drops by half, far below the 10% tolerance
        write_run(tmp_path, "mave-offline-mid", "Hopper-v5", seed, STEPS, [800.0 + seed] * 5 + [400.0 + seed] * 5,
                  profile="evidence", phases=["online"] * 5 + ["offline"] * 5)
    # above every mave-lin run, but by a spread of ~440 over 3 runs: the bootstrap's interval excludes 0
    # (its lowest resample, 1040 three times, is above mave-lin's highest), Welch's does not
    for seed, final in enumerate([1040.0, 1300.0, 1900.0]):
        write_run(tmp_path, "mave-lin-slow", "Hopper-v5", seed, STEPS, [final] * 10, profile="evidence")
    for seed in range(2):  # too few to decide
        write_run(tmp_path, "brac", "Hopper-v5", seed, STEPS, [100.0] * 10, profile="evidence")


def find(table, claim, arms, task="Hopper-v5"):
    hit = table[table["claim"].str.startswith(claim) & table["arms (complete runs)"].str.startswith(arms)
                & (table["task"] == task)]
    assert len(hit) == 1, (claim, arms, table[["claim", "arms (complete runs)"]])
    return hit.iloc[0]


def test_claims_table_verdicts(tmp_path):
    record(tmp_path)
    bench = tmp_path / "bench.json"
    bench.write_text(json.dumps({"pairs": [[{"algo": "mave", "env": "Hopper-v5", "sps": 60.0},
                                            {"algo": "sac", "env": "Hopper-v5", "sps": 120.0}],
                                           [{"algo": "mbpo", "env": "Hopper-v5", "sps": 15.0},
                                            {"algo": "sac", "env": "Hopper-v5", "sps": 120.0}]]}))
    doc = tmp_path / "CLAIMS.md"
    doc.write_text("# head\n\nreading by hand\n\n" + claims.BEGIN + "\nold\n" + claims.END + "\n\ntail\n")
    table = claims.write(tmp_path, doc, bench)
    # 1010 against 520, 3 runs an arm of the grid's 10
    assert find(table, "1.", "mave-lin - sac")["verdict"] == "reproduced at 10k steps (interim: 3 of 10 planned runs an arm)"
    # decided here, at 100k steps; a late-training claim left open would need the paper's budget
    assert find(table, "1.", "mave-lin - sac")["decided by"].startswith("this budget")
    assert find(table, "2.", "spread mave-lin - sac")["decided by"] == claims_registry.PAPER_BUDGET
    assert find(table, "4.", "td3 - mave-lin")["verdict"] == "contradicted at 10k steps"  # TD3 is the best here
    assert find(table, "1.", "mave-lin - brac")["verdict"].startswith("undecided: too few runs (brac 2")
    # what a row with too few runs lacks is runs at its budget, not the paper's budget
    assert find(table, "1.", "mave-lin - brac")["decided by"] == "3 complete runs an arm at this budget"
    assert find(table, "1.", "mave-lin - mbpo")["verdict"].startswith("undecided: too few runs (mbpo 0")
    assert find(table, "5.", "mave-offline-mid")["verdict"] == "contradicted at 10k steps"  # it lost half off-line
    assert find(table, "7.", "bias size mave-lin - sac")["verdict"] == "reproduced at 10k steps"  # sac overestimates, mave-lin less
    bias = find(table, "7.", "bias size mave-lin - sac")["final return"]
    # its window named, each arm's bias against its own return scale, and the other window's reading
    assert "window: the mean over evaluations past half the run" in bias and "relative to each arm's mean return" in bias
    assert "over the last 10% of its points instead" in bias and ("the windows agree" in bias or "the windows disagree" in bias)
    slow = find(table, "H.", "mave-lin-slow - mave-lin")
    boot_lo = float(slow["final return"].split("[")[1].split(",")[0])
    welch_lo = float(slow["test (fixes the verdict)"].split("[")[1].split(",")[0])
    assert boot_lo > 0 > welch_lo and slow["verdict"] == "not shown"
    assert find(table, "3.", "mave-lin")["verdict"] == "undecided at this budget"  # Hopper 3,700 at 10k
    # 1000, 1010, 1020: 1010 +- t(0.975, 2) 10 / sqrt(3) = 1010 +- 24.8, Student's t
    assert find(table, "3.", "mave-lin")["final return"].startswith("1010 [985, 1035]")
    assert "state MSE per element 0.002 (runs 0.002-0.002)" in find(table, "8.", "mave-lin")["final return"]
    assert find(table, "3.", "mave-lin", "Walker2d-v5")["final return"] == "not run"
    # mave's extra 8.3 ms against mbpo's 58.3: 14%, under the quarter fixed in advance
    cost = find(table, "9.", "mave, sac, mbpo")
    assert find(table, "2.", "spread mave-lin - sac")["verdict"] == "undecided at this budget"  # sd 10 vs 20, n = 3
    assert cost["verdict"] == "reproduced" and "14%" in cost["final return"]
    text = doc.read_text()
    # the answer is the first screen, under the title; the hand-written text and the tail are kept
    assert text.startswith("# head\n\n" + claims.ANSWER_BEGIN + "\n\n**Does MAVE beat SAC?**")
    assert "reading by hand" in text and text.rstrip().endswith("tail") and "\nold\n" not in text
    assert text.index(claims.END) < text.index(claims.RUNS_BEGIN) < text.index("tail")
    assert "17 complete, 3 unfinished" in text  # mbpo's runs counted as unfinished, not used
    assert "too few runs" in text.split("Verdicts: ")[1].split("\n")[0]
    tested = (table["test (fixes the verdict)"] != "").sum()
    assert tested >= 6 and f"{tested} rows have a test: the primary rows take" in text
    # the per-arm summary: mean final return (1010 for mave-lin's three runs), k at the end, the mean
    # of each run's largest std (3, 4, 5), blank without k or std
    assert "| Hopper-v5 | mave-lin | 3 | 1,010 | 1 | 4 |" in text and "| Hopper-v5 | sac | 3 | 520 |  |  |" in text
    assert "| Hopper-v5 | mbpo |" not in text  # unfinished: not summarised


def test_each_row_carries_the_verdict_its_test_set(tmp_path):
    """`verdict kind` is a Verdict set where each test is made, not read back from the words; the
    page's count and the decided rows come from it."""
    V = claims_registry.Verdict
    record(tmp_path)
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None)
    assert all(isinstance(k, V) for k in table["verdict kind"])
    want = {("1.", "mave-lin - sac"): V.REPRODUCED, ("4.", "td3 - mave-lin"): V.CONTRADICTED,
            ("1.", "mave-lin - brac"): V.TOO_FEW, ("H.", "mave-lin-slow - mave-lin"): V.NOT_SHOWN,
            ("3.", "mave-lin"): V.UNDECIDED, ("8.", "mave-lin"): V.NO_LEVEL}
    for (claim, arms), kind in want.items():
        assert find(table, claim, arms)["verdict kind"] is kind, (claim, arms)
    assert find(table, "9.", "mave, sac, mbpo", "")["verdict kind"] is V.NO_BENCH
    assert find(table, "3.", "mave-lin", "Walker2d-v5")["verdict kind"] is V.NOT_RUN
    # the words carry the particulars: the budget, the runs too few
    assert find(table, "1.", "mave-lin - brac")["verdict"].startswith("undecided: too few runs")
    decided = table[claims.is_decided(table)]
    assert set(decided["verdict kind"]) == {V.REPRODUCED, V.CONTRADICTED}
    counts = (tmp_path / "CLAIMS.md").read_text().split("Verdicts: ")[1].split(".\n")[0]
    assert f"{(table['verdict kind'] == V.TOO_FEW).sum()} too few runs" in counts
    assert "verdict kind" not in (tmp_path / "CLAIMS.md").read_text()  # a column of the table, not of the page


def test_an_ablation_that_never_learned_is_called_a_collapse(tmp_path):
    """Claim 6 (an ablated MAVE below MAVE) decided by an arm whose every run ends at or below the
    task's highest first evaluation, an untrained policy's, says the arm collapsed; one that learned
    and ends below MAVE does not."""
    for seed in range(3):
        rising = [20.0 + seed] + [400.0 + 10 * seed] * 9
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, rising, profile="evidence")
        write_run(tmp_path, "mave-lin-q", "Hopper-v5", seed, STEPS, [21.0 - seed] + [15.0 + seed] * 9, profile="evidence")
        write_run(tmp_path, "mave-lin-r", "Hopper-v5", seed, STEPS, [19.0] + [200.0 + seed] * 9, profile="evidence")
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None)
    q, r = find(table, "6.", "mave-lin-q - mave-lin"), find(table, "6.", "mave-lin-r - mave-lin")
    assert q["verdict kind"] is r["verdict kind"] is claims_registry.Verdict.REPRODUCED
    assert q["verdict"] == ("reproduced at 10k steps (mave-lin-q never learned: every run ends at or below the untrained "
                            "level of 22, the task's highest first evaluation; a collapse, not the claimed effect)")
    assert r["verdict"] == "reproduced at 10k steps"


def test_a_family_row_gives_its_kind_to_the_table():
    """The primary family's Holm-corrected kind replaces the row's own, as its words do."""
    V = claims_registry.Verdict
    table = pd.DataFrame([{"_claim": "1", "_family": "primary", "task": "Hopper-v5", "_arms": ("mave-lin", "sac"),
                           "verdict": "reproduced", "verdict kind": V.REPRODUCED, "test (fixes the verdict)": "Welch",
                           "decided by": "", "family": "secondary (exploratory)"}])
    family = pd.DataFrame([{"task": "Hopper-v5", "MAVE": "mave-lin", "SAC": "sac", "verdict": "undecided at this budget",
                            "verdict kind": V.UNDECIDED, "p": 0.04, "Holm p": 0.08, "what would decide it": "more runs"}])
    marked = claims.mark_family(table, family)
    assert marked.loc[0, "verdict kind"] is V.UNDECIDED and marked.loc[0, "verdict"] == "undecided at this budget"


def test_a_task_run_with_a_few_arms_gets_their_rows_alone(tmp_path):
    """Tier 3 runs four arms on a second task: its rows are those of the arms it ran, not a row of
    "too few runs (td3 0)" for every baseline the grid never meant to run there; an arm that ran
    but is unfinished (mbpo on Hopper) keeps its row."""
    record(tmp_path)
    for seed in range(3):
        for algo, final in (("mave-lin", 3000.0), ("sac", 2000.0)):
            write_run(tmp_path, algo, "HalfCheetah-v5", seed, STEPS, [final + seed] * 10, profile="evidence",
                      q_bias=[-1.0 - seed] * 10)
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None)
    cheetah = table[table["task"] == "HalfCheetah-v5"]
    assert find(table, "1.", "mave-lin - sac", "HalfCheetah-v5")["verdict"] == \
        "reproduced at 10k steps (interim: 3 of 5 planned runs an arm)"
    # both underestimate alike: nothing for MAVE to avoid, and the row says so
    assert find(table, "7.", "bias size mave-lin - sac", "HalfCheetah-v5")["verdict"] == \
        "not testable: sac does not overestimate here (no bias shown); mave-lin's bias is not shown different"
    arms = set(cheetah["arms (complete runs)"].str.split(" \\(").str[0])
    assert arms == {"mave-lin - sac", "spread mave-lin - sac", "bias size mave-lin - sac", "mave-lin"}, arms
    assert find(table, "1.", "mave-lin - mbpo")["verdict"].startswith("undecided: too few runs (mbpo 0")
    assert len(table[table["task"] == "Hopper-v5"]) > 3 * len(cheetah)


def test_claims_command_refuses_a_missing_record(tmp_path, capsys):
    import pytest
    doc = tmp_path / "CLAIMS.md"
    with pytest.raises(SystemExit) as err:
        claims.main(["--results", str(tmp_path / "nope"), "--doc", str(doc)])
    assert err.value.code == 2 and not doc.exists()
    assert "does not exist" in capsys.readouterr().err


def test_evidence_figures_draw_its_own_arms(tmp_path):
    """make figures RESULTS=docs/evidence: Figure 2's layout over the grid's arms, the probes,
    Figure 4 and the mechanism, without torch."""
    from analysis.report import render_all
    record(tmp_path)
    for seed in range(2):
        write_run(tmp_path, "mave-lin-squashed", "Hopper-v5", seed, STEPS, [900.0] * 10, profile="evidence",
                  policy_std=[0.3] * 10)
    _, written = render_all(tmp_path, tmp_path / "figs")
    names = {p.name for p in written}
    assert {"figure2.png", "probes.png", "figure4.png", "mechanism.png", "stats.md"} <= names


def write_forces(folder, rows):
    """A std_forces.csv of (step, dim, mean_saturated) rows; the other columns are filler."""
    from analysis.forces import COLUMNS
    lines = [",".join(COLUMNS)] + [f"{dim},2000,{share},0.5,0.4,0.1,-0.1,0.2,0.1,{step}" for step, dim, share in rows]
    (folder / "std_forces.csv").write_text("\n".join(lines) + "\n")


def test_bound_table_reads_each_complete_runs_std_forces(tmp_path):
    """Per run: the most-bound action at the last checkpoint, all means' share there, and the
    checkpoints where one action is pinned at every state; a running run's file is not read, a file
    with other columns is named."""
    import pytest
    from analysis import forces
    from analysis.load import complete_runs, load_runs
    from mave.std_forces import STD_COLUMNS
    assert forces.COLUMNS == STD_COLUMNS  # the writer's columns
    pinned = write_run(tmp_path, "mave-lin", "Hopper-v5", 0, STEPS, [200.0] * 10, profile="evidence").parent
    write_forces(pinned, [(10006, "0", 0.3), (10006, "1", 1.0), (10006, "all", 0.65),
                          (20025, "0", 0.4), (20025, "1", 0.995), (20025, "all", 0.7)])
    free = write_run(tmp_path, "sac", "Hopper-v5", 0, STEPS, [900.0] * 10, profile="evidence").parent
    write_forces(free, [(90203, "0", 0.2), (90203, "1", 0.57), (90203, "all", 0.33)])
    running = write_run(tmp_path, "brac", "Hopper-v5", 0, STEPS, [500.0] * 10, profile="evidence", done=False).parent
    write_forces(running, [(50000, "0", 1.0), (50000, "all", 1.0)])
    table = forces.bound_table(forces.read_forces(tmp_path, "evidence"),
                               claims.per_run(complete_runs(load_runs(tmp_path, "evidence"))))
    rows = {r["algo"]: r for r in table.to_dict("records")}
    assert set(rows) == {"mave-lin", "sac"}  # brac is still running
    assert rows["mave-lin"]["checkpoints"] == "2 (10k-20k)"
    assert rows["mave-lin"]["most-bound action, last checkpoint"] == "1: 100%"  # 0.995 rounds to 100%
    assert rows["mave-lin"]["all means at a bound, last"] == "70%"
    assert rows["mave-lin"]["checkpoints with one action pinned"] == "2 of 2"
    assert rows["mave-lin"]["final return"] == "200"
    assert rows["sac"]["checkpoints"] == "1 (90k)" and rows["sac"]["checkpoints with one action pinned"] == "0 of 1"
    (free / "std_forces.csv").write_text("dim,share\n0,1.0\n")
    with pytest.raises(ValueError, match="sac/Hopper-v5/seed_0/std_forces.csv: columns"):
        forces.read_forces(tmp_path, "evidence")


def test_the_primary_family_is_holm_corrected_and_answers_first(tmp_path):
    """Three comparisons named before the runs, one without runs (it counts in the family's size):
    one clear, one with an uncorrected p of about 0.04 that Holm (2 x 0.04, the second of three) leaves undecided; the
    page's first screen gives them."""
    near = [1000.0, 1100.0, 1200.0, 1050.0, 1150.0]
    for seed in range(5):
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [2000.0 + 10 * seed] * 10, profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [1000.0 + 10 * seed] * 10, profile="evidence")
        write_run(tmp_path, "mave-lin-squashed", "Hopper-v5", seed, STEPS, [near[seed] + 120.0] * 10, profile="evidence")
        write_run(tmp_path, "sac-squashed", "Hopper-v5", seed, STEPS, [near[seed]] * 10, profile="evidence")
    plan = {"primary": {"level": 0.05, "comparisons": [
        {"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"]},
        {"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin-squashed", "sac-squashed"]},
        {"claim": "1", "task": "HalfCheetah-v5", "arms": ["mave-lin", "sac"]}]}, "secondary": [],
        "exploratory": claims.read_plan()["exploratory"]}  # the grid's other rows
    from analysis import stats
    p = stats.welch_p(np.array(near) + 120.0, np.array(near))
    assert 0.025 < p < 0.05  # decided alone, not after the correction
    doc = tmp_path / "CLAIMS.md"
    doc.write_text("# Claims\n\nby hand\n")
    table = claims.write(tmp_path, doc, None, plan=plan)
    assert find(table, "1.", "mave-lin - sac")["verdict"] == "reproduced at 10k steps"
    squashed = find(table, "1.", "mave-lin-squashed - sac-squashed")
    assert squashed["verdict"] == "undecided at this budget" and squashed["family"].startswith("primary")
    assert f"Holm p {min(1.0, 2 * p):.3g}" in squashed["test (fixes the verdict)"]
    assert set(table[~table["family"].str.startswith("primary")]["family"]) == {"secondary (exploratory)"}
    first = doc.read_text().split(claims.ANSWER_END)[0]
    assert "**Does MAVE beat SAC?**" in first and "| Hopper-v5 | the squashed policy | mave-lin-squashed |" in first
    assert "about " in first.split("mave-lin-squashed")[1]  # what would decide it: runs an arm
    assert "for 80% power" in first.split("mave-lin-squashed")[1]  # planned by power, not by the interval's edge
    # an uncorrected 5% errs one time in twenty only where the arms do not differ, and shared arms err together
    assert "would be decided by chance alone" not in first and "err together" in first
    decided = [line for line in first.split("**What else is decided**")[1].splitlines() if line.startswith("- ")]
    assert any("Welch [" in line for line in decided)
    for line in decided:  # the deciding interval first, the bootstrap after it and labelled
        if "Welch [" in line:
            assert line.index("Welch [") < line.index("final return") and "(bootstrap, decides nothing)" in line


def test_two_primary_families_are_each_holm_corrected_on_their_own_and_labelled(tmp_path):
    """The second family's size never enters the first's correction: a row with an uncorrected p of
    about 0.04 is decided in a family of one and not in a family of three; each family's rows carry
    its label, and the page heads each with when it was fixed and what the grid says it can detect."""
    near = [1000.0, 1100.0, 1200.0, 1050.0, 1150.0]
    for seed in range(5):
        for env in ("Hopper-v5", "Walker2d-v5"):
            write_run(tmp_path, "mave-lin", env, seed, STEPS, [near[seed] + 120.0] * 10, profile="evidence")
            write_run(tmp_path, "sac", env, seed, STEPS, [near[seed]] * 10, profile="evidence")
    one = {"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"]}
    plan = {"primary": {"level": 0.05, "fixed": "in abc1234, with half its runs in", "comparisons": [one]},
            "primary_2": {"level": 0.05, "fixed": "in def5678, before any of its runs", "runs_per_arm": 5,
                          "detectable_sd": 3.0, "comparisons": [
                              {"claim": "1", "task": t, "arms": ["mave-lin", "sac"]}
                              for t in ("Walker2d-v5", "Ant-v5", "Humanoid-v5")]},
            "secondary": []}
    doc = tmp_path / "CLAIMS.md"
    doc.write_text("# Claims\n")
    table = claims.write(tmp_path, doc, None, plan=plan)
    rows = table[table["claim"].str.startswith("1.") & (table["arms (complete runs)"].str.startswith("mave-lin - sac"))]
    by_task = rows.set_index("task")
    assert by_task.loc["Hopper-v5", "family"] == "primary (Holm, 1 tests)"
    assert by_task.loc["Hopper-v5", "verdict"] == "reproduced at 10k steps"  # Holm over 1: p itself
    assert by_task.loc["Walker2d-v5", "family"] == "primary 2 (Holm, 3 tests)"
    assert by_task.loc["Walker2d-v5", "verdict"] == "undecided at this budget"  # Holm over 3: 3 x 0.04 > 0.05
    first = doc.read_text().split(claims.ANSWER_END)[0]
    assert "The primary comparison, fixed in abc1234, with half its runs in:" in first
    assert "**And on Walker2d-v5, Ant-v5 and Humanoid-v5?** The second primary comparison, fixed in def5678, " \
           "before any of its runs" in first and "a difference of 3.0 times the arms' standard deviation" in first


def test_the_grids_second_family_is_read_and_fixed_before_its_runs():
    plan = claims.read_plan()
    assert claims.families(plan) == ["primary", "primary_2"]
    second = plan["primary_2"]
    assert {c["task"] for c in second["comparisons"]} == {"Walker2d-v5", "Ant-v5", "Humanoid-v5"}
    assert len(second["comparisons"]) == 6 and "before any of its runs" in second["fixed"]


def test_a_primary_verdict_before_its_planned_runs_says_it_is_interim(tmp_path):
    """The grid plans the primary arms' runs (seeds_of); a verdict read at fewer says so, one at the
    planned count does not."""
    planned = claims.read_plan()["planned"]
    assert planned[("sac", "Hopper-v5")] == 10 and planned[("mave-lin-squashed", "HalfCheetah-v5")] == 5
    assert planned[("mave-lin-slow", "HalfCheetah-v5")] == 0 and planned[("mave-lin-slow", "Hopper-v5")] == 10
    for seed in range(5):
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [2000.0 + 10 * seed] * 10, profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [1000.0 + 10 * seed] * 10, profile="evidence")
    runs = claims.per_run(claims.complete_runs(claims.load_runs(tmp_path, "evidence")))
    comparisons = [{"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"]}]
    for want, verdict in ((10, "reproduced at 10k steps (interim: 5 of 10 planned runs an arm)"), (5, "reproduced at 10k steps")):
        plan = {"primary": {"level": 0.05, "comparisons": comparisons},
                "planned": {("mave-lin", "Hopper-v5"): want, ("sac", "Hopper-v5"): want}}
        assert claims.primary_family(runs, plan)["verdict"].tolist() == [verdict]


def test_a_planned_secondary_test_uses_only_its_seeds(tmp_path):
    for seed in range(10):  # seeds 0-2 of the lead far above, the new seeds level with sac
        write_run(tmp_path, "mave-lin-slow", "Hopper-v5", seed, STEPS, [5000.0 if seed < 3 else 1000.0 + seed] * 10,
                  profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [1000.0 - seed] * 10, profile="evidence")
    planned = {"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin-slow", "sac"], "seeds": ["3-9", "5-9"]}
    runs = claims.per_run(claims.complete_runs(claims.load_runs(tmp_path, "evidence")))
    out = claims_plan.comparison_row(planned, "secondary", runs, "Hopper-v5")
    assert out["claim"].endswith(claims_plan.FIXED)
    assert out["arms (complete runs)"] == "mave-lin-slow - sac (7 / 5), seeds 3-9 / 5-9"
    assert out["final return"].startswith("1006 vs 993")  # seeds 3-9: 1006 on average; sac's 5-9: 993


def test_the_pages_rows_are_the_comparisons_the_grid_declares(tmp_path):
    """No comparison lives in code: without declared comparisons the table is empty, one declared
    comparison (even one no loop knew: mbpo against td3, on one task) is one row, and a level on a
    task without runs still stands as "not run"."""
    record(tmp_path)
    runs = claims.per_run(claims.complete_runs(claims.load_runs(tmp_path, "evidence")))
    ran = {(a, "Hopper-v5") for a in runs["algo"]}
    assert claims.claims_table(runs, None, ran, {"secondary": [], "exploratory": []}).empty
    plan = {"exploratory": [{"claim": "1", "arms": ["td3", "sac"], "says": "SAC (sac)"},
                            {"claim": "3", "task": "Walker2d-v5", "arms": ["mave-lin"], "target": 5000}]}
    table = claims.claims_table(runs, None, ran, plan)
    assert table["arms (complete runs)"].tolist() == ["td3 - sac (3 / 3)", "mave-lin (0)"]
    assert table["claim"].tolist() == ["1. MAVE's return is above SAC (sac)'s late in training", "3. MAVE reaches 5,000 on Walker2d-v5"]
    assert table["verdict"].tolist() == ["reproduced at 10k steps", "undecided: not run"]
    assert set(table["family"]) == {"secondary (exploratory)"}
    # the committed grid declares rows of every claim the registry knows (every arm taken to have run)
    full = claims.claims_table(runs, None, None, claims.read_plan())
    assert set(full["claim"].str.split(".").str[0]) == set(claims_registry.CLAIMS)


def test_a_comparison_the_registry_cannot_make_is_refused_in_one_line(tmp_path):
    """An unknown claim or arm, or a level without its number, is named when the grid is read."""
    grid = yaml.safe_load(claims_registry.GRID.read_text())
    for bad, words in (({"claim": "11", "arms": ["mave-lin", "sac"]}, "claim '11'"),
                       ({"claim": "1", "arms": ["mave-lin", "sacc"]}, "arm 'sacc'"),
                       ({"claim": "3", "task": "Hopper-v5", "arms": ["mave-lin"]}, "needs 'target'"),
                       ({"claim": "1", "task": "Hopper-v6", "arms": ["mave-lin", "sac"]}, "task 'Hopper-v6'")):
        path = tmp_path / "grid.yaml"
        path.write_text(yaml.safe_dump({**grid, "exploratory": [bad]}))
        try:
            claims.read_plan(path)
        except ValueError as err:
            assert words in str(err) and "\n" not in str(err), err
        else:
            raise AssertionError(f"accepted {bad}")


def test_plateau_is_the_longest_span_without_a_ten_percent_rise():
    import pandas as pd
    run = pd.DataFrame({"step": [1000, 2000, 3000, 4000, 5000, 6000],
                        "return_mean": [100.0, 500.0, 520.0, 540.0, 1000.0, 1010.0]})
    # best 500 at 2k; 520 and 540 rise by less than 100 (10% of 1,000): a plateau of 3k until 5k
    assert claims_runs.plateau_steps(run) == 3000


def generated_and_hand(page: str, markers) -> tuple[str, str]:
    """A page's generated parts (between markers) and the hand-written rest."""
    generated, hand = [], page
    for begin, end in markers:
        if begin in hand and end in hand:
            before, rest = hand.split(begin, 1)
            inside, after = rest.split(end, 1)
            generated.append(inside)
            hand = before + after
    return "\n".join(generated), hand


def measured_numbers(text: str) -> set[str]:
    """The numbers of a text that read as measurements: three digits or more, or a decimal point,
    and not a date, a budget (100k, 1M) or an equation's or claim's number."""
    text = re.sub(r"\d{4}-\d{2}-\d{2}", " ", text)
    found = set()
    for m in re.finditer(r"(?<![\w.])-?\d[\d,]*(?:\.\d+)?(?![\w])", text):
        token = m.group(0).replace(",", "").lstrip("-")
        if text[m.end():m.end() + 1] in ("k", "M"):
            continue
        if "." in token or len(token) >= 3:
            found.add(token)
    return found


def test_the_claims_page_is_what_make_claims_writes_and_its_prose_quotes_only_the_tables(tmp_path, monkeypatch):
    """make claims on the committed record rewrites docs/CLAIMS.md unchanged, and every measured
    number in its hand-written text is one the generated tables (or the evidence grid and profile)
    hold: a number typed by hand that disagrees with the CSVs fails here."""
    import shutil
    page = ROOT / "docs" / "CLAIMS.md"
    copy = tmp_path / "CLAIMS.md"
    shutil.copy(page, copy)
    readme = tmp_path / "README.md"
    shutil.copy(ROOT / "README.md", readme)
    monkeypatch.chdir(ROOT)  # the page names the record as make claims does, by its relative path
    reproduction = tmp_path / "REPRODUCTION.md"
    shutil.copy(ROOT / "docs" / "REPRODUCTION.md", reproduction)
    claims.write(Path("docs/evidence"), copy, Path("docs/BENCHMARKS.json"), readme=readme, reproduction=reproduction)
    assert readme.read_text() == (ROOT / "README.md").read_text(), "README's evidence bullets are stale: make claims"
    assert reproduction.read_text() == (ROOT / "docs" / "REPRODUCTION.md").read_text(), \
        "docs/REPRODUCTION.md's noise readings are stale: make claims"
    import subprocess
    shallow = subprocess.run(["git", "rev-parse", "--is-shallow-repository"], cwd=ROOT, capture_output=True,
                             text=True).stdout.strip() != "false"
    drop = (lambda t: re.sub(r"(?m)^Commits: .*$", "", t)) if shallow else (lambda t: t)  # noqa: E731
    assert drop(copy.read_text()) == drop(page.read_text()), "docs/CLAIMS.md is not what make claims writes: run make claims"
    generated, hand = generated_and_hand(page.read_text(), claims.MARKERS.values())
    assert len(hand.splitlines()) <= 90, "the hand-written text has grown past about 80 lines"
    config = "".join((ROOT / "sweeps" / f).read_text() for f in ("grids/evidence.yaml", "profiles/evidence.yaml"))
    known = measured_numbers(generated) | measured_numbers(config)
    stray = measured_numbers(hand) - known
    assert not stray, f"numbers in the hand-written text that no table holds: {sorted(stray)}"
    assert measured_numbers("ends at 281 of 1,000; k 0.35 at 2026-12-17, 100k steps, claim 7") == {"281", "1000", "0.35"}


# the 100k primary comparison on HalfCheetah-v5 and the 300k pair's secondary row, as the evidence grid names them
PLAN_300K = {"primary": {"level": 0.05, "comparisons": [{"task": "HalfCheetah-v5", "arms": ["mave-lin", "sac"]}]},
             "secondary": [{"claim": "1", "task": "HalfCheetah-v5", "arms": ["mave-lin", "sac"], "profile": "evidence-300k"}]}


def test_a_planned_comparison_at_another_budget_reads_its_own_profile(tmp_path):
    """The 300k pair (profile evidence-300k) is judged on its own runs, never on the 100k ones."""
    long_steps = list(range(30000, 330000, 30000))
    for seed in range(3):
        write_run(tmp_path, "mave-lin", "HalfCheetah-v5", seed, STEPS, [100.0 + seed] * 10, profile="evidence")
        write_run(tmp_path, "sac", "HalfCheetah-v5", seed, STEPS, [3000.0 + seed] * 10, profile="evidence")
        write_run(tmp_path, "mave-lin", "HalfCheetah-v5", seed, long_steps, [6000.0 + 10 * seed] * 10,
                  profile="evidence-300k")
        write_run(tmp_path, "sac", "HalfCheetah-v5", seed, long_steps, [5000.0 + 20 * seed] * 10, profile="evidence-300k")
    readme = tmp_path / "README.md"
    readme.write_text(f"# r\n\n{claims.README_BEGIN}\n{claims.README_END}\n")
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None, plan=PLAN_300K, readme=readme)
    row = table[table["claim"].str.endswith("profile evidence-300k")].iloc[0]
    assert row["final return"].startswith("6010 vs 5020") and row["verdict"] == "reproduced at 300k steps"
    # the README names the longer runs' row by its budget, with its arms' means, apart from the other decided rows
    assert "- Longer runs, MAVE against SAC (secondary, exploratory, uncorrected): HalfCheetah-v5 at 300k steps: " \
        "`mave-lin` 6,010 against `sac` 5,020 (3 / 3 runs): reproduced at 300k steps." in readme.read_text()
    assert "- 0 other secondary rows decided (exploratory, uncorrected)." in readme.read_text()
    assert row["budget"] == "300k steps"
    # the family's heading names its own runs' budget, and the last word on late training the record's longest runs
    text = (tmp_path / "CLAIMS.md").read_text()
    assert "**Does MAVE beat SAC?** At 10k steps, the primary comparison" in readme.read_text()
    assert "MAVE's final return against SAC's per task and policy at 10k steps, Welch's test" in text
    assert "the record's longest runs reach 300k steps (profile `evidence-300k`: 6 complete runs on HalfCheetah-v5;" in text
    assert row["family"] == "secondary (exploratory)" and "Holm" not in row["test (fixes the verdict)"]
    short = table[(table["task"] == "HalfCheetah-v5") & table["claim"].str.startswith("1. ")
                  & ~table["claim"].str.contains("evidence-300k") & table["arms (complete runs)"].str.startswith("mave-lin - sac")]
    assert short["verdict"].tolist() == ["contradicted at 10k steps"]  # the 100k runs, on their own
    assert short["family"].tolist() == ["primary (Holm, 1 tests)"]
    # the per-run table shows the longer profile's runs too, each read from its own folder
    runs = (tmp_path / "CLAIMS.md").read_text().split(claims.RUNS_BEGIN)[1]
    shorter, longer = runs.split("Every complete run of profile `evidence-300k`:")
    assert "| HalfCheetah-v5 | mave-lin | 0 | 6,000 | 6,000 | 30k |" in longer
    assert "| HalfCheetah-v5 | sac | 2 | 5,040 |" in longer and "| HalfCheetah-v5 | sac | 2 | 5,040 |" not in shorter
    assert "| HalfCheetah-v5 | sac | 2 | 3,002 |" in shorter and "| HalfCheetah-v5 | sac | 2 | 3,002 |" not in longer


def test_a_planned_comparison_without_its_runs_takes_no_verdict_from_the_primary_family(tmp_path):
    """A 300k pair with one arm's run in takes neither the 100k primary row's verdict nor its p."""
    for seed in range(3):
        write_run(tmp_path, "mave-lin", "HalfCheetah-v5", seed, STEPS, [100.0 + seed] * 10, profile="evidence")
        write_run(tmp_path, "sac", "HalfCheetah-v5", seed, STEPS, [3000.0 + seed] * 10, profile="evidence")
    write_run(tmp_path, "sac", "HalfCheetah-v5", 0, list(range(30000, 330000, 30000)), [5000.0] * 10,
              profile="evidence-300k")
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None, plan=PLAN_300K)
    row = table[table["claim"].str.endswith("profile evidence-300k")].iloc[0]
    assert row["family"] == "secondary (exploratory)" and not row["verdict"].startswith("contradicted")
    assert "Holm" not in row["test (fixes the verdict)"] and "(0 / 1)" in row["arms (complete runs)"]


def test_the_readme_names_a_longer_pair_before_it_is_decided(tmp_path):
    """The longer runs' row is in the README's bullets with its arms' means while it has too few runs
    to test, and not before both of its arms have a complete run."""
    for seed in range(3):
        write_run(tmp_path, "mave-lin", "HalfCheetah-v5", seed, STEPS, [100.0 + seed] * 10, profile="evidence")
        write_run(tmp_path, "sac", "HalfCheetah-v5", seed, STEPS, [3000.0 + seed] * 10, profile="evidence")
    readme = tmp_path / "README.md"
    readme.write_text(f"# r\n\n{claims.README_BEGIN}\n{claims.README_END}\n")
    steps = list(range(30000, 330000, 30000))
    write_run(tmp_path, "sac", "HalfCheetah-v5", 0, steps, [5000.0] * 10, profile="evidence-300k")
    claims.write(tmp_path, tmp_path / "CLAIMS.md", None, plan=PLAN_300K, readme=readme)
    assert "Longer runs" not in readme.read_text()  # one arm only: nothing to set beside it
    write_run(tmp_path, "mave-lin", "HalfCheetah-v5", 0, steps, [-2000.0] * 10, profile="evidence-300k")
    claims.write(tmp_path, tmp_path / "CLAIMS.md", None, plan=PLAN_300K, readme=readme)
    assert "HalfCheetah-v5 at 300k steps: `mave-lin` -2,000 against `sac` 5,000 (1 / 1 runs): undecided: too few " \
        "runs (mave-lin 1, sac 1; 3 needed)." in readme.read_text()


def test_a_planned_row_on_the_primary_arms_and_profile_stays_secondary(tmp_path):
    """A secondary test fixed before its runs on the primary comparison's own arms, task and
    profile (its seeds alone) is matched by its key, not its words: it keeps its own verdict."""
    for seed in range(6):  # seeds 0-2 of mave-lin far below sac, seeds 3-5 far above
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [100.0 + seed if seed < 3 else 9000.0 + seed] * 10,
                  profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [3000.0 + seed] * 10, profile="evidence")
    plan = {"primary": {"level": 0.05, "comparisons": [{"task": "Hopper-v5", "arms": ["mave-lin", "sac"]}]},
            "secondary": [{"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"], "seeds": ["3-5", "3-5"]}]}
    table = claims.write(tmp_path, tmp_path / "CLAIMS.md", None, plan=plan)
    rows = table[table["claim"].str.startswith("1. ") & table["arms (complete runs)"].str.startswith("mave-lin - sac (")]
    planned = rows[rows["arms (complete runs)"].str.endswith("seeds 3-5 / 3-5")].iloc[0]
    assert planned["family"] == "secondary (exploratory)" and planned["verdict"] == "reproduced at 10k steps"
    assert "Holm" not in planned["test (fixes the verdict)"]
    assert rows[rows["family"].str.startswith("primary")].shape[0] == 1


def test_a_resumed_runs_commits_are_all_counted(tmp_path):
    """run_commits names the start's commit, then each other commit a resume ran at; commits_words
    counts the distinct commits of all runs, resumes included."""
    meta = {"git_commit": "a" * 40, "resumes": [{"step": 5000, "git_commit": "a" * 40},
                                               {"step": 9000, "git_commit": "b" * 40}]}
    assert claims_runs.run_commits(meta) == "aaaaaaa+bbbbbbb"
    assert claims_runs.run_commits({"git_commit": "c" * 40}) == "ccccccc"
    words = claims.commits_words(["aaaaaaa+bbbbbbb", "ccccccc", ""], root=tmp_path)
    assert words.startswith("3 complete runs trained at 3 commits (1 without one)")


def test_the_per_run_table_names_each_runs_products_backend(tmp_path):
    """A run that started on oneDNN says so; one whose config.json names no backend (from before the
    choice) ran on MKL."""
    for seed, meta in enumerate(({"matmul": {"backend": "onednn", "chosen_by": "timing"}}, {})):
        folder = write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [100.0] * 10, profile="evidence").parent
        (folder / "config.json").write_text(json.dumps({"git_commit": "a" * 40, **meta}))
    done = claims.complete_runs(claims.load_runs(tmp_path, "evidence"))
    table = claims_runs.run_table(done, claims.per_run(done), tmp_path)
    assert table["products"].tolist() == ["onednn", "mkl"]


def test_the_per_run_table_shows_a_diverged_critic_by_its_q_bias(tmp_path):
    """Each run's Q bias over its second half (claim 7's window) is in its row, whole in size above
    10, so a critic off by millions reads apart from one off by tens; blank where none was logged."""
    write_run(tmp_path, "mave-lin", "HalfCheetah-v5", 0, STEPS, [100.0] * 10, profile="evidence",
              q_bias=[0.0] * 5 + [-1e6, -2e6, -3e6, -4e6, -5e6])
    write_run(tmp_path, "sac", "HalfCheetah-v5", 0, STEPS, [100.0] * 10, profile="evidence",
              q_bias=[5.0] * 5 + [-2.0, -2.5, -3.0, -3.5, -4.0])
    write_run(tmp_path, "td3", "HalfCheetah-v5", 0, STEPS, [100.0] * 10, profile="evidence")
    done = claims.complete_runs(claims.load_runs(tmp_path, "evidence"))
    table = claims_runs.run_table(done, claims.per_run(done), tmp_path)
    assert table["Q bias (second half)"].tolist() == ["-3,000,000", "-3", ""]


def test_each_arm_of_the_committed_records_ran_with_one_set_of_settings():
    """Runs of one arm (algorithm, task) differ in their seed only: every setting that all of them
    recorded in config.json has one value (a key added to the config later is absent from the
    older runs, and those ran with its default). Keeps a preset changed mid-record out of a row."""
    from analysis.load import recorded_settings, run_configs

    checked = 0
    for record, profile in ((ROOT / "docs" / "evidence", "evidence"), (ROOT / "docs" / "validation", "validate-100k")):
        arms: dict[tuple[str, str], list[dict]] = {}
        for (algo, env, _), config in run_configs(record, profile).items():
            arms.setdefault((algo, env), []).append(config)
        for arm, configs in arms.items():
            split = {k: v for k, v in recorded_settings(configs).items() if len(v) > 1}
            assert not split, (arm, split)
            checked += len(configs)
    assert checked >= 100


def test_figure_subtitle_reads_t1_from_the_runs_configs():
    """The evidence figures' T1 words come from each run's t1 and total_steps: per task the
    fraction most arms run (mave-lin-slow's T1 = T is its label's), other tasks named, the
    off-line arms' own; a budget whose T1 is no fraction of it is given in steps."""
    import pandas as pd
    from analysis.figures import t1_words

    def runs(rows):  # two evaluations a run; an off-line arm's second is in its off-line phase
        return pd.DataFrame([dict(algo=a, env=e, seed=s, t1=t, total_steps=n,
                                  phase="offline" if i and "offline" in a else "online")
                             for a, e, s, t, n in rows for i in range(2)])
    hopper = [(a, "Hopper-v5", s, 16667, 100000) for a in ("sac", "mave-lin", "td3") for s in range(3)]
    cheetah = [(a, "HalfCheetah-v5", s, 33333, 100000) for a in ("sac", "mave-lin") for s in range(2)]
    slow = [("mave-lin-slow", "Hopper-v5", s, 100000, 100000) for s in range(3)]
    offline = [("mave-offline-mid", "Hopper-v5", 0, 50000, 100000)]
    assert t1_words(runs(hopper + cheetah + slow + offline)) == \
        "T1 = T/6, T/3 on HalfCheetah-v5 (k = t/T1 reaches 1 at T1); the off-line arms stop interacting at T/2"
    assert t1_words(runs(cheetah)) == "T1 = T/3 (k = t/T1 reaches 1 at T1)"
    assert t1_words(runs([("sac", "Hopper-v5", 0, 25000, 60000)])) == "T1 = 25k (k = t/T1 reaches 1 at T1)"
    assert t1_words(runs(cheetah).iloc[0:0]) == "k = t/T1 reaches 1 at T1"


def test_a_family_fixed_with_part_of_its_runs_in_shows_its_confirmatory_part_alone(tmp_path):
    """The seeds that came in after the family was fixed get their own labelled test: here the early
    seeds lead by 1,000 and the later ones are level, so the family's row is decided and its
    confirmatory part is not."""
    for seed in range(10):
        lead = 1000.0 if seed < 5 else 0.0
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [2000.0 + lead + 10 * (seed % 3)] * 10, profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [2000.0 + 10 * (seed % 2)] * 10, profile="evidence")
    plan = {"primary": {"level": 0.05, "confirmatory": {"Hopper-v5": "5-9"},
                        "comparisons": [{"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"]}]}}
    runs = claims.per_run(claims.complete_runs(claims.load_runs(tmp_path, "evidence")))
    family = claims.primary_family(runs, plan)
    column = [c for c in family if c.startswith("confirmatory part")]
    assert column == ["confirmatory part: the runs after the family was fixed (uncorrected)"]
    words = family[column[0]].iloc[0]
    assert words.startswith("seeds 5-9 (5 / 5): ") and float(words.split("p ")[-1]) > 0.05
    assert family["verdict"].iloc[0].startswith("reproduced")  # all ten: the early seeds' lead decides it
    assert "confirmatory" not in "".join(claims.primary_family(runs, {"primary": {**plan["primary"], "confirmatory": {}}}))


def test_a_primary_row_shows_a_rank_check_beside_welch(tmp_path):
    """One far run moves Welch's test and hardly moves a rank test: the row shows both, the rank
    check labelled as a sensitivity reading (here Welch does not decide and Mann-Whitney is small)."""
    from scipy.stats import mannwhitneyu
    mave = [100.0, 110.0, 120.0, 130.0, 140.0, 150.0, 3000.0]  # one run far above the rest
    sac = [300.0, 310.0, 320.0, 330.0, 340.0, 350.0, 360.0]
    for seed, (m, s_) in enumerate(zip(mave, sac)):
        write_run(tmp_path, "mave-lin", "Hopper-v5", seed, STEPS, [m] * 10, profile="evidence")
        write_run(tmp_path, "sac", "Hopper-v5", seed, STEPS, [s_] * 10, profile="evidence")
    plan = {"primary": {"level": 0.05, "comparisons": [{"claim": "1", "task": "Hopper-v5", "arms": ["mave-lin", "sac"]}]}}
    runs = claims.per_run(claims.complete_runs(claims.load_runs(tmp_path, "evidence")))
    row = claims.primary_family(runs, plan).iloc[0]
    assert row["verdict"] == "undecided at this budget"
    p = mannwhitneyu(mave, sac, alternative="two-sided").pvalue
    assert row["rank check (sensitivity)"] == f"P(MAVE > SAC) {1 / 7:.2f}, Mann-Whitney p {p:.3g}" and p < 0.05


def test_the_tidy_table_is_the_pages_table_from_anywhere(tmp_path, monkeypatch):
    """claims.tidy(), as a notebook calls it (from another folder, no arguments), gives the rows
    docs/CLAIMS.md renders from the committed record."""
    root = Path(__file__).resolve().parents[1]
    _, page_table = claims.section(root / "docs" / "evidence", root / "docs" / "BENCHMARKS.json", "make claims")
    monkeypatch.chdir(tmp_path)
    table = claims.tidy()
    assert len(table) > 0
    pd.testing.assert_frame_equal(table, page_table)


def test_the_noise_readings_quote_each_policys_rows_and_name_what_is_not_run():
    """docs/REPRODUCTION.md's noise block: claim 1 under each reading and claim N per arm, from the
    claims table's own rows; a pair with no rows reads "not run yet"."""
    from analysis.claims_readings import noise_readings, reading_pairs
    plan = {"secondary": [{"claim": "1", "task": "HalfCheetah-v5", "arms": ["m-var", "s-var"]},
                          {"claim": "1", "task": "HalfCheetah-v5", "arms": ["m", "s"], "profile": "evidence-300k"},
                          {"claim": "1", "task": "HalfCheetah-v5", "arms": ["q-var", "r-var"]},
                          {"claim": "N", "task": "HalfCheetah-v5", "arms": ["q-var", "q"]},
                          {"claim": "N", "task": "HalfCheetah-v5", "arms": ["r-var", "r"]}],
            "exploratory": [{"claim": "N", "arms": ["m-var", "m"]}, {"claim": "N", "arms": ["s-var", "s"]}]}
    assert reading_pairs(plan) == [("HalfCheetah-v5", ("m-var", "s-var"), ("m", "s")),
                                   ("HalfCheetah-v5", ("q-var", "r-var"), ("q", "r"))]

    def row(family, claim, arms, final, test, verdict, budget="100k steps"):
        return {"family": family, "claim": claim, "task": "HalfCheetah-v5", "arms (complete runs)": arms,
                "budget": budget, "final return": final, "test (fixes the verdict)": test, "verdict": verdict}
    table = pd.DataFrame([
        row("primary (Holm, 1 tests)", "1. MAVE above", "m - s (5 / 5)", "1 vs 9: -8 [-9, -7]",
            "Welch [-10, -6]; p 0.001, Holm p 0.001", "contradicted at 100k steps"),
        row("secondary (exploratory)", "1. MAVE above", "m - s (3 / 3)", "2 vs 7: -5 [-6, -4]",
            "Welch [-7, -3]", "contradicted at 300k steps", budget="300k steps"),
        row("secondary (exploratory)", "1. MAVE above", "m-var - s-var (4 / 5)", "3 vs 8: -5 [-6, -4]",
            "Welch [-8, -2]", "contradicted at 100k steps"),
        row("secondary (exploratory)", "N. moves s", "s-var - s (5 / 5)", "8 vs 9: -1 [-3, 1]",
            "Welch [-4, 2]", "not shown to move it")])
    text = noise_readings(table, plan)
    first, second = [line for line in text.splitlines() if line.startswith("- ")]
    assert "as a std, 1 vs 9: -8 [-9, -7]; Welch [-10, -6]: contradicted at 100k steps (5 / 5 runs)" in first
    assert "300k" not in first  # the record's budget only, never a longer profile's row
    assert "(`m-var` against `s-var`), 3 vs 8: -5 [-6, -4]; Welch [-8, -2]: contradicted at 100k steps (4 / 5 runs)" in first
    assert "moves `s`: 8 vs 9: -1 [-3, 1]; Welch [-4, 2]: not shown to move it (5 / 5 runs); `m`: not run yet." in first
    assert second.count("not run yet") == 4


def test_a_budget_reads_in_thousands_then_millions():
    from analysis.pages import steps_words
    assert [steps_words(n) for n in (30000, 100000, 300000, 1000000, 1500000, 3000000)] == \
        ["30k steps", "100k steps", "300k steps", "1M steps", "1.5M steps", "3M steps"]


def test_a_row_with_too_few_runs_is_decided_by_more_runs_whatever_its_claim():
    """Claim 7's bias rows, like the return rows, say that more runs at this budget decide a row
    with too few; not 'this budget', which would read as if the runs in had decided it."""
    runs = pd.DataFrame({"algo": ["mave-lin", "mave-lin", "sac", "sac"], "env": ["Walker2d-v5"] * 4,
                         "q_bias": [1.0, 2.0, 3.0, 4.0], "last_step": [100000] * 4})
    r = claims_rows.q_bias_claim(claims_registry.CLAIMS["7"], runs, "Walker2d-v5", "mave-lin", "sac")
    assert r["verdict"].startswith("undecided: too few runs (mave-lin 2, sac 2")
    assert r["decided by"] == "3 complete runs an arm at this budget"

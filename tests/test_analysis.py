"""Analysis on synthetic CSVs with known values."""
import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis import figures, stats
from analysis.load import COLUMNS, SkippedFile, load_runs
from analysis.report import render_all
from synthetic import write_run

ROOT = Path(__file__).resolve().parents[1]


def test_columns_match_the_writer():
    from mave.runlog import COLUMNS as WRITER
    assert COLUMNS == WRITER


def test_loader_reads_runs_and_names_a_corrupt_file(tmp_path):
    write_run(tmp_path, "mave", "Hopper-v5", 0, [500, 1000], [1.0, 2.0])
    write_run(tmp_path, "sac", "Hopper-v5", 0, [500, 1000], [3.0, 4.0])
    bad = write_run(tmp_path, "sac", "Hopper-v5", 1, [500, 1000], [3.0, 4.0])
    bad.write_text(bad.read_text()[:-25])  # cut mid-row, as a half-written file would be
    wrong = write_run(tmp_path, "td3", "Hopper-v5", 0, [500], [1.0])
    wrong.write_text("a,b\n1,2\n")
    with pytest.warns(SkippedFile) as caught:
        df = load_runs(tmp_path)
    named = " ".join(str(w.message) for w in caught)
    assert str(bad) in named and str(wrong) in named
    assert sorted(df["algo"].unique()) == ["mave", "sac"]
    assert set(df["profile"]) == {"smoke"} and len(df) == 4
    assert load_runs(tmp_path, profile="paper").empty


def test_loader_names_a_file_from_before_policy_std(tmp_path):
    from analysis.load import OLD_COLUMNS
    path = write_run(tmp_path, "sac", "Hopper-v5", 0, [500], [1.0])
    lines = path.read_text().splitlines()
    path.write_text("\n".join([",".join(OLD_COLUMNS)] + [line.rsplit(",", 1)[0] for line in lines[1:]]) + "\n")
    with pytest.warns(SkippedFile, match="older harness, without the policy_std column"):
        assert load_runs(tmp_path).empty


def test_both_k_readings_are_told_apart_in_figures_2_and_4():
    for lit in ("mave", "mave-r", "mave-p", "mave-q", "mave-offline"):
        lin = "mave-lin" + lit[4:]
        assert figures.COLORS[lin] == figures.COLORS[lit]  # one colour family ...
        assert figures.line_style(lit) == "--" and figures.line_style(lin) == "-"  # ... two line styles
        assert "k=t/T1" in figures.LABELS[lin] and "k=1-eta^t" in figures.LABELS[lit]
    assert figures.line_style("sac") == "-"
    assert {"mave", "mave-lin", "mave-offline", "mave-lin-offline"} <= set(figures.FIGURE2)
    assert figures.FIGURE4[:4] == ["mave-lin", "mave-lin-r", "mave-lin-p", "mave-lin-q"]


def test_seed_band_mean_and_sd():
    df = pd.DataFrame({"seed": [0, 0, 1, 1], "step": [1, 2, 1, 2], "return_mean": [1.0, 2.0, 3.0, 6.0]})
    band = figures.seed_band(df)
    assert band["mean"].tolist() == [2.0, 4.0]
    assert band["sd"].tolist() == pytest.approx([np.std([1, 3], ddof=1), np.std([2, 6], ddof=1)])
    assert band["n"].tolist() == [2, 2]


def test_seed_band_aligns_seeds_with_different_steps():
    # seed 0 evaluated at 0, 10, 20; seed 1 at 0, 5, 10 (it stopped early)
    df = pd.DataFrame({"seed": [0, 0, 0, 1, 1, 1], "step": [0, 10, 20, 0, 5, 10],
                       "return_mean": [0.0, 10.0, 20.0, 0.0, 1.0, 2.0]})
    band = figures.seed_band(df).set_index("step")
    assert band.loc[5, "mean"] == pytest.approx((5.0 + 1.0) / 2)  # seed 0 interpolated at 5
    assert band.loc[20, "n"] == 1 and band.loc[20, "mean"] == 20.0  # never extrapolated


def test_final_return_window():
    df = pd.DataFrame({"profile": "p", "algo": "a", "env": "E", "seed": 0,
                       "step": np.arange(1, 21), "return_mean": np.arange(1.0, 21.0)})
    finals = stats.final_returns(df)
    assert finals["final_return"].item() == pytest.approx((19 + 20) / 2)  # last 10% of 20 evaluations
    assert stats.final_returns(df.iloc[:3])["final_return"].item() == 3.0  # at least one


def test_iqm_and_probability_of_improvement():
    assert stats.iqm(np.array([0.0, 1.0, 2.0, 100.0])) == pytest.approx(1.5)
    assert stats.iqm(np.arange(8.0)) == pytest.approx(np.mean([2, 3, 4, 5]))
    assert stats.probability_of_improvement(np.array([2.0, 3.0]), np.array([1.0, 2.0])) == pytest.approx(0.875)


def test_bootstrap_interval_covers_and_narrows():
    rng = np.random.default_rng(1)
    x = rng.normal(5.0, 1.0, 200)
    lo, hi = stats.stratified_bootstrap_ci([x], lambda s: s[0].mean(-1))
    assert lo < x.mean() < hi and hi - lo < 0.5
    const = stats.stratified_bootstrap_ci([np.full(5, 2.0)], lambda s: s[0].mean(-1))
    assert const == (2.0, 2.0)


# Produced once by rliable 1.2.0 itself (arch 7.2.0, scipy 1.17.1, numpy 2.2.6, pandas 2.3.3, in a
# throwaway venv: rliable cannot be imported beside pandas 3): rly.get_interval_estimates with
# reps=50000 of metrics.aggregate_mean, metrics.aggregate_iqm and metrics.probability_of_improvement
# on these 10-run x 3-task score matrices.
RLIABLE_A = [[0.661, 0.392, 0.75], [0.788, 0.21, 0.34], [0.626, 0.537, 0.597], [0.429, 0.776, 0.756],
             [0.613, 0.825, 0.694], [0.428, 0.674, 0.408], [0.776, 0.59, 0.563], [0.464, 0.845, 0.569],
             [0.514, 0.53, 0.706], [0.673, 0.683, 0.686]]
RLIABLE_B = [[1.142, 0.378, 0.346], [0.256, 0.685, 0.839], [0.466, 0.248, 0.253], [0.695, 0.723, 0.663],
             [0.3, 0.57, 0.535], [0.566, 0.761, 0.567], [0.704, 0.52, 0.587], [0.689, 0.063, 0.404],
             [0.359, 0.308, 0.417], [0.948, 0.24, 0.79]]
RLIABLE = {"A": {"mean": 0.6034333333333334, "iqm": 0.61975, "mean_ci": (0.5471666666666667, 0.6566666666666666),
                 "iqm_ci": (0.551125, 0.6785640625)},
           "B": {"mean": 0.5340666666666667, "iqm": 0.5279375, "mean_ci": (0.45293333333333335, 0.6155341666666667),
                 "iqm_ci": (0.4235609375, 0.6247499999999999)},
           "poi": 0.6, "poi_ci": (0.4466666666666667, 0.7466666666666667)}


def test_aggregates_match_rliable():
    for name, matrix in (("A", RLIABLE_A), ("B", RLIABLE_B)):
        groups = [np.array(col) for col in np.array(matrix).T]
        want = RLIABLE[name]
        assert stats.mean_of_task_means([g[None] for g in groups])[0] == pytest.approx(want["mean"], abs=1e-12)
        assert stats.iqm(np.concatenate(groups)) == pytest.approx(want["iqm"], abs=1e-12)
        # the intervals come from another random stream: equal to Monte Carlo error
        assert stats.stratified_bootstrap_ci(groups, stats.mean_of_task_means) == pytest.approx(want["mean_ci"], abs=3e-3)
        assert stats.stratified_bootstrap_ci(groups, stats.pooled_iqm) == pytest.approx(want["iqm_ci"], abs=5e-3)
    finals = pd.DataFrame([{"algo": algo, "env": f"T{t}", "seed": i, "final_return": v}
                           for algo, m in (("mave", RLIABLE_A), ("sac", RLIABLE_B))
                           for i, row in enumerate(m) for t, v in enumerate(row)])
    table = stats.improvement_table(finals).set_index("baseline")
    assert table.loc["sac", "p_improvement"] == pytest.approx(RLIABLE["poi"], abs=1e-12)
    assert (table.loc["sac", "ci_low"], table.loc["sac", "ci_high"]) == pytest.approx(RLIABLE["poi_ci"], abs=5e-3)


def test_aggregate_is_the_mean_of_task_means_over_common_tasks_with_fixed_references():
    refs = pd.DataFrame({"random": [0.0, 0.0, 0.0], "reference": [1.0, 1.0, 1.0],
                         "reference_name": ["r", "r", "r"]}, index=pd.Index(["A", "B", "C"], name="env"))
    rows = [("x", "A", 0.0)] * 10 + [("x", "B", 1.0)] * 3 + [("y", "A", 0.5)] * 5 + [("y", "B", 0.5)] * 5 \
        + [("x", "C", 7.0)] * 5  # only x ran C: it cannot enter a shared aggregate
    finals = pd.DataFrame(rows, columns=["algo", "env", "final_return"]).assign(seed=range(len(rows)))
    table, tasks = stats.aggregate_table(finals, refs)
    table = table.set_index("algo")
    assert tasks == ["A", "B"]
    assert table.loc["x", "mean"] == pytest.approx(0.5)  # rliable's 0.5; pooling would give 3/13
    assert table.loc["x", "interval"].startswith("blank: 3 runs") and np.isnan(table.loc["x", "mean_ci"][0])
    assert table.loc["y", "interval"] == "" and table.loc["y", "mean_ci"] == pytest.approx((0.5, 0.5))
    # y's number does not move when another algorithm joins the folder
    alone, _ = stats.aggregate_table(finals[finals["algo"] == "y"], refs)
    assert alone.set_index("algo").loc["y", "mean"] == table.loc["y", "mean"]


def test_reference_scores_file_covers_the_paper_tasks():
    refs = stats.reference_scores()
    assert set(figures.TASKS) <= set(refs.index)
    assert (refs["reference"] > refs["random"]).all() and refs["reference_name"].str.len().gt(0).all()


def test_summary_counts_complete_runs_gives_last_steps_and_blanks_small_samples():
    finals = pd.DataFrame({"algo": "sac", "env": "E", "seed": [0, 1, 2], "final_return": [1.0, 2.0, 3.0],
                           "last_step": [1000, 1000, 900]})
    row = stats.summary_table(finals).iloc[0]
    assert row["runs"] == 3 and row["last_steps"] == "900-1000"
    assert np.isnan(row["mean_ci_low"]) and row["interval"] == "blank: 3 runs (< 5)"
    five = pd.DataFrame({"algo": "sac", "env": "E", "seed": range(5), "final_return": [1.0, 2, 3, 4, 5],
                         "last_step": 1000})
    row = stats.summary_table(five).iloc[0]  # Student's t: 3 +- t(0.975, 4) sd / sqrt(5) = 3 +- 1.963
    assert (row["mean_ci_low"], row["mean_ci_high"]) == pytest.approx((3 - 1.9632, 3 + 1.9632), abs=1e-3)


def test_normalised_scores_per_task():
    refs = pd.DataFrame({"random": [0.0, 100.0], "reference": [10.0, 300.0], "reference_name": ["r", "r"]},
                        index=pd.Index(["A", "B"], name="env"))
    finals = pd.DataFrame({"env": ["A", "A", "B", "B", "C"], "algo": ["x", "y", "x", "y", "x"],
                           "final_return": [0.0, 10.0, 100.0, 200.0, 5.0]})
    assert stats.normalised(finals, refs)["score"].tolist() == [0.0, 1.0, 0.0, 0.5]  # C has no reference


def synthetic_results(root):
    steps = list(range(500, 5001, 500))
    for seed in range(3):
        write_run(root, "mave", "Hopper-v5", seed, steps, [s / 10 + seed for s in steps],
                  q_bias=[1.0] * 10, model_state_mse=[0.1] * 10, model_reward_mse=[0.2] * 10, k=[0.5] * 10)
        write_run(root, "sac", "Hopper-v5", seed, steps, [s / 20 + seed for s in steps], q_bias=[5.0] * 10)
        write_run(root, "mave-offline", "Hopper-v5", seed, steps, [s / 10 for s in steps],
                  phases=["online"] * 5 + ["offline"] * 5)
        write_run(root, "mave-r", "Hopper-v5", seed, steps, [s / 30 for s in steps])


def test_render_all_writes_every_figure_and_table(tmp_path):
    synthetic_results(tmp_path / "results")
    df, written = render_all(tmp_path / "results", tmp_path / "figs")
    names = {p.name for p in written}
    assert {"figure2.png", "figure2.pdf", "figure4.png", "figure4.pdf", "mechanism.png",
            "mechanism.pdf", "stats.md", "stats.csv"} <= names
    assert all((tmp_path / "figs" / n).stat().st_size > 0 for n in names)
    table = pd.read_csv(tmp_path / "figs" / "stats.csv")
    mave = table[table["algo"] == "mave"].iloc[0]
    assert mave["runs"] == 3 and mave["mean"] == pytest.approx(500 + 1)  # final step 5000/10 + mean seed
    improvement = pd.read_csv(tmp_path / "figs" / "stats_improvement.csv").set_index("baseline")
    assert improvement.loc["sac", "p_improvement"] == 1.0


@pytest.mark.parametrize("results,profile,needle", [("nowhere", None, "does not exist"),
                                                    ("results", "paperr", "no runs of profile 'paperr'"),
                                                    ("results", None, "unreadable")])
def test_bad_input_is_one_error_line_and_overwrites_no_figure(tmp_path, results, profile, needle):
    synthetic_results(tmp_path / "results")
    if needle == "unreadable":
        (tmp_path / "results" / "smoke" / "sac" / "Hopper-v5" / "seed_0" / "eval.csv").write_bytes(b"\xff\xfe\x00")
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "figure2.png").write_bytes(b"an earlier figure")
    cmd = [sys.executable, "-m", "analysis", "--results", str(tmp_path / results), "--figures", str(figs)]
    res = subprocess.run(cmd + (["--profile", profile] if profile else []), cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], res.stderr
    assert [p.name for p in figs.iterdir()] == ["figure2.png"] and (figs / "figure2.png").read_bytes() == b"an earlier figure"


def test_loader_tolerates_a_bom_and_a_trailing_blank_line_and_names_wrong_columns(tmp_path):
    path = write_run(tmp_path, "sac", "Hopper-v5", 0, [500, 1000], [1.0, 2.0])
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes() + b"\n\n")
    assert len(load_runs(tmp_path)) == 2
    header, *rows = path.read_text(encoding="utf-8-sig").splitlines()
    path.write_text(header + ",extra_col\n" + "\n".join(r + ",1" for r in rows if r) + "\n")
    with pytest.warns(SkippedFile, match="extra extra_col"):
        load_runs(tmp_path)
    cols = header.split(",")
    path.write_text(",".join(c for c in cols if c != "q_bias") + "\n")
    with pytest.warns(SkippedFile, match="missing q_bias"):
        load_runs(tmp_path)
    path.write_text(",".join([cols[1], cols[0], *cols[2:]]) + "\n")
    with pytest.warns(SkippedFile, match="another order"):
        load_runs(tmp_path)


def test_one_identity_per_run_whichever_folder_results_names(tmp_path):
    from analysis.load import DuplicateRun, run_identity
    path = write_run(tmp_path / "results", "sac", "Hopper-v5", 3, [500], [1.0], profile="demo")
    assert run_identity(path, tmp_path / "results") == ("demo", "sac", "Hopper-v5", 3)
    assert run_identity(path, tmp_path) == ("demo", "sac", "Hopper-v5", 3)  # one level up
    assert run_identity(path, tmp_path / "results" / "demo") == ("demo", "sac", "Hopper-v5", 3)
    df, _ = render_all(tmp_path, tmp_path / "figs")  # RESULTS one level up still draws
    assert len(df) == 1
    write_run(tmp_path / "copy", "sac", "Hopper-v5", 3, [500], [5.0], profile="demo")
    with pytest.warns(DuplicateRun, match="second copy of demo/sac/Hopper-v5/3"):
        assert load_runs(tmp_path)["return_mean"].tolist() == [5.0]  # copy/ sorts first


def test_each_run_carries_its_state_and_config(tmp_path):
    done = write_run(tmp_path, "mave-offline", "Hopper-v5", 0, [500], [1.0])
    (done.parent / "DONE").write_text("{}")
    (done.parent / "config.json").write_text(json.dumps({"config": {"t1": 250, "total_steps": 500}}))
    failed = write_run(tmp_path, "mave-offline", "Hopper-v5", 1, [500], [1.0], done=False)
    (failed.parent / "error.txt").write_text("boom")
    write_run(tmp_path, "mave-offline", "Hopper-v5", 2, [500], [1.0], done=False)
    df = load_runs(tmp_path).set_index("seed")
    assert df.loc[0, "status"] == "complete" and df.loc[1, "status"] == "failed" and df.loc[2, "status"] == "unfinished"
    assert df.loc[0, "t1"] == 250 and df.loc[0, "total_steps"] == 500 and pd.isna(df.loc[2, "t1"])


def test_offline_curve_starts_at_the_configs_t1_even_with_no_offline_rows():
    df = pd.DataFrame({"algo": "mave-offline", "env": "E", "seed": 0, "step": [1, 2, 3, 4], "t1": 2,
                       "phase": ["online", "online", "offline", "offline"], "return_mean": [0, 1, 2, 3.0]})
    part, t1 = figures.offline_part(df)
    assert t1 == 2 and part["step"].tolist() == [2, 3, 4]
    # a run stopped before T1: nothing off-line to draw, and T1 is not guessed from the last step
    early = df[df["step"] <= 1].assign(t1=3)
    part, t1 = figures.offline_part(early)
    assert t1 == 3 and part.empty


def test_analysis_never_imports_torch():
    code = ("import sys, analysis.load, analysis.stats, analysis.figures, analysis.report; "
            "sys.exit('torch' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_several_profiles_need_a_choice(tmp_path):
    write_run(tmp_path, "mave", "Hopper-v5", 0, [500], [1.0], profile="smoke")
    write_run(tmp_path, "mave", "Hopper-v5", 0, [500], [1.0], profile="demo")
    with pytest.raises(ValueError, match="choose one with PROFILE"):
        render_all(tmp_path, tmp_path / "figs")
    df, _ = render_all(tmp_path, tmp_path / "figs", "demo")
    assert set(df["profile"]) == {"demo"}


def test_notebook_runs(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    synthetic_results(tmp_path / "results")
    nb = nbformat.read(ROOT / "analysis" / "explore.ipynb", as_version=4)
    monkeypatch.setenv("MAVE_RESULTS", str(tmp_path / "results"))
    monkeypatch.setenv("MAVE_FIGURES", str(tmp_path / "figs"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT)}}).execute()
    assert (tmp_path / "figs" / "figure2.png").exists()


def test_notebook_opens_on_the_committed_record_with_no_setting(tmp_path, monkeypatch):
    """A fresh clone has no results/: the notebook reads docs/evidence, picks its profile, and
    draws into a temporary folder, never over paper_figures/."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    for name in ("MAVE_RESULTS", "MAVE_PROFILE", "MAVE_FIGURES"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # where the kernel's temporary folder goes
    committed = {p: p.read_bytes() for p in (ROOT / "paper_figures").rglob("*") if p.is_file()}
    nb = nbformat.read(ROOT / "analysis" / "explore.ipynb", as_version=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT / "analysis")}}).execute()
    said = "".join(o.get("text", "") for o in nb.cells[1].outputs)
    assert "showing evidence;" in said
    drawn = list(tmp_path.glob("mave-explore-*/figure2.png"))
    assert len(drawn) == 1
    assert {p: p.read_bytes() for p in (ROOT / "paper_figures").rglob("*") if p.is_file()} == committed


def validation_runs(results, pair, finals_ours, finals_ref, env="Hopper-v5", done=True):
    steps = [10000, 20000, 30000]
    for arm, finals in zip(pair, (finals_ours, finals_ref)):
        for seed, final in enumerate(finals):
            write_run(results, arm, env, seed, steps, [final / 3, final / 2, final], profile="validate",
                      done=done)


def verdicts(results):
    from analysis.validation import write
    text = write(results, results / "VALIDATION.md", "make validate")
    return {tuple(c.strip() for c in line.split("|")[1:4]): line.split("|")[-2].strip()
            for line in text.splitlines() if line.startswith("| Hopper-v5 | ") and " / " in line}


def test_validation_verdicts_can_say_same_worse_better_and_did_not_learn(tmp_path):
    same = [900.0, 1000.0, 1100.0, 950.0, 1050.0]
    validation_runs(tmp_path, ("sac-ref", "sb3-sac"), same, same)  # identical distributions
    validation_runs(tmp_path, ("td3-ref", "sb3-td3"), [x - 400 for x in same], same)  # shifted down
    validation_runs(tmp_path, ("sac", "sac-ref"), same, same)
    validation_runs(tmp_path, ("mave-lin", "sac"), [150.0, 160.0, 170.0], [155.0, 165.0, 175.0],
                    env="HalfCheetah-v5")  # both below HalfCheetah's threshold (500)
    found = verdicts(tmp_path)
    assert found[("Hopper-v5", "sac-ref", "sb3-sac")] == "not shown different with 5 runs"
    assert found[("Hopper-v5", "td3-ref", "sb3-td3")] == "ours worse"
    text = (tmp_path / "VALIDATION.md").read_text()
    assert "| HalfCheetah-v5 | mave-lin | sac |" in text
    cheetah = next(line for line in text.splitlines() if line.startswith("| HalfCheetah-v5 | mave-lin | sac |"))
    assert cheetah.rstrip(" |").endswith("did not learn") and "not shown" not in cheetah


def test_validation_names_the_arm_that_did_not_learn_and_counts_complete_runs_only(tmp_path):
    validation_runs(tmp_path, ("mave-lin", "sac"), [150.0, 160.0, 170.0], [600.0, 700.0, 800.0])
    validation_runs(tmp_path, ("sac-ref", "sb3-sac"), [900.0, 1000.0, 1100.0], [500.0, 600.0, 700.0])
    # unfinished runs far above: they must not move the verdict
    for seed in range(3, 6):
        write_run(tmp_path, "sb3-sac", "Hopper-v5", seed, [10000], [5000.0], profile="validate", done=False)
    found = verdicts(tmp_path)
    assert found[("Hopper-v5", "mave-lin", "sac")] == "mave-lin did not learn"
    assert found[("Hopper-v5", "sac-ref", "sb3-sac")] == "ours better"
    assert "3 unfinished" in (tmp_path / "VALIDATION.md").read_text()


def test_welch_interval_matches_scipys_test_and_covers_the_truth():
    from scipy.stats import ttest_ind, ttest_1samp
    x, y = np.array([1.0, 2.0, 3.0]), np.array([4.0, 6.0, 8.0, 7.0])
    want = ttest_ind(x, y, equal_var=False).confidence_interval(0.95)
    assert stats.welch_ci(x, y) == pytest.approx((want.low, want.high), rel=1e-9)
    want = ttest_1samp(y, 0.0).confidence_interval(0.95)
    assert stats.t_ci(y) == pytest.approx((want.low, want.high), rel=1e-9)
    # mean absolute deviations from the medians: x's [1, 0, 1], y's [2.5, 0.5, 1.5, 0.5]
    assert stats.spread_ci(x, y) == pytest.approx(stats.welch_ci(np.array([1.0, 0, 1]), np.array([2.5, 0.5, 1.5, 0.5])))
    rng = np.random.default_rng(0)
    x, y = rng.normal(10, 1, 50), rng.normal(8, 1, 50)
    lo, hi = stats.welch_ci(x, y)
    assert lo < 2 < hi and hi - lo < 1.5
    # no spread at all: no interval, so nothing is decided by it
    assert all(np.isnan(stats.welch_ci(np.full(3, 5.0), np.full(3, 2.0))))
    from analysis.claims_registry import CLAIMS
    from analysis.claims_rows import verdict
    assert verdict(CLAIMS["1"], 1, *stats.welch_ci(np.full(3, 5.0), np.full(3, 2.0))) == "undecided at this budget"
    assert verdict(CLAIMS["7"], -1, *stats.welch_ci(np.full(3, 1.0), np.full(3, 2.0))) == "not shown"  # an interval across 0 shows nothing either way
    assert all(np.isnan(stats.welch_ci(np.array([1.0]), y))) and all(np.isnan(stats.t_ci(np.array([1.0]))))


def test_one_run_an_arm_gets_no_difference_verdict():
    from analysis import validation
    x, y = np.array([400.0]), np.array([500.0])
    assert validation.verdict(x, y, 300.0, "sac", "sb3-sac") == "too few runs (3 an arm needed)"
    assert validation.verdict(np.full(3, 400.0), np.full(3, 400.0), 300.0, "sac", "sb3-sac") == "no spread: undecided"


def test_equivalence_rule_can_say_equivalent_different_and_how_many_runs():
    """The 100k rule: the 90% Welch interval inside +-20% of the reference's mean is `equivalent`;
    a 95% interval off 0 is a difference; else the runs an arm the spread would need."""
    from scipy.stats import t as student_t

    from analysis import validation
    ref = np.array([950.0, 1000.0, 1050.0, 980.0, 1020.0])
    assert validation.verdict(ref + 5, ref, 300.0, "a", "b", 0.2) == "equivalent (within +-200)"
    assert validation.verdict(ref - 400, ref, 300.0, "a", "b", 0.2) == "ours worse"
    wide = np.array([300.0, 1700.0, 600.0, 1400.0, 1000.0])
    got = validation.verdict(wide, ref, 300.0, "a", "b", 0.2)
    need = validation.runs_needed(wide, ref, 200.0)
    assert got == (f"not shown equal with 5 runs (about {need} an arm for 80% power, if the difference and "
                   "spread are as measured)") and need > 5
    # planned by power: at `need` runs an arm the equivalence test says equivalent 80% of the time, one
    # fewer less; more than the n at which the expected interval just fits, where it decides about half the time
    vx, vy, diff = wide.var(ddof=1), ref.var(ddof=1), wide.mean() - ref.mean()
    df = lambda n: (n - 1) * (vx + vy) ** 2 / (vx**2 + vy**2)  # noqa: E731  (Welch's, equal arms)
    half = lambda n: student_t.ppf(0.95, df(n)) * np.sqrt((vx + vy) / n)  # noqa: E731
    assert stats.equivalence_power_at(vx, vy, diff, 200.0, need) >= 0.8 > stats.equivalence_power_at(vx, vy, diff, 200.0, need - 1)
    edge = next(n for n in range(2, 1000) if half(n) < 200 - abs(diff))
    assert need > edge and stats.equivalence_power_at(vx, vy, diff, 200.0, edge) < 0.6
    sim = np.random.default_rng(0)  # the power as simulated, at `need`
    a, b = sim.normal(diff, np.sqrt(vx), (20_000, need)), sim.normal(0.0, np.sqrt(vy), (20_000, need))
    d, se = a.mean(1) - b.mean(1), np.sqrt(a.var(1, ddof=1) / need + b.var(1, ddof=1) / need)
    assert abs(np.mean(np.abs(d) + student_t.ppf(0.95, 2 * need - 2) * se < 200.0) - 0.8) < 0.04
    far = np.array([1300.0, 1350.0, 1150.0, 1450.0, 950.0])  # measured difference (240) beyond the margin
    assert validation.runs_needed(far, ref, 200.0) is None
    label = validation.verdict(np.array([500.0, 1900.0, 800.0, 1600.0, 1400.0]), ref, 300.0, "a", "b", 0.2)
    assert label == ("not shown equal with 5 runs (the measured difference, 240, lies outside the margin of +-200: "
                     "more runs would move this toward a difference, not toward equal)")
    # arms of unequal size name both counts
    assert validation.verdict(wide[:4], ref, 300.0, "a", "b", 0.2).startswith("not shown equal with 4 and 5 runs")


def test_a_pair_verdict_read_before_its_planned_runs_says_it_is_interim():
    from analysis import validation
    ref = [950.0, 1000.0, 1050.0, 980.0, 1020.0]
    rows = [{"env": "Hopper-v5", "algo": a, "seed": s, "final_return": f, "auc": f / 2}
            for a, finals in (("a", [x + 5 for x in ref]), ("b", ref)) for s, f in enumerate(finals)]
    full = pd.DataFrame(rows)
    short = full[~((full["algo"] == "a") & (full["seed"] == 4))]
    planned = {("a", "Hopper-v5"): 5, ("b", "Hopper-v5"): 5}
    judge = lambda df, plan: validation.comparison(  # noqa: E731
        df, df, [("a", "b")], {"Hopper-v5": 300.0}, 0.2, None, plan)["verdict"].iloc[0]
    assert judge(full, planned) == "equivalent (within +-200)"
    assert judge(short, planned) == "equivalent (within +-200) (interim: 4 of 5 planned runs an arm)"
    assert judge(short, None) == "equivalent (within +-200)"
    # too few runs decide nothing, so there is nothing provisional to mark
    assert judge(short[short["seed"] < 2], planned) == "too few runs (3 an arm needed)"


MBPO_REF_RUNS = "docs/validation/validate-100k/mbpo-ref/Hopper-v5"  # the record's mbpo-ref seeds


def test_the_validation_pages_account_of_mbpo_refs_first_seed_0_run_matches_both_runs_files():
    """docs/VALIDATION.md's paragraph on which mbpo-ref run is shown: the first run (Intel, to 50k, in git
    history) and the record's run agree while acting at random, part once updates begin, and lie
    above and below the published band at 50k."""
    import io
    from analysis import validation
    from analysis.load import load_runs
    first_commit, run = "c5be7e3", f"{MBPO_REF_RUNS}/seed_0"
    shown = subprocess.run(["git", "show", f"{first_commit}:{run}/eval.csv"], cwd=ROOT, capture_output=True,
                           text=True)
    if shown.returncode != 0:
        pytest.skip("this checkout has no git history")
    page = (ROOT / "docs" / "VALIDATION.md").read_text()
    assert f"commit {first_commit}" in page and "Which `mbpo-ref` run is shown" in page
    first = pd.read_csv(io.StringIO(shown.stdout)).set_index("step")["return_mean"]
    record = load_runs(ROOT / "docs" / "validation", "validate-100k")
    now = record[(record["algo"] == "mbpo-ref") & (record["seed"] == 0)]
    assert first.index.max() == 50000 and now["step"].max() > 52500
    cfg_then = json.loads(subprocess.run(["git", "show", f"{first_commit}:{run}/config.json"], cwd=ROOT,
                                         capture_output=True, text=True, check=True).stdout)
    cfg_now = json.loads((ROOT / run / "config.json").read_text())
    assert "Intel" in cfg_then["versions"]["cpu"] and "AMD EPYC" in cfg_now["versions"]["cpu"]
    assert cfg_now["config"]["warmup_steps"] == 5000
    by_step = now.set_index("step")["return_mean"]
    random_phase = [s for s in first.index if s <= 5000]
    assert np.allclose(first[random_phase], by_step[random_phase], rtol=1e-6)  # "about 7 digits"
    assert not np.isclose(first[6000], by_step[6000], rtol=1e-3)
    grid = yaml.safe_load((ROOT / "sweeps" / "grids" / "validate-100k.yaml").read_text())
    at_50k = next(p for p in grid["published"]["mbpo-ref"]["Hopper-v5"] if p["step"] == 50000)
    assert (first[[48000, 49000, 50000]] > at_50k["high"]).all()
    assert validation.band_at(now, at_50k, 50000, grid["published_window"])[1] == "below"


def test_the_validation_pages_account_of_why_seed_1_goes_on_matches_the_record():
    """docs/VALIDATION.md's paragraph on why seed 0 stops at 55k: the record's seed 0 run is unfinished at
    55k, and seed 1 is the same settings trained from step 0."""
    from analysis import validation
    from analysis.load import load_runs
    page = (ROOT / "docs" / "VALIDATION.md").read_text()
    assert "Why seed 0 stops at 55k and seed 1 goes on" in page and "at 55k steps" in page
    record = load_runs(ROOT / "docs" / "validation", "validate-100k")
    mbpo = record[record["algo"] == "mbpo-ref"]
    seed0, seed1 = (mbpo[mbpo["seed"] == s] for s in (0, 1))
    assert seed0["step"].max() == 55000
    assert seed1["step"].min() == 1000
    run = ROOT / MBPO_REF_RUNS
    assert not (run / "seed_0" / "DONE").exists()
    cfg0, cfg1 = (json.loads((run / f"seed_{s}" / "config.json").read_text())["config"] for s in (0, 1))
    assert cfg0["seed"] != cfg1["seed"] and validation.settings_differ([cfg0], [cfg1]) == ""


def test_a_run_against_a_published_curve_is_inside_below_above_or_not_reached(tmp_path):
    from analysis import validation
    from analysis.load import load_runs
    steps = list(range(1000, 76000, 1000))
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 0, steps, [2000.0 if s < 60000 else 3600.0 for s in steps],
              profile="validate-100k", done=False)
    published = {"mbpo-ref": {"Hopper-v5": [{"step": 50000, "mean": 1800, "low": 1200, "high": 2300},
                                            {"step": 75000, "mean": 3050, "low": 2500, "high": 3200},
                                            {"step": 100000, "mean": 3300, "low": 3100, "high": 3400}]}}
    got = validation.published_points(load_runs(tmp_path, "validate-100k"), published, 2500)
    # at 75k the run has half of the window 72.5k-77.5k: no mean is read from a part of it
    assert got["where"].tolist() == ["inside", "not reached", "not reached"]
    assert got["ours"].iloc[0] == 2000.0 and got["last_step"].iloc[0] == 75000
    assert "ours_late" not in got
    # read on the authors' counter (5k later): 55k is still 2,000, 80k is past the run's end
    late = validation.published_points(load_runs(tmp_path, "validate-100k"), published, 2500, offset=5000)
    assert late["where"].tolist() == got["where"].tolist()
    assert late["where_late"].tolist() == ["inside", "not reached", "not reached"]
    assert late["ours_late"].iloc[0] == 2000.0
    # a window that straddles the jump at 60k: the mean of the evaluations at 58k-62k
    steps60 = validation.published_points(load_runs(tmp_path, "validate-100k"), published, 2500, offset=10000)
    assert steps60["ours_late"].iloc[0] == (2 * 2000.0 + 3 * 3600.0) / 5
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 1, steps, [2000.0 if s < 60000 else 3600.0 for s in steps],
              profile="validate-100k", done=True)  # a finished run has all of its evaluations
    finished = validation.published_points(load_runs(tmp_path, "validate-100k"), published, 2500)
    assert finished[finished["seed"] == 1]["where"].tolist() == ["inside", "above", "not reached"]
    steps = list(range(1000, 79000, 1000))  # to 78k, past the window's end at 77.5k
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 0, steps, [2000.0 if s < 60000 else 3600.0 for s in steps],
              profile="validate-100k", done=False)
    got = validation.published_points(load_runs(tmp_path, "validate-100k"), published, 2500)
    got = got[got["seed"] == 0]
    assert got["where"].tolist() == ["inside", "above", "not reached"]


def null_verdicts(interval, draw, n=(3, 3), trials=2000, shift=0.0):
    """Share of trials in which `interval` excludes 0 when both arms come from `draw` (the second
    shifted by `shift`, which a comparison of spreads must ignore)."""
    rng = np.random.default_rng(1)
    hits = 0
    for i in range(trials):
        lo, hi = interval(draw(rng, n[0]), draw(rng, n[1]) + shift, i)
        hits += lo > 0 or hi < 0
    return hits / trials


NORMAL = lambda rng, n: rng.normal(600, 300, n)  # noqa: E731
# a run either stalls near 250 or learns near 1,100: the returns of a few seeds often look so
BIMODAL = lambda rng, n: np.where(rng.random(n) < 0.5, rng.normal(250, 30, n), rng.normal(1100, 200, n))  # noqa: E731


@pytest.mark.parametrize("draw", [NORMAL, BIMODAL], ids=["normal", "bimodal"])
def test_verdict_intervals_keep_their_level_with_three_runs_an_arm(draw):
    """With 3 runs an arm, 95% intervals must exclude 0 in about 5% of trials where the arms are one
    algorithm. The percentile bootstrap does in about 20% (the check fails it); Welch's and
    Brown-Forsythe's (spread, means shifted apart) do not."""
    boot = lambda x, y, i: stats.stratified_bootstrap_ci([x, y], lambda s: s[0].mean(-1) - s[1].mean(-1), 2000, i)  # noqa: E731
    assert null_verdicts(boot, draw, trials=1000) > 0.12
    assert null_verdicts(lambda x, y, i: stats.welch_ci(x, y), draw) < 0.065
    assert null_verdicts(lambda x, y, i: stats.welch_ci(x, y), draw, n=(3, 5)) < 0.075
    assert null_verdicts(lambda x, y, i: stats.spread_ci(x, y), draw, n=(3, 5), shift=500.0) < 0.065
    assert null_verdicts(lambda x, y, i: stats.t_ci(x - y), draw) < 0.065  # a paired change


def test_seed_band_range():
    df = pd.DataFrame({"seed": [0, 1, 2], "step": [1, 1, 1], "return_mean": [1.0, 5.0, 3.0]})
    band = figures.seed_band(df)
    assert band["lo"].item() == 1.0 and band["hi"].item() == 5.0


def test_fidelity_report_counts_complete_runs_and_names_a_clear_gap(tmp_path):
    from analysis import fidelity
    steps = [1000, 5000, 10000, 20000, 30000]
    for reading, algo, level in (("default", "sac", 1000.0), ("squashed", "sac", 1000.0),
                                 ("default", "mave-lin", 100.0)):
        for seed in range(3):
            write_run(tmp_path / "record" / reading, algo, "Hopper-v5", seed, steps,
                      [level + 10 * seed] * 5, profile="fidelity", policy_std=[0.7, 0.5, 0.4, 0.3, 0.3])
    write_run(tmp_path / "record" / "blend", "mave-lin", "Hopper-v5", 0, steps[:2], [5.0, 6.0], profile="fidelity",
              done=False)
    run = tmp_path / "record" / "default" / "fidelity" / "mave-lin" / "Hopper-v5" / "seed_0"
    (run / "model_terminals.csv").write_text("terminal_transitions,alive_at_buffer_action,alive_at_a_bar,"
                                             "live_transitions,terminal_at_buffer_action,terminal_at_a_bar,step\n40,0.25,0.5,900,0.01,0.1,25000\n")
    biased = tmp_path / "old"
    for algo, level in (("sac", 500.0), ("mave-lin", 480.0)):
        for seed in range(3):
            write_run(biased / "default", algo, "Hopper-v5", seed, steps, [level + seed] * 5, profile="fidelity")
    doc = tmp_path / "REPRODUCTION.md"
    doc.write_text("# head\n\n" + fidelity.BEGIN + "\nold\n" + fidelity.END + "\n\ntail\n")
    fidelity.write(tmp_path / "record", doc, tmp_path / "figs", "make fidelity", biased)
    text = doc.read_text()
    # the biased record: its own rows and pairs, labelled, never pooled with the new record's
    old_pair = [line for line in text.splitlines() if line.startswith("| Hopper-v5 | mave-lin [biased:default]")]
    assert len(old_pair) == 1 and "(biased gradient)" in old_pair[0] and "-20.0" in old_pair[0]
    arm_rows = [line for line in text.splitlines() if line.startswith("| Hopper-v5 | default | mave-lin |")]
    assert len(arm_rows) == 1 and "25.0% / 50.0%" in arm_rows[0] and "10.0%" in arm_rows[0]  # the falls the rule calls alive
    assert text.startswith("# head") and text.rstrip().endswith("tail") and "old" not in text
    pairs = [line for line in text.splitlines() if line.startswith("| Hopper-v5 | mave-lin [default]")]
    assert len(pairs) == 1 and "| lower |" in pairs[0] and "-900.0" in pairs[0]
    squashed = [line for line in text.splitlines() if line.startswith("| Hopper-v5 | sac [squashed]")]
    assert "interval covers 0" in squashed[0]
    assert "blend/mave-lin/Hopper-v5/seed_0 (last step 5000)" in text  # unfinished: named, not counted
    assert "0.700 [0.700, 0.700]" in text and (tmp_path / "figs" / "fidelity.png").exists()


def test_figures_from_a_validation_record_draw_each_task_without_torch(tmp_path):
    same = [900.0, 1000.0, 1100.0]
    validation_runs(tmp_path / "record", ("sac-ref", "sb3-sac"), same, same)
    validation_runs(tmp_path / "record", ("mave-lin", "sac"), same, same, env="HalfCheetah-v5")
    code = ("import sys, runpy; sys.argv = ['analysis', '--results', sys.argv[1], '--figures', sys.argv[2]]; "
            "import analysis.__main__ as m\n"
            "try:\n    runpy.run_module('analysis', run_name='__main__')\n"
            "except SystemExit as e:\n    sys.exit(1 if e.code else 0)\n"
            "sys.exit(3 if 'torch' in sys.modules else 0)")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path / "record"), str(tmp_path / "figs")],
                         cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    drawn = sorted(p.name for p in (tmp_path / "figs" / "validate").glob("*.png"))
    assert drawn == ["validate-HalfCheetah-v5.png", "validate-Hopper-v5.png"]


def test_validation_keeps_the_hand_written_text_around_its_section(tmp_path):
    from analysis.validation import BEGIN, END, write
    validation_runs(tmp_path, ("sac-ref", "sb3-sac"), [900.0, 1000.0, 1100.0], [900.0, 1000.0, 1100.0])
    doc = tmp_path / "VALIDATION.md"
    doc.write_text(f"# V\n\nintro\n\n{BEGIN}\nold table\n{END}\n\n## What the verdicts mean\nkept\n")
    write(tmp_path, doc, "make validate")
    text = doc.read_text()
    assert "old table" not in text and "intro" in text and "## What the verdicts mean\nkept" in text
    assert text.count(BEGIN) == 1 and "not shown different" in text


def test_panel_layout_flags_unfinished_runs_and_draws_no_band_from_one_seed():
    import matplotlib.pyplot as plt
    df = pd.DataFrame({"algo": "sac", "env": "Hopper-v5", "seed": [0, 0, 0, 1, 1],
                       "step": [0, 500_000, 1_000_000, 0, 500_000], "return_mean": [0.0, 5.0, 9.0, 1.0, 6.0],
                       "status": ["complete"] * 3 + ["unfinished"] * 2, "t1": np.nan})
    fig, ax = plt.subplots()
    handles = figures.draw_panel(ax, df, "Hopper-v5", ["sac"])
    assert [(name, counts) for _, name, counts, _ in handles] == [("SAC", "2, 1 unfinished")]
    figures.shared_legend(fig, handles)
    assert [text.get_text() for text in fig.legends[0].get_texts()] == ["SAC (n=2, 1 unfinished)"]
    markers = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(markers) == 1 and list(markers[0].get_xdata()) == [500_000]  # where the unfinished run got to
    band = ax.collections[0].get_paths()[0].vertices
    assert band[:, 0].max() <= 500_000  # the last step has one seed: no band there
    assert [figures.step_label(x) for x in (0, 500, 20_000, 500_000, 1_000_000)] == ["0", "500", "20k", "0.5M", "1M"]
    plt.close(fig)


def test_the_shared_legend_gives_each_tasks_n_where_they_differ():
    """An arm with 1 run on one task and 5 on another is not labelled by its first panel's n alone."""
    import matplotlib.pyplot as plt
    rows = [("sac", "HalfCheetah-v5", 0), ("td3", "HalfCheetah-v5", 0), ("td3", "HalfCheetah-v5", 1)]
    rows += [("sac", "Hopper-v5", s) for s in range(5)] + [("td3", "Hopper-v5", s) for s in range(2)]
    df = pd.DataFrame([{"algo": a, "env": e, "seed": s, "step": step, "return_mean": float(step + s),
                        "status": "complete", "t1": np.nan} for a, e, s in rows for step in (0, 1000)])
    fig, axes = plt.subplots(1, 2)
    handles = [h for ax, env in zip(axes, ["HalfCheetah-v5", "Hopper-v5"])
               for h in figures.draw_panel(ax, df, env, ["sac", "td3"])]
    figures.shared_legend(fig, handles)
    labels = [text.get_text() for text in fig.legends[0].get_texts()]
    assert labels == ["SAC (HalfCheetah n=1, Hopper n=5)", "TD3 (n=2)"]
    plt.close(fig)


def test_the_shared_legend_is_no_wider_than_its_figure():
    """Long labels in a narrow figure wrap into more rows rather than run past the panels."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.8, 4.8))
    names = [f"MAVE, k=t/T1, variant {i} (HalfCheetah n=1, Hopper n=5)" for i in range(6)]
    handles = [(ax.plot([0, 1], [i, i])[0], name, "1", "Hopper-v5") for i, name in enumerate(names)]
    bottom = figures.shared_legend(fig, handles, ncol=4)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.canvas.draw()
    legend = fig.legends[0].get_window_extent()
    assert legend.width <= fig.bbox.width and fig.legends[0]._ncols < 4
    # the figure grew to hold it: the panel keeps its height and does not overlap the legend
    assert fig.get_figheight() > 4.8 and ax.get_window_extent().y0 >= legend.y1
    assert ax.get_window_extent().height > 0.6 * 4.8 * fig.dpi
    plt.close(fig)


def test_panels_only_for_tasks_with_runs_except_in_the_paper_profile():
    df = pd.DataFrame({"algo": ["sac", "td3"], "env": ["Hopper-v5", "Ant-v5"]})
    assert figures.panel_tasks(df, ["sac"]) == ["Hopper-v5"]
    assert figures.panel_tasks(df, ["sac", "td3"]) == ["Ant-v5", "Hopper-v5"]
    assert figures.panel_tasks(df, ["sac"], "paper") == figures.TASKS


def test_a_large_grid_is_read_in_parallel_to_the_same_frame(tmp_path, monkeypatch):
    """Past PARALLEL_FROM files load_runs parses on every core; the frame, and the warning for a
    broken file, must be what one process gives."""
    from analysis import load
    from bench.loading import write_paper_grid
    runs = write_paper_grid(tmp_path, seeds=2, evaluations=20)
    assert runs >= load.PARALLEL_FROM
    broken = tmp_path / "paper" / "sac" / "Hopper-v5" / "seed_1" / "eval.csv"
    broken.write_text(broken.read_text().replace(",online,", ",online,x", 1))
    frames = {}
    for name, threshold in (("parallel", load.PARALLEL_FROM), ("serial", 10 ** 9)):
        monkeypatch.setattr(load, "PARALLEL_FROM", threshold)
        with pytest.warns(SkippedFile, match="seed_1"):
            frames[name] = load_runs(tmp_path, "paper")
    assert len(frames["serial"]) == (runs - 1) * 20
    pd.testing.assert_frame_equal(frames["parallel"], frames["serial"])


def test_versions_words_counts_each_version_a_record_mixes(tmp_path):
    """A record trained over several sessions may hold runs of two simulator versions: every header
    that names versions says how many runs recorded each, not the first run's alone."""
    from analysis.load import version_counts, versions_words
    for i, mujoco in enumerate(["4.0.1", "4.1.0", "4.1.0"]):
        run = tmp_path / "p" / "sac" / "Hopper-v5" / f"seed_{i}"
        run.mkdir(parents=True)
        (run / "config.json").write_text(json.dumps({"versions": {"mujoco": mujoco, "torch": "2.13.0"}}))
    (tmp_path / "p" / "broken").mkdir()
    (tmp_path / "p" / "broken" / "config.json").write_text("{not json")
    assert version_counts(tmp_path) == {"mujoco": {"4.0.1": 1, "4.1.0": 2}, "torch": {"2.13.0": 3}}
    assert versions_words(tmp_path) == "mujoco 4.0.1 (1 runs) and 4.1.0 (2 runs), torch 2.13.0"
    assert versions_words(tmp_path / "none") == "not recorded"
    # a key the later runs record (the CPU) and the earlier ones did not is counted, not dropped
    (tmp_path / "p" / "sac" / "Hopper-v5" / "seed_2" / "config.json").write_text(
        json.dumps({"versions": {"mujoco": "4.1.0", "torch": "2.13.0", "cpu": "AMD EPYC (AVX2)"}}))
    assert version_counts(tmp_path)["cpu"] == {"not recorded": 2, "AMD EPYC (AVX2)": 1}
    assert versions_words(tmp_path).startswith("cpu AMD EPYC (AVX2) (1 runs) and not recorded (2 runs), ")


def test_welch_p_and_holm_match_scipy_and_the_step_down_rule():
    from scipy.stats import ttest_ind
    x, y = np.array([1.0, 2.0, 3.0, 2.5]), np.array([4.0, 6.0, 8.0, 7.0])
    assert stats.welch_p(x, y) == pytest.approx(ttest_ind(x, y, equal_var=False).pvalue, rel=1e-9)
    assert np.isnan(stats.welch_p(np.full(3, 1.0), np.full(3, 2.0)))
    # p sorted 0.01, 0.02, 0.03, nan: 4 x 0.01, then max(0.04, 3 x 0.02), then max(0.06, 2 x 0.03)
    assert stats.holm([0.03, 0.01, float("nan"), 0.02]) == pytest.approx([0.06, 0.04, float("nan"), 0.06], nan_ok=True)
    assert stats.holm([0.5, 0.001]) == pytest.approx([0.5, 0.002])


def test_welch_df_of_equal_arms_is_2n_minus_2_at_equal_variances():
    assert stats.welch_df_equal_arms(4.0, 4.0, 3) == pytest.approx(4.0)
    assert stats.welch_df_equal_arms(1.0, 9.0, 5) == pytest.approx(4 * 100 / 82)


def test_validation_figure_draws_a_published_curve_beside_a_run_that_is_still_going(tmp_path):
    """make validate-100k's figure: the pairs' panels, and mbpo-ref's own panel with the published
    means and band, drawn from a run that has not finished (it is reported as far as it got)."""
    from analysis import validation
    from analysis.load import load_runs
    steps = list(range(5000, 60000, 5000))
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 0, steps, [s / 30 for s in steps], profile="validate-100k", done=False)
    for arm in ("sac-ref", "sb3-sac"):
        write_run(tmp_path, arm, "Hopper-v5", 0, steps, [s / 50 for s in steps], profile="validate-100k")
    grid = validation.GRID.parent / "validate-100k.yaml"
    pairs, thresholds = validation.read_grid(grid)
    published = yaml.safe_load(grid.read_text())["published"]
    drawn = validation.pair_figures(load_runs(tmp_path, "validate-100k"), tmp_path / "figs", pairs, thresholds,
                                    "validate-100k", published)
    assert [p.name for p in drawn] == ["validate-100k-Hopper-v5.png", "validate-100k-Hopper-v5.pdf"]
    assert drawn[0].stat().st_size > 10_000


def test_validation_100k_writes_the_readme_bullet_from_its_tables_and_keeps_the_rest(tmp_path):
    """The README's validation bullet says each pair's verdict and where the mbpo-ref run is against
    the published curve (its own numbers, as the page's table has them); text around it stays."""
    from analysis import validation
    steps = list(range(1000, 101000, 1000))
    for seed, (ours, ref) in enumerate([(1000.0, 1010.0), (1100.0, 1090.0), (900.0, 905.0),
                                        (1050.0, 1040.0), (950.0, 960.0)]):
        write_run(tmp_path, "sac-ref", "Hopper-v5", seed, steps, [ours] * len(steps), profile="validate-100k")
        write_run(tmp_path, "sb3-sac", "Hopper-v5", seed, steps, [ref] * len(steps), profile="validate-100k")
    part = steps[:60]
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 0, part, [1000.0] * len(part), profile="validate-100k", done=False)
    readme = tmp_path / "README.md"
    readme.write_text(f"# R\n\nabove\n{validation.README_BEGIN}\nold\n{validation.README_END}\nbelow\n")
    doc = tmp_path / "VALIDATION.md"
    grid = validation.GRID.parent / "validate-100k.yaml"
    text = validation.write(tmp_path, doc, "make validate-100k", None, "validate-100k", grid, readme)
    bullet = readme.read_text()
    assert bullet.startswith("# R\n\nabove\n") and bullet.endswith("\nbelow\n") and "old" not in bullet
    row = next(line for line in text.splitlines() if line.startswith("| Hopper-v5 | sac-ref | sb3-sac |"))
    assert row.split("|")[-2].strip() == "equivalent (within +-200)"
    assert "`sac-ref` against `sb3-sac` on Hopper-v5 (5 / 5 runs): equivalent (within +-200)" in bullet
    assert ("`mbpo-ref` Hopper-v5 seed 0: 50k below (1,000 against 1800 [1200, 2300]) (at 60,000 steps so far)"
            in bullet)


def test_validation_100k_judges_no_pair_whose_runs_recorded_other_settings(tmp_path):
    """A pair is one algorithm twice: where its runs' config.json differ in a setting (a warm-up),
    the row names it and gives no verdict; the code that trains a run, its seed and compile mode may differ."""
    import json

    from analysis import validation
    steps = list(range(1000, 101000, 1000))
    for seed in range(5):
        for arm, agent, warmup, final in (("td3-ref", "td3", 25000, 1000.0), ("sb3-td3", "sb3-td3", 5000, 1000.0),
                                          ("sac-ref", "sac", 10000, 900.0), ("sb3-sac", "sb3-sac", 10000, 905.0)):
            path = write_run(tmp_path, arm, "Hopper-v5", seed, steps, [final + seed] * len(steps),
                             profile="validate-100k")
            config = {"algo": arm, "agent": agent, "seed": seed, "compile": "max-autotune" if agent == "sac" else "off",
                      "warmup_steps": warmup, "gamma": 0.99}
            (path.parent / "config.json").write_text(json.dumps({"config": config}))
    grid = validation.GRID.parent / "validate-100k.yaml"
    text = validation.write(tmp_path, tmp_path / "VALIDATION.md", "make validate-100k", None, "validate-100k", grid,
                            tmp_path / "README.md")
    row = lambda ours: next(line.split("|") for line in text.splitlines()  # noqa: E731
                            if line.startswith(f"| Hopper-v5 | {ours} |"))
    assert row("td3-ref")[-3].strip() == "warmup_steps 25000 / 5000"
    assert row("td3-ref")[-2].strip() == "not one algorithm (see differs_in)"
    assert row("sac-ref")[-3].strip() == "" and row("sac-ref")[-2].strip().startswith("equivalent")
    assert validation.settings_differ([{"a": 1, "new": 2}], [{"a": 1}]) == ""  # a key one side lacks: not compared


def test_update_marked_rewrites_only_a_page_that_has_its_markers(tmp_path):
    from analysis.pages import update_marked
    bare = tmp_path / "README.md"
    bare.write_text("# R\n\nno markers\n")
    assert not update_marked(bare, "<!-- a -->", "<!-- b -->", "<!-- a -->\nnew\n<!-- b -->")
    assert bare.read_text() == "# R\n\nno markers\n"
    assert not update_marked(tmp_path / "absent.md", "<!-- a -->", "<!-- b -->", "x") and not (tmp_path / "absent.md").exists()
    assert not update_marked(None, "<!-- a -->", "<!-- b -->", "x")
    bare.write_text("top\n<!-- a -->\nold\n<!-- b -->\nbottom\n")
    assert update_marked(bare, "<!-- a -->", "<!-- b -->", "<!-- a -->\nnew\n<!-- b -->")
    assert bare.read_text() == "top\n<!-- a -->\nnew\n<!-- b -->\nbottom\n"


def test_model_internals_per_window_from_a_runs_fits_and_evaluations(tmp_path):
    """docs/VALIDATION.md's look inside mbpo-ref: each 10k window's fits (holdout MSE, rollout
    lengths, the share of rollouts the termination rule let run, the buffer) beside the same steps'
    evaluations, hand-computed; the columns are the writer's, and a wrong header is named."""
    from analysis import model_fits
    from baselines.mbpo import MBPO
    assert model_fits.COLUMNS == MBPO.FIT_COLUMNS
    steps = list(range(1000, 21000, 1000))
    write_run(tmp_path, "mbpo-ref", "Hopper-v5", 0, steps, [float(s) / 10 for s in steps],
              profile="validate-100k", done=False)
    run = tmp_path / "validate-100k" / "mbpo-ref" / "Hopper-v5" / "seed_0"
    # the last row, past the last evaluation (20k), is a discarded go's: left out
    fits = pd.DataFrame({"step": [5250, 10000, 15000, 20000, 20250], "epoch": [0, 5, 10, 15, 15],
                         "real_rows": [5251, 10001, 15001, 20001, 20251], "holdout_rows": [1050, 2000, 3000, 4000, 4050],
                         "epochs": [10] * 5, "updates": [100] * 5,
                         "elite_holdout_mse": [0.03, 0.01, 0.004, 0.002, 9.0], "rollout_length": [1, 1, 1, 2, 7],
                         "rollouts": [1000] * 5, "model_steps": [1000, 1000, 1000, 1900, 7000],
                         "alive_at_end": [1000, 900, 800, 900, 0], "model_buffer": [1000, 2000, 3000, 5000, 7000],
                         "model_buffer_capacity": [9000] * 5})
    fits.to_csv(run / "model_fits.csv", index=False)
    got = model_fits.internals_table(model_fits.read_fits(tmp_path, "validate-100k"),
                                     load_runs(tmp_path, "validate-100k"))
    assert got["steps"].tolist() == ["0k-10k", "10k-20k"]
    assert got["fits"].tolist() == [2, 2]
    assert got["elite holdout MSE"].tolist() == ["0.0200", "0.0030"]
    assert got["rollout length"].tolist() == ["1", "1-2"]
    assert got["rollouts run to the end"].tolist() == ["95.0%", "85.0%"]
    assert got["imagined steps a fit"].tolist() == ["1,000", "1,450"]
    assert got["model buffer"].tolist() == ["2,000", "5,000"]
    # evaluations at steps 1k-10k (return step / 10: mean 550) and 11k-20k (mean 1,550)
    assert got["return"].tolist() == ["550", "1,550"]
    fits.rename(columns={"alive_at_end": "alive"}).to_csv(run / "model_fits.csv", index=False)
    with pytest.raises(ValueError, match="model_fits.csv's"):
        model_fits.read_fits(tmp_path, "validate-100k")


def test_copy_record_takes_record_files_and_keeps_a_further_unfinished_copy(tmp_path, capsys):
    """copy_record copies a run's record files and never its checkpoint; done_only leaves unfinished
    runs out; an unfinished run that got less far than the record's copy (restarted from step 0)
    leaves that copy alone with a warning, one that got further replaces it; the record as its own
    source is a no-op."""
    from analysis.load import copy_record
    results, record = tmp_path / "results", tmp_path / "record"
    done = write_run(results, "sac", "Hopper-v5", 0, [1000, 2000], [1.0, 2.0], profile="p").parent
    (done / "checkpoint").mkdir()
    (done / "checkpoint" / "state.pt").write_bytes(b"x")
    write_run(results, "sac", "Hopper-v5", 1, [1000], [5.0], profile="p", done=False)
    assert copy_record(results, record, "p", done_only=True) == 1
    copied = record / "p" / "sac" / "Hopper-v5"
    assert sorted(p.name for p in (copied / "seed_0").iterdir()) == ["DONE", "eval.csv"]
    assert not (copied / "seed_1").exists()

    write_run(record, "sac", "Hopper-v5", 1, [1000, 2000, 3000], [5.0, 6.0, 7.0], profile="p", done=False)
    before = (copied / "seed_1" / "eval.csv").read_text()
    assert copy_record(results, record, "p") == 1  # seed 0 copied again; seed 1 kept
    assert (copied / "seed_1" / "eval.csv").read_text() == before
    assert "kept" in capsys.readouterr().err
    write_run(results, "sac", "Hopper-v5", 1, [1000, 2000, 3000, 4000], [5.0, 6.0, 7.0, 8.0], profile="p", done=False)
    assert copy_record(results, record, "p") == 2
    assert (copied / "seed_1" / "eval.csv").read_text() == (results / "p" / "sac" / "Hopper-v5" / "seed_1" / "eval.csv").read_text()
    assert copy_record(record, record, "p") == 2 and (copied / "seed_0" / "DONE").exists()


def test_validation_with_a_record_draws_the_page_from_the_record(tmp_path):
    """With --record, the runs are copied first and the page drawn from the record (what is
    committed): a run restarted from step 0 (its checkpoint lost) does not replace the further copy."""
    from analysis.validation import main
    results, record = tmp_path / "results", tmp_path / "record"
    validation_runs(results, ("sac-ref", "sb3-sac"), [900.0, 1000.0, 1100.0], [500.0, 600.0, 700.0])
    write_run(record, "sb3-sac", "Hopper-v5", 3, [10000, 20000, 30000], [1.0, 2.0, 3.0], profile="validate",
              done=False)
    write_run(results, "sb3-sac", "Hopper-v5", 3, [10000], [1.0], profile="validate", done=False)
    write_run(record, "sb3-sac", "Hopper-v5", 4, [10000, 20000, 30000], [1.0, 2.0, 3.0], profile="validate")
    out = tmp_path / "VALIDATION.md"
    main(["--results", str(results), "--record", str(record), "--out", str(out), "--figures", str(tmp_path / "f")])
    assert (record / "validate" / "sac-ref" / "Hopper-v5" / "seed_0" / "DONE").exists()
    assert "Runs found: 7 complete, 1 unfinished." in out.read_text()  # the record's own seed 4 counted
    assert "30000" in (record / "validate" / "sb3-sac" / "Hopper-v5" / "seed_3" / "eval.csv").read_text()


def test_figures_2_and_4_have_the_papers_five_panels_and_name_what_they_have_not_run(tmp_path):
    """Every figure 2 and 4 shows (a) Ant ... (e) Humanoid whatever ran; a panel names its curves
    without a run, with one run's core-hours where `mave plan --costs` priced them."""
    from analysis.load import read_costs
    df = pd.DataFrame([{"algo": a, "env": "Hopper-v5", "seed": s, "step": step, "return_mean": float(step),
                        "status": "complete", "t1": np.nan, "phase": "online"}
                       for a in ("sac", "mave-lin") for s in (0, 1) for step in (0, 1000)])
    assert figures.panel_tasks(df, ["sac"], five=True) == figures.TASKS
    assert [figures.panel_letter(t, figures.TASKS + ["Pendulum-v1"]) for t in ("Ant-v5", "Hopper-v5", "Pendulum-v1")] \
        == ["a", "c", "f"]
    (tmp_path / "evidence").mkdir()
    (tmp_path / "evidence" / "plan_costs.csv").write_text("algo,env,core_hours_a_run\nmbpo,Hopper-v5,6.5\ntd3,Hopper-v5,\n")
    costs = read_costs(tmp_path, "evidence")
    assert costs == {("mbpo", "Hopper-v5"): 6.5}
    words = figures.not_run_words(["td3", "mbpo"], "Hopper-v5", costs)
    assert words.replace("\n", " ") == "not run (core-hours a run by make plan): td3, mbpo 6.5"
    assert figures.not_run_words(["td3"], "Ant-v5", costs) == "not run: td3"
    # a price of a hundred core-hours or more reads whole, not as 1.3e+02
    assert figures.not_run_words(["mbpo"], "Ant-v5", {("mbpo", "Ant-v5"): 125.3}).endswith("mbpo 125")
    import matplotlib.pyplot as plt
    paths = figures.figure2(df, tmp_path / "fig", "evidence", costs=costs)
    assert paths[0].exists()
    fig, ax = plt.subplots()
    figures.draw_panel(ax, df, "Hopper-v5", ["sac", "mbpo"], costs=costs, name_missing=True)
    note = next(t for t in ax.texts if "mbpo 6.5" in t.get_text())
    fig.canvas.draw()  # the note sits under the axes, where it hides no curve
    assert note.get_window_extent().y1 < ax.get_window_extent().y0
    figures.draw_panel(ax, df, "Hopper-v5", ["sac"], name_missing=True)
    plt.close(fig)


def test_a_figures_title_counts_its_seeds():
    """The band's words give the seeds a curve has, the range where arms differ, in the right number."""
    one = pd.DataFrame({"algo": ["sac", "mave-lin"], "env": ["HalfCheetah-v5"] * 2, "seed": [0, 0]})
    assert figures.band_words(one, 1).startswith("mean ± 1 sd over n = 1 seed (no band")
    more = pd.DataFrame({"algo": ["sac", "sac", "mave-lin", "mave-lin", "mave-lin"], "env": ["Hopper-v5"] * 5,
                         "seed": [0, 1, 0, 1, 2]})
    assert figures.band_words(more, 5) == ("mean ± 1 sd over n = 2-3 seeds (no band where fewer than 2 reached "
                                           "a step); moving average over 5 evaluations per seed")


def test_a_blank_interval_counts_its_runs_in_words():
    assert stats.too_few(1, 4) == "blank: 1 run (< 5)" and stats.too_few(3, 7) == "blank: 3 runs (< 5)"
    assert stats.too_few(5, 9) == ""

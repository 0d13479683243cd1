"""Operating a long sweep: progress from heartbeats, status, cost before launch, a Slurm cluster."""
import ast
import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mave import runlog
from sweeps import cost
from synthetic import write_run
from sweeps.progress import Progress, StepBar
from sweeps.runner import plan
from sweeps.status import scan, table, with_missing

ROOT = Path(__file__).resolve().parents[1]


def folder(root, algo="sac", env="Hopper-v5", seed=0, profile="smoke"):
    f = Path(root) / profile / algo / env / f"seed_{seed}"
    f.mkdir(parents=True, exist_ok=True)
    return f


def test_progress_follows_the_heartbeats_of_fake_runs(tmp_path):
    a, b, c = folder(tmp_path, seed=0), folder(tmp_path, seed=1), folder(tmp_path, seed=2)
    progress = Progress({a: 1000, b: 1000, c: 2000}, started=time.time() - 1)
    assert progress.snapshot().steps == 0 and progress.snapshot().total == 4000
    runlog.write_heartbeat(a, 400, 1000, "online", 50.0, 8.0)
    runlog.write_heartbeat(b, 1000, 1000, "online", 50.0, 20.0)
    runlog.mark_done(b, {"steps": 1000})
    snap = progress.snapshot()
    assert (snap.steps, snap.done, snap.running) == (1400, 1, 1)
    bar = StepBar(progress)
    bar.refresh()
    assert bar.bar.n == 1400 and bar.bar.total == 4000 and "1 done, 1 running" in bar.bar.postfix
    runlog.write_heartbeat(c, 600, 2000, "online", 50.0, 12.0)
    bar.refresh()
    assert bar.bar.n == 2000
    bar.bar.close()


def test_status_prints_each_state(tmp_path):
    done = folder(tmp_path, seed=0)
    runlog.write_heartbeat(done, 600, 600, "online", 100.0, 7200.0)
    runlog.mark_done(done, {"steps": 600, "wall_time_s": 7200.0})
    partial = folder(tmp_path, seed=1)
    runlog.write_heartbeat(partial, 400, 600, "online", 0.1, 3600.0)
    failed = folder(tmp_path, seed=2)
    runlog.write_heartbeat(failed, 200, 600, "online", 100.0, 0.0)
    runlog.atomic_write(failed / "error.txt", "Traceback ...\n  File x\nDivergedError: non-finite critic_loss\n")
    runs = scan(tmp_path, "smoke")
    assert [r.state for r in runs] == ["complete", "partial", "failed"]
    runs = with_missing(runs, [("sac", "Hopper-v5", s, 600) for s in range(4)])
    text = table(runs)
    row = next(line for line in text.splitlines() if line.startswith("sac"))
    assert row.split()[2:6] == ["1", "1", "1", "1"]
    assert "seed 1 at 400/600 (0.1 steps/s)" in row and "seed 2 failed: DivergedError: non-finite critic_loss" in row
    # spent: 2 h + 1 h; left: the partial run's 200 steps at 0.1 steps/s, the failed one's 400 at
    # 100, and the missing one at the complete run's 2 h (not at a rate: none is given here)
    total = text.splitlines()[-1]
    assert "4 runs, 3.00 core-hours spent, 2.56 core-hours left (1 missing runs at their arm's" in total
    assert "not counting" not in total
    # a partial run with evaluations gives its last one, for the note at a stop
    write_run(tmp_path, "sac", "Walker2d-v5", 0, [100, 200, 300], [10.0, 20.0, 1234.4], done=False)
    runlog.write_heartbeat(folder(tmp_path, env="Walker2d-v5"), 350, 600, "online", 41.6, 10.0)
    walker = next(line for line in table(scan(tmp_path, "smoke")).splitlines() if "Walker2d-v5" in line)
    assert "seed 0 at 350/600 (last return 1,234 at 300, 41.6 steps/s)" in walker
    # without a complete run of its arm a missing run has nothing to go by
    text = table([r for r in runs if r.state != "complete"])
    assert "0.56 core-hours left" in text.splitlines()[-1] and "not counting 1" in text.splitlines()[-1]


def test_status_total_says_how_each_missing_run_was_priced():
    from sweeps.spec import build_config
    from sweeps.status import RunState
    runs = [RunState("sac", "Hopper-v5", s, "missing", None, 600) for s in range(2)]
    configs = {("sac", "Hopper-v5", s): build_config("sac", "Hopper-v5", s, "paper") for s in range(2)}
    learning = configs[("sac", "Hopper-v5", 0)].total_steps - configs[("sac", "Hopper-v5", 0)].warmup_steps
    total = table(runs, {("sac", "Hopper-v5"): learning / 1800.0}, configs).splitlines()[-1]
    # two runs at half an hour each by the bench's rate, and none by a complete run
    assert total.endswith("1.00 core-hours left (2 at the bench's rates)")


def test_status_columns_line_up_past_a_long_algorithm_name():
    from sweeps.status import RunState
    runs = [RunState("sac", "Hopper-v5", 0, "missing", None, 600),
            RunState("mave-lin-abar-noise-long", "Hopper-v5", 0, "missing", None, 600)]
    head, *rows = table(runs).splitlines()[:3]
    assert [row.index("Hopper-v5") for row in rows] == [head.index("task")] * 2
    assert [len(row.rstrip()) for row in rows] == [head.index("missing") + len("missing")] * 2


def test_status_cli_lists_runs_and_refuses_an_empty_profile(tmp_path):
    runlog.mark_done(folder(tmp_path, seed=0), {"steps": 600})
    ok = subprocess.run([sys.executable, "-m", "sweeps.cli", "status", "--profile", "smoke",
                         "--results", str(tmp_path)], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert ok.returncode == 0 and "sac" in ok.stdout and "total: 1 runs" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "sweeps.cli", "status", "--profile", "demo",
                          "--results", str(tmp_path)], capture_output=True, text=True, cwd=ROOT, timeout=60)
    lines = [x for x in bad.stderr.splitlines() if x.strip()]
    assert bad.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: no runs of profile 'demo'")


def test_status_with_a_selection_shows_and_totals_its_runs_alone(tmp_path):
    runlog.mark_done(folder(tmp_path, "sac", seed=0), {"steps": 600})
    runlog.mark_done(folder(tmp_path, "td3", seed=0), {"steps": 600})
    base = [sys.executable, "-m", "sweeps.cli", "status", "--profile", "smoke", "--results", str(tmp_path),
            "--grid", "figure2"]
    picked = subprocess.run(base + ["--algos", "sac", "--tasks", "Hopper-v5", "--seeds", "0"],
                            capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert picked.returncode == 0, picked.stderr
    assert "td3" not in picked.stdout and "total: 1 runs" in picked.stdout
    whole = subprocess.run(base + ["--seeds", "0", "--tasks", "Hopper-v5"], capture_output=True, text=True,
                           cwd=ROOT, timeout=60)
    assert "td3" in whole.stdout and "sac" in whole.stdout


def test_plan_is_steps_over_the_recorded_rate_and_refuses_without_a_record(tmp_path):
    record = tmp_path / "bench.json"
    record.write_text(json.dumps({"pairs": [[{"algo": "sac", "env": "Hopper-v5", "sps": 50.0},
                                             {"algo": "sb3-sac", "env": "Hopper-v5", "sps": 40.0}]]}))
    rates = cost.recorded_rates(record)
    p = plan("figure2", "paper", "0-1", "Hopper-v5,Walker2d-v5", "sac,brac", [], tmp_path)
    rows = {r["algo"]: r for r in cost.plan_rows(list(p.configs.values()), rates)}
    cfg = p.configs[p.jobs[0]]
    per_run = (cfg.total_steps - cfg.warmup_steps) / 50.0 / 3600
    assert rows["sac"]["core_hours"] == pytest.approx(2 * per_run)  # the two Hopper seeds
    assert len(rows["sac"]["unknown"]) == 2 and "no bench record for sac on Walker2d-v5" in rows["sac"]["unknown"]
    assert rows["brac"]["core_hours"] == 0 and len(rows["brac"]["unknown"]) == 4
    text = cost.plan_text(list(p.configs.values()), 4, rates)
    assert f"{2 * per_run:.1f}" in text and "6 runs have none" in text
    demo = plan("figure2", "demo", "0", "Hopper-v5", "sac", [], tmp_path)
    assert "changes hidden" in cost.rate_for(demo.configs[demo.jobs[0]], rates)[1]  # not Table 1's nets
    # a variant without its own record takes its agent's, as bench ran it (the paper profile, compiled)
    variant = plan("figure2", "paper", "0", "Hopper-v5", "sac", [], tmp_path)
    sac = variant.configs[variant.jobs[0]]
    assert sac.compile == "default"
    assert cost.rate_for(dataclasses.replace(sac, algo="sac-variant"), rates) == (50.0, "")
    # mbpo's record (Table 1's settings, fits capped) prices mbpo; mbpo-ref's fits have no cap and grow
    # with its buffer, so the bench's first steps price no mbpo-ref run, its own record or not
    record.write_text(json.dumps({"pairs": [[{"algo": "mbpo-ref", "env": "Hopper-v5", "sps": 5.0},
                                             {"algo": "mbpo", "env": "Walker2d-v5", "sps": 30.0}]]}))
    rates = cost.recorded_rates(record)
    ref = plan("figure2-ref", "paper", "0", "Hopper-v5,Walker2d-v5", "mbpo-ref", [], tmp_path)
    for cfg in (ref.configs[j] for j in ref.jobs):
        sps, why = cost.rate_for(cfg, rates)
        assert sps is None and "no cap on their updates" in why
    mbpo = plan("figure2", "paper", "0", "Walker2d-v5", "mbpo", [], tmp_path)
    assert cost.rate_for(mbpo.configs[mbpo.jobs[0]], rates) == (30.0, "")
    res = subprocess.run([sys.executable, "-m", "sweeps.cli", "plan", "--profile", "paper", "--results",
                          str(tmp_path)], capture_output=True, text=True, cwd=ROOT, timeout=60,
                         env={**__import__("os").environ, "MAVE_BENCH_RECORD": str(tmp_path / "none.json")})
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "no bench record" in lines[0]


def test_a_sweeps_start_line_gives_no_total_where_no_run_has_a_rate(tmp_path, monkeypatch):
    record = tmp_path / "bench.json"
    record.write_text(json.dumps({"pairs": [[{"algo": "sac", "env": "Hopper-v5", "sps": 50.0},
                                             {"algo": "sb3-sac", "env": "Hopper-v5", "sps": 40.0}]]}))
    monkeypatch.setattr(cost, "BENCH", record)
    p = plan("figure2", "paper", "0", "Hopper-v5,Walker2d-v5", "sac", [], tmp_path)
    by_env = {c.env: [c] for c in p.configs.values()}
    assert "core-hours from make bench" in cost.summary_line(by_env["Hopper-v5"], 2)
    line = cost.summary_line(by_env["Walker2d-v5"], 2)  # a 0.0-hour total would read as free
    assert "core-hours" not in line and "none of the 1 runs has a bench record" in line


def test_slurm_job_script_asks_for_the_resources():
    pytest.importorskip("dask_jobqueue")
    from sweeps.cluster import slurm_cluster
    cluster = slurm_cluster(cores=8, memory="32GB", walltime="12:00:00", jobs=2, queue="cpu", start=False)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH --cpus-per-task=8" in script and "#SBATCH -t 12:00:00" in script
    assert "#SBATCH -p cpu" in script and "export OMP_NUM_THREADS=1" in script
    assert "--nworkers 8" in script and "--nthreads 1" in script


def imports_of(path):
    tree = ast.parse(Path(path).read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            names.add(("." * node.level) + (node.module or ""))
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def test_no_import_circle_between_cli_and_runner():
    assert not {".cli", "sweeps.cli"} & imports_of(ROOT / "sweeps" / "runner.py")
    assert not {".cli", "sweeps.cli", ".runner", "sweeps.runner"} & imports_of(ROOT / "sweeps" / "run.py")


def module_graph() -> dict[str, set[str]]:
    """Each project module -> the project modules it imports (anywhere in the file, lazily too)."""
    packages = ("mave", "baselines", "sweeps", "analysis", "bench")
    graph = {}
    for pkg in packages:
        for path in sorted((ROOT / pkg).glob("*.py")):
            name = f"{pkg}.{path.stem}"
            deps = set()
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom):
                    base = pkg if node.level else ""
                    module = ".".join(x for x in (base, node.module or "") if x)
                    targets = [module] + [f"{module}.{a.name}" for a in node.names]
                elif isinstance(node, ast.Import):
                    targets = [a.name for a in node.names]
                else:
                    continue
                deps.update(t for t in targets if t.split(".")[0] in packages and (ROOT / f"{t.replace('.', '/')}.py").exists())
            graph[name] = deps - {name}
    return graph


def test_no_import_circles():
    """No module imports one that imports it back, directly or through others."""
    graph = module_graph()
    assert graph["analysis.report"] and graph["mave.agent"]
    cycles = []

    def visit(node, path):
        for dep in graph.get(node, ()):
            if dep in path:
                cycles.append(path[path.index(dep):] + [dep])
            elif len(path) < 12:
                visit(dep, path + [dep])
    for start in graph:
        visit(start, [start])
    assert not cycles, sorted({" -> ".join(c) for c in cycles})[:5]


def test_plan_names_the_longest_run_its_memory_and_whether_it_fits_a_slurm_job(tmp_path):
    from mave.errors import ConfigError
    from sweeps.cluster import walltime_hours

    rates = {("sac", "Hopper-v5"): 50.0, ("sac", "Humanoid-v5"): 10.0}
    p = plan("figure2", "paper", "0-3", "Hopper-v5,Humanoid-v5", "sac", [], tmp_path)
    configs = list(p.configs.values())
    humanoid = next(c for c in configs if c.env == "Humanoid-v5")
    one = (humanoid.total_steps - humanoid.warmup_steps) / 10.0 / 3600  # one Humanoid run's core-hours
    text = cost.plan_text(configs, 16, rates)
    # 8 runs on 16 cores: the wall time is the longest run, not the total over the cores
    assert f"{one:.1f} h of wall time on 16 cores" in text
    assert f"longest run: {one:.1f} core-hours (sac on Humanoid-v5)" in text
    # Humanoid-v5: 348 observation and 17 action dims; a million float32 rows of s, a, r, s', not_done
    assert cost.buffer_bytes(humanoid, 348, 17) == 1_000_000 * (2 * 348 + 17 + 2) * 4
    assert "memory: a run's transitions take up to 2.86 GB (sac on Humanoid-v5)" in text
    assert walltime_hours("1-12:30:00") == 36.5 and walltime_hours("48:00") == 48
    with pytest.raises(ConfigError, match="not \\[D-\\]HH:MM"):
        walltime_hours("two days")
    hopper = next(c for c in configs if c.env == "Hopper-v5")
    between = int((hopper.total_steps - hopper.warmup_steps) / 50.0 / 3600) + 1  # past Hopper's, short of Humanoid's
    assert between < one
    slurm = cost.walltime_text(cost.run_hours(configs, rates), f"{between}:00:00")
    assert "4 of the 8 priced runs take longer than one job" in slurm and "resumes on another worker" in slurm
    assert "0 of the 8 priced runs" in cost.walltime_text(cost.run_hours(configs, rates), f"{int(one) + 1}:00:00")


def test_slurm_workers_retire_before_the_wall_time_and_jobs_are_replaced():
    pytest.importorskip("dask_jobqueue")
    from sweeps.cluster import slurm_cluster
    cluster = slurm_cluster(cores=2, memory="8GB", walltime="12:00:00", jobs=1, start=False)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "--lifetime 710m" in script and "--lifetime-stagger 4m" in script

"""Power: the detectable difference a family states before its runs is what Welch's test gives."""
import numpy as np
import yaml
from scipy import optimize, stats as sps

from analysis import stats
from analysis.claims_registry import GRID


def student_detectable(n: int, alpha: float, power: float = 0.8) -> float:
    """Student's two-sample test's answer, from the noncentral t (df 2n - 2)."""
    df, crit = 2 * n - 2, sps.t.ppf(1 - alpha / 2, 2 * n - 2)
    return optimize.brentq(lambda d: sps.nct.sf(crit, df, d * np.sqrt(n / 2)) - power, 0.1, 10)


def test_welch_power_is_the_level_at_no_difference_and_grows_with_it():
    rng = np.random.default_rng(1)
    draws = (rng.standard_normal((100_000, 5)), rng.standard_normal((100_000, 5)))
    assert abs(stats.welch_power(0.0, 5, 0.05, draws) - 0.05) < 0.01  # Welch keeps its level
    powers = [stats.welch_power(d, 5, 0.05, draws) for d in (0.5, 1.0, 2.0, 3.0)]
    assert powers == sorted(powers) and powers[-1] > 0.9


def test_detectable_difference_meets_student_where_welch_is_student_and_exceeds_it_at_few_runs():
    # at 40 runs an arm Welch's df is nearly 2n - 2: the two tests agree
    assert abs(stats.detectable_difference(40, 0.05, reps=60_000) - student_detectable(40, 0.05)) < 0.03
    # at 5 runs Welch's random df costs power: Student's 2.83 sd is not enough for 80%
    assert stats.detectable_difference(5, 0.05 / 6, reps=100_000) > student_detectable(5, 0.05 / 6) + 0.1


def test_the_second_familys_stated_detectable_difference_is_the_calculation():
    family = yaml.safe_load(GRID.read_text())["primary_2"]
    m, n = len(family["comparisons"]), family["runs_per_arm"]
    got = stats.detectable_difference(n, family["level"] / m)  # Holm's smallest level
    assert round(got, 1) == family["detectable_sd"], got


def test_runs_for_power_plans_80_percent_where_the_interval_rule_gives_about_half():
    """The n at which the expected interval just excludes 0 decides about half the time; the n for
    80% power is larger, and at it Welch's test (simulated) decides about 80% of the time."""
    rng = np.random.default_rng(3)
    x, y = rng.normal(600.0, 500.0, 10), rng.normal(400.0, 500.0, 10)
    alpha = 0.05 / 4
    vx, vy, diff = x.var(ddof=1), y.var(ddof=1), x.mean() - y.mean()

    def half_width(n):  # the expected Welch interval's half-width at n runs an arm
        return sps.t.ppf(1 - alpha / 2, stats.welch_df_equal_arms(vx, vy, n)) * np.sqrt((vx + vy) / n)
    half = next(n for n in range(2, 1000) if half_width(n) < abs(diff))  # where it just excludes 0
    planned = stats.runs_for_power(x, y, alpha)
    assert planned > half
    assert 0.4 < stats.welch_power_at(vx, vy, diff, half, alpha) < 0.6
    sim = np.random.default_rng(4)
    a = sim.normal(0.0, np.sqrt(vx), (20_000, planned))
    b = sim.normal(-diff, np.sqrt(vy), (20_000, planned))
    rejected = (sps.ttest_ind(a, b, axis=1, equal_var=False).pvalue < alpha).mean()
    assert abs(rejected - 0.8) < 0.02
    assert stats.runs_for_power(x, x, alpha) is None

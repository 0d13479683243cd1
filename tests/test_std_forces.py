"""mave.std_forces: the two terms of Eq. (16) along log(std), against finite differences; the
record a run keeps of them at its checkpoints."""


def clipped_policy(stds):
    """The paper's policy on 3 inputs and 2 actions with its std set to `stds` (one per action) everywhere."""
    import math

    import torch

    from mave.policies import ClippedNormalPolicy
    torch.manual_seed(0)
    pi = ClippedNormalPolicy(3, 2, 16, clip=True)
    with torch.no_grad():
        last = pi.net.layers[-1]
        last.weight[1].zero_()
        last.bias[1].copy_(torch.tensor([math.log(math.expm1(sd)) for sd in stds]))  # softplus^-1
    return pi


def expected_q(pi, q, s, scale, z):
    import torch
    with torch.no_grad():
        mean, std = pi.distribution(s)
        return float(q(None, (mean + std * scale * z).clamp(-1, 1)).min(0).values.mean())


def test_std_forces_match_finite_differences_of_the_expectations():
    """A critic rising toward the bounds (sum a^2) widens the policy, one falling from them narrows
    it; the entropy term widens a narrow clipped Normal and narrows a wide one. Each push, per
    action and for both at once, is checked against a central difference of the same expectation
    (the same draws z for the critic's)."""
    import math

    import pytest
    import torch

    from mave.std_forces import std_forces
    from mave.clipped_normal import clipped_normal_expected_log_prob
    s = torch.randn(50, 3)
    bowl = lambda _, a: torch.stack([a.pow(2).sum(-1), a.pow(2).sum(-1) + 1.0])  # noqa: E731
    cap = lambda _, a: -bowl(_, a)  # noqa: E731
    h = 1e-3
    for stds, q, q_sign, e_signs in (((0.5, 0.3), bowl, 1, (1, 1)), ((0.1, 0.2), cap, -1, (1, 1)),
                                     ((0.2, 5.0), bowl, 1, (1, -1))):
        pi = clipped_policy(stds)
        torch.manual_seed(1)
        rows = std_forces(pi, lambda s_, a: q(s_, a), s, alpha=0.1, samples=32)
        torch.manual_seed(1)
        z = torch.randn(32, 50, 2)
        with torch.no_grad():
            mean, sd = pi.distribution(s)
        for d, row in zip((0, 1, "all"), rows):
            assert row["dim"] == d and row["states"] == 50
            up = torch.ones(2) if d == "all" else torch.eye(2)[d]  # which stds the scale moves
            fd = (expected_q(pi, q, s, torch.exp(h * up), z) - expected_q(pi, q, s, torch.exp(-h * up), z)) / (2 * h)
            assert row["q_push"] == pytest.approx(fd, rel=1e-2, abs=1e-5) and math.copysign(1, row["q_push"]) == q_sign
            ent = lambda c: float(-0.1 * clipped_normal_expected_log_prob(mean, sd * torch.exp(c * up)).mean())  # noqa: E731
            assert row["entropy_push"] == pytest.approx((ent(h) - ent(-h)) / (2 * h), rel=1e-3)
            # per state the push is a 32-draw estimate, so a few states may read the other way
            assert row["q_push_up_share"] >= 0.9 if q_sign > 0 else row["q_push_up_share"] <= 0.1
        assert [math.copysign(1, r["entropy_push"]) for r in rows[:2]] == list(e_signs)
        assert [r["std_mean"] for r in rows[:2]] == pytest.approx(stds, rel=1e-2)
        assert [r["std_median"] for r in rows[:2]] == pytest.approx(stds, rel=1e-2)
        assert all(r["mean_saturated"] == float((mean.abs() > 0.99).float().mean()) for r in rows[2:])
    assert rows[1]["clipped_share"] > 0.8 > rows[0]["clipped_share"]  # std 5: most draws past the bounds


def test_std_forces_count_means_at_a_bound():
    import torch

    from mave.std_forces import std_forces
    pi = clipped_policy((0.3, 0.3))
    with torch.no_grad():  # the means: tanh of the bias alone, 0 first, then tanh(5) on action 0
        pi.net.layers[-1].weight[0].zero_()
        pi.net.layers[-1].bias[0].copy_(torch.tensor([0.0, 0.0]))
    s = torch.randn(40, 3)
    flat = lambda _, a: torch.stack([0.0 * a.sum(-1)] * 2)  # noqa: E731
    assert [r["mean_saturated"] for r in std_forces(pi, flat, s, 0.1)] == [0.0, 0.0, 0.0]
    with torch.no_grad():
        pi.net.layers[-1].bias[0, 0, 0] = 5.0
    rows = std_forces(pi, flat, s, 0.1)
    assert [r["mean_saturated"] for r in rows] == [1.0, 0.0, 0.5] and rows[0]["clipped_share"] > 0.4


def test_std_forces_refuse_a_squashed_policy():
    import pytest
    import torch

    from mave.std_forces import std_forces
    from mave.policies import SquashedGaussianPolicy
    with pytest.raises(ValueError, match="clipped-Normal"):
        std_forces(SquashedGaussianPolicy(3, 2, 16), None, torch.randn(4, 3), 0.1)


def test_record_replaces_the_rows_of_a_step_and_keeps_the_rest(tmp_path):
    from mave.std_forces import STD_COLUMNS, record
    path = tmp_path / "std_forces.csv"
    row = lambda step, push: {**{c: 1.0 for c in STD_COLUMNS}, "dim": "all", "step": step, "q_push": push}  # noqa: E731
    record(path, [row(100, 0.5)])
    record(path, [row(200, 0.25)])
    record(path, [row(200, -0.75)])  # a resumed run redoes the checkpoint at 200
    header, *lines = path.read_text().splitlines()
    assert header.split(",") == STD_COLUMNS
    got = [(r.split(",")[-1], r.split(",")[STD_COLUMNS.index("q_push")]) for r in lines]
    assert got == [("100", "0.5"), ("200", "-0.75")]


def test_a_run_that_records_the_forces_trains_as_one_that_does_not(tmp_path):
    import csv

    from sweeps.cli import run_one
    sets = ["eval_interval=100", "checkpoint_every=200"]
    read = lambda p: [{k: v for k, v in r.items() if k not in ("wall_time_s", "sps")} for r in csv.DictReader(open(p))]  # noqa: E731
    plain = run_one("mave-lin", "Hopper-v5", 0, "smoke", None, sets, tmp_path / "plain")
    recorded = run_one("mave-lin", "Hopper-v5", 0, "smoke", None, sets + ["record_std_forces=true"], tmp_path / "rec")
    assert read(recorded / "eval.csv") == read(plain / "eval.csv")
    assert not (plain / "std_forces.csv").exists()
    rows = list(csv.DictReader(open(recorded / "std_forces.csv")))
    steps = sorted({int(r["step"]) for r in rows})
    total = int(read(recorded / "eval.csv")[-1]["step"])
    assert steps[-1] == total and len(steps) >= 2  # each checkpoint (at an episode's end past 200, 400...) and the end
    assert all([r["dim"] for r in rows if int(r["step"]) == s] == ["0", "1", "2", "all"] for s in steps)
    # a policy without the clipped Normal's std records nothing, and says nothing is wrong
    td3 = run_one("td3", "Hopper-v5", 0, "smoke", None, sets + ["record_std_forces=true"], tmp_path / "td3")
    assert (td3 / "DONE").exists() and not (td3 / "std_forces.csv").exists()


def test_record_std_forces_may_change_on_resume():
    from sweeps.run import changed_keys
    assert changed_keys({"record_std_forces": False, "lr_actor": 3e-4}, {"record_std_forces": True, "lr_actor": 3e-4}) == []
    assert changed_keys({"lr_actor": 3e-4}, {"lr_actor": 1e-3}) == ["lr_actor"]

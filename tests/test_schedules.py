import pytest

from mave.config import Config
from mave.schedules import k_at, k_exponential, k_linear, k_paper


def test_paper_schedule_literal_reading():
    assert k_paper(3_000_000, 0.9999999995) == pytest.approx(1.5e-3, rel=5e-3)
    assert k_paper(1_000_000, 0.9999999995) == pytest.approx(5e-4, rel=5e-3)
    assert k_paper(0, 0.9999999995) == 0.0


def test_linear_and_exponential():
    assert k_linear(250, 1000) == 0.25
    assert k_linear(5000, 1000) == 1.0
    assert k_exponential(100, 100.0) == pytest.approx(0.5)
    assert k_exponential(0, 100.0) == 0.0


def test_k_at_dispatches_and_offline_phase_is_one():
    assert k_at(Config(k_schedule="linear", t1=100), 50, offline=False) == 0.5
    assert k_at(Config(k_schedule="exponential", k_half_life=10.0), 10, offline=False) == pytest.approx(0.5)
    assert k_at(Config(), 3_000_000, offline=False) == pytest.approx(1.5e-3, rel=5e-3)
    assert k_at(Config(), 10, offline=True) == 1.0

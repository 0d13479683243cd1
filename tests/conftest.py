import os
import warnings

os.environ.setdefault("OMP_NUM_THREADS", "1")
warnings.filterwarnings("ignore", message=".*precision lowered.*")

import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def products_on_mkl():
    """Each test starts with the products on MKL: a run sets the backend for its whole process
    (mave/products.py), and a run of an earlier test in the same worker must not choose a later one's."""
    import sys
    if "mave.products" in sys.modules:
        sys.modules["mave.products"].use("mkl")
    yield


@pytest.fixture
def onednn_calls(monkeypatch) -> list:
    """oneDNN's product calls from here on, one entry each (a compiled graph's oneDNN ops call
    mave.products._linear at run time, so counting there sees the compiled update's too)."""
    from mave import products
    calls, linear = [], products._linear
    monkeypatch.setattr(products, "_linear", lambda *a: calls.append(1) or linear(*a))
    return calls

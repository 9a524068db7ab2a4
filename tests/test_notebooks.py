"""The notebooks run end to end (their code cells are executed in order) and reach their stated results."""
import json
import pathlib

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

NB = pathlib.Path(__file__).resolve().parent.parent / "notebooks"


def run_notebook(name):
    cells = json.loads((NB / name).read_text())["cells"]
    ns = {"__name__": "__notebook__"}
    for c in cells:
        if c["cell_type"] == "code":
            exec(compile("".join(c["source"]), f"{name}:{c['id']}", "exec"), ns)
    return ns


def test_diameter_optimisation_notebook():
    pytest.importorskip("scipy")
    ns = run_notebook("diameter_optimisation.ipynb")
    res = ns["res"]
    assert res.q_final > 2.0 * res.q_initial
    assert res.mass_final <= res.mass_limit * (1 + 1e-9)
    # the gradient-based optimum is at least as good as COBYLA's, with fewer q* evaluations
    assert res.q_final >= 0.99 * ns["q_cob"]
    assert res.n_evaluations < ns["n_calls"]


def test_identification_notebook():
    ns = run_notebook("identification.ipynb")
    z = ns["z"]
    assert len(z) == 16
    assert np.sum(np.abs(z) > 2.0) <= 2 and np.all(np.abs(z) < 3.5)

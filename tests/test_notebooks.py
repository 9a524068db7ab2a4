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


# ------------------------------------------------------------------ stored outputs, tutorial notebooks
def test_every_notebook_is_stored_executed_without_errors():
    """Readers see the outputs on the repository page: every code cell of every notebook has been run (in
    order, by docs/execute_notebooks.py) and none stored an error."""
    for path in sorted(NB.glob("*.ipynb")):
        cells = [c for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
        counts = [c.get("execution_count") for c in cells]
        assert all(isinstance(n, int) for n in counts), (path.name, counts)
        assert counts == sorted(counts), path.name
        assert not [o for c in cells for o in c.get("outputs", ()) if o.get("output_type") == "error"], path.name
        assert any(o.get("output_type") in ("display_data", "execute_result") for c in cells
                   for o in c.get("outputs", ())), path.name


@pytest.mark.slow
def test_getting_started_notebook():
    ns = run_notebook("getting_started.ipynb")
    crit = ns["crit_rpm"]
    # the compressor's synchronous critical speeds include the ones its Bode plot shows (about 2,360 and 8,580 rpm)
    assert any(abs(c - 2362) < 30 for c in crit) and any(abs(c - 8578) < 60 for c in crit), crit
    assert ns["m"].table("Hz")


@pytest.mark.slow
def test_forced_response_notebook():
    ns = run_notebook("forced_response.ipynb")
    rep = ns["rep"]
    assert rep.peaks and rep.clearances and "API 684" in rep.table()


@pytest.mark.slow
def test_transients_notebook():
    ns = run_notebook("transients.ipynb")
    assert ns["ru"].ok and ns["runs"][0.8].ok and ns["runs"][1.3].ok
    spread = ns["spread"]
    ws, th = np.asarray(ns["ws"]), ns["th"]
    # once-per-revolution samples collapse to a point below the oil-whirl threshold and spread above it
    assert spread[ws > 1.1 * th.speed].min() > 10 * spread[ws < 0.95 * th.speed].max(), spread


@pytest.mark.slow
def test_docs_site_builds_strictly(tmp_path):
    """docs/build.sh: mkdocs build --strict (warnings are errors) with the API reference and the notebooks."""
    import os
    import subprocess
    import sys
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    pytest.importorskip("mkdocs_jupyter")
    env = dict(os.environ, PYTHON=sys.executable, SITE_DIR=str(tmp_path / "site"), NO_MKDOCS_2_WARNING="1")
    out = subprocess.run(["bash", str(NB.parent / "docs" / "build.sh")], env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    site = tmp_path / "site"
    assert (site / "api" / "design" / "index.html").read_text().count("level1_screening") >= 1
    assert (site / "notebooks" / "transients" / "index.html").read_text().count("<img") >= 3
    assert "Jeffcott and overhung rotors" in (site / "validation" / "index.html").read_text()

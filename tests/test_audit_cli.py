"""CLI and TOML checks from the reliability audit (issue 12): each failed before its fix."""
import pathlib

import pytest

import rotorjax as rj
from rotorjax.cli import main
from rotorjax.io import loads_model

ROOT = pathlib.Path(__file__).resolve().parents[1]
COMPRESSOR = str(ROOT / "examples" / "compressor.toml")


@pytest.mark.parametrize("argv, needle", [
    (["campbell", COMPRESSOR, "--speeds", "0:6000:3", "-o", "{tmp}/missing/c.png"], "-o .*does not exist"),
    (["campbell", COMPRESSOR, "--speeds", "0:6000:3", "-o", "{tmp}/c.xyz"], "-o .*unknown image format '.xyz'"),
    (["ucs", COMPRESSOR, "--stiffness", "1e5:1e9:3", "-o", "{tmp}/missing/u.png"], "-o .*does not exist"),
    (["campbell", COMPRESSOR, "--speeds=-5:100:3"], "--speeds: .*non-negative"),
    (["campbell", COMPRESSOR, "--speeds", "0:100:3", "--harmonics", "inf"], "--harmonics: .*finite"),
])
def test_cli_refuses_before_computing(argv, needle, capsys, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    cap = capsys.readouterr()
    assert cap.err.startswith("rotorjax: error: ")
    assert pytest.importorskip("re").search(needle, cap.err), cap.err
    assert "model " not in cap.out          # refused before the model was loaded and analysed


def test_cli_output_without_extension_and_failed_write(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    base = tmp_path / "map"
    assert main(["ucs", COMPRESSOR, "--stiffness", "1e5:1e9:3", "-o", str(base)]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "map.png").is_file() and f"wrote {base}.png" in out
    import matplotlib.figure
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: None)   # a write that fails
    assert main(["ucs", COMPRESSOR, "--stiffness", "1e5:1e9:3", "-o", str(tmp_path / "other.png")]) == 2
    cap = capsys.readouterr()
    assert "wrote" not in cap.out and "rotorjax: error: -o" in cap.err and "not written" in cap.err


def test_cli_unexpected_failure_is_one_error_line(capsys, monkeypatch):
    import rotorjax.analysis

    def boom(*a, **k):
        raise RuntimeError("XLA aborted")
    monkeypatch.setattr(rotorjax.analysis, "critical_speed_map", boom)
    assert main(["ucs", COMPRESSOR, "--stiffness", "1e5:1e9:3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rotorjax: error: RuntimeError: XLA aborted") and "Traceback" not in err


# ------------------------------------------------------------------ TOML and resource limits
MODEL = """
[[materials]]
name = "steel"
E = 211e9
rho = 7810
nu = 0.3

[[shaft]]
material = "steel"
outer_diameter = 0.05
length = 1.5
n_elements = {n}

[[bearings]]
node = 0
kxx = 1e6
kyy = 1e6
"""


def test_toml_byte_order_mark_accepted():
    r = loads_model("\ufeff" + MODEL.format(n=3))
    assert r.n_elements == 3


def test_loader_refuses_huge_model_before_allocating():
    import time
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"n_elements = 100000000.*needs about .*fewer shaft elements"):
        loads_model(MODEL.format(n=100000000))      # grew the loader to 22 GB before
    assert time.perf_counter() - t0 < 5.0


def test_analysis_refuses_model_over_memory_limit(monkeypatch):
    r = loads_model(MODEL.format(n=3))
    monkeypatch.setenv("ROTORJAX_MEMORY_LIMIT", "20kB")     # the 16-DOF model needs about 0.1 MB for modal
    with pytest.raises(ValueError, match=r"modal analysis: a model with 16 DOFs needs about .* limit 20 kB"):
        rj.modal(r, 0.0, 2)
    from rotorjax._limits import estimate_bytes
    # 100,000 elements: the dense assembly alone is 12.8 TB (it aborted inside XLA)
    assert estimate_bytes(4 * 100001, "model") > 1e13

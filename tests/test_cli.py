"""Tests of the command line (rotorjax.cli)."""
import pathlib
import re
import runpy
import sys

import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main, parse_range
from rotorjax.io import load_model
from rotorjax.units import from_rads, to_rads

ROOT = pathlib.Path(__file__).resolve().parents[1]
COMPRESSOR = str(ROOT / "examples" / "compressor.toml")


def _have_plot():
    try:
        import rotorjax.plot  # noqa: F401
        return True
    except ImportError:
        return False


def _is_number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def _rows(out, header_start):
    """Numeric data rows (lists of strings) following the header line whose words start with ``header_start``."""
    lines = out.splitlines()
    words = header_start.split()
    i = next(k for k, line in enumerate(lines) if line.split()[:len(words)] == words)
    rows = []
    for line in lines[i + 1:]:
        parts = line.split()
        if not parts or not _is_number(parts[0]):
            break
        rows.append(parts)
    return rows


def test_modal_prints_the_modal_table(capsys):
    assert main(["modal", COMPRESSOR, "--speed", "3000", "--unit", "rpm", "--modes", "4"]) == 0
    out = capsys.readouterr().out
    ref = rj.modal(load_model(COMPRESSOR), float(to_rads(3000.0, "rpm")), 4)
    rows = _rows(out, "mode wd")
    assert len(rows) == 4
    for j, row in enumerate(rows):
        assert int(row[0]) == j
        assert float(row[1]) == pytest.approx(float(from_rads(ref.wd[j], "rpm")), rel=1e-5)
    assert "speed 3000 rpm" in out


def test_modal_freq_unit(capsys):
    assert main(["modal", COMPRESSOR, "--speed", "3000", "--modes", "4", "--freq-unit", "Hz"]) == 0
    out = capsys.readouterr().out
    ref = rj.modal(load_model(COMPRESSOR), float(to_rads(3000.0, "rpm")), 4)
    assert "frequencies in Hz" in out
    assert float(_rows(out, "mode wd")[0][1]) == pytest.approx(float(ref.wd[0]) / (2 * np.pi), rel=1e-5)


def test_campbell_table_critical_speeds_and_png(capsys, tmp_path):
    png = tmp_path / "campbell.png"
    argv = ["campbell", COMPRESSOR, "--speeds", "0:6000:13", "--unit", "rpm", "--modes", "4", "--harmonics", "1,2"]
    if _have_plot():
        argv += ["-o", str(png)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    rows = _rows(out, "speed [rpm]")
    assert len(rows) == 13
    speeds = [float(r[0]) for r in rows]
    np.testing.assert_allclose(speeds, np.linspace(0, 6000, 13))
    rotor = load_model(COMPRESSOR)
    wd0 = rj.modal(rotor, 0.0, 4).wd
    # first row: speed 0; first column: the first mode, in Hz (5 significant digits printed)
    for j in range(4):
        assert float(rows[0][1 + j]) == pytest.approx(float(wd0[j]) / (2 * np.pi), rel=1e-4)
    # critical speeds: the first synchronous crossing equals the library's
    crit = _rows(out, "harmonic")
    ref = rj.campbell(rotor, to_rads(np.linspace(0, 6000, 13), "rpm"), 4, harmonics=(1, 2)).critical
    assert len(crit) == len(ref) > 0
    assert float(crit[0][3]) == pytest.approx(float(from_rads(ref[0].speed, "rpm")), rel=1e-5)
    if _have_plot():
        assert png.exists() and png.stat().st_size > 1000
        assert f"wrote {png}" in out
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_threshold_found(capsys, monkeypatch):
    # the printing of a found threshold, with the analysis stubbed (its root-finding compiles for
    # ~10 s; it is tested in the analysis tests); the call itself is exercised by test_threshold_stable
    import rotorjax.analysis
    seen = {}

    def fake(rotor, speeds, n_modes=12, **kw):
        seen.update(n=rotor.n_nodes, speeds=np.asarray(speeds), n_modes=n_modes)
        return rj.ThresholdResult(speed=float(to_rads(4321.0, "rpm")), whirl_frequency=2 * np.pi * 20.0, mode=1,
                                  whirl=1, status="threshold")

    monkeypatch.setattr(rotorjax.analysis, "stability_threshold", fake)
    assert main(["threshold", COMPRESSOR, "--speeds", "0:6000:4", "--modes", "3", "--freq-unit", "Hz"]) == 0
    out = capsys.readouterr().out
    assert seen["n"] == 7 and seen["n_modes"] == 3
    np.testing.assert_allclose(seen["speeds"], to_rads(np.array([0.0, 2000.0, 4000.0, 6000.0]), "rpm"))
    m = re.search(r"stability threshold: ([0-9.eE+-]+) rpm \(mode (\d+), (\w+) whirl, whirl frequency "
                  r"([0-9.eE+-]+) Hz", out)
    assert m, out
    assert float(m.group(1)) == pytest.approx(4321.0, rel=1e-6)
    assert (int(m.group(2)), m.group(3)) == (1, "forward")
    assert float(m.group(4)) == pytest.approx(20.0, rel=1e-6)


def test_threshold_stable(capsys):
    assert main(["threshold", COMPRESSOR, "--speeds", "0:6000:13", "--modes", "4"]) == 0
    assert "stable: no tracked mode becomes unstable between 0 and 6000 rpm" in capsys.readouterr().out


def test_ucs(capsys, tmp_path):
    png = tmp_path / "ucs.png"
    argv = ["ucs", COMPRESSOR, "--stiffness", "1e5:1e9:5", "--modes", "3"]
    if _have_plot():
        argv += ["-o", str(png)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    rows = _rows(out, "stiffness [N/m]")
    assert len(rows) == 5
    np.testing.assert_allclose([float(r[0]) for r in rows], np.geomspace(1e5, 1e9, 5), rtol=1e-5)
    ref = rj.critical_speed_map(load_model(COMPRESSOR), np.geomspace(1e5, 1e9, 5), n_modes=3)
    first = float(rows[0][1].rstrip("FBM?"))
    assert first == pytest.approx(float(from_rads(ref.speeds[0, 0], "rpm")), rel=1e-5)
    if _have_plot():
        assert png.exists() and png.stat().st_size > 1000


# ------------------------------------------------------------------ bad input: exit 2, one line
def _one_line_error(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("rotorjax: error: ")
    return lines[0]


def test_missing_file(capsys, tmp_path):
    missing = tmp_path / "nope.toml"
    assert main(["modal", str(missing)]) == 2
    assert f"{missing}: model file not found" in _one_line_error(capsys)


@pytest.mark.parametrize("spec, match", [
    ("0:1", "--speeds: expected 'start:stop:count'"),
    ("a:b:c", "--speeds: expected 'start:stop:count'"),
    ("0:100:0", "--speeds: the count must be at least 1"),
    ("0:100:2.5", "--speeds: expected 'start:stop:count'"),
    ("1,x", "--speeds: expected"),
    ("-10:100:5", "--speeds: speeds must be non-negative"),      # passed as --speeds=-10:100:5
    ("100:0:5", "--speeds: speeds must be strictly increasing"),
    ("0:inf:3", "--speeds: values must be finite"),
])
def test_bad_speeds(capsys, spec, match):
    assert main(["campbell", COMPRESSOR, f"--speeds={spec}"]) == 2
    assert match in _one_line_error(capsys)


def test_bad_stiffness_and_harmonics(capsys):
    assert main(["ucs", COMPRESSOR, "--stiffness", "0:1e9:5"]) == 2
    assert "--stiffness: a logarithmic range needs positive ends" in _one_line_error(capsys)
    assert main(["campbell", COMPRESSOR, "--speeds", "0:100:3", "--harmonics", "1,x"]) == 2
    assert "--harmonics" in _one_line_error(capsys)
    assert main(["campbell", COMPRESSOR, "--speeds", "0:100:3", "--harmonics", "-1"]) == 2
    assert "--harmonics: orders must be positive" in _one_line_error(capsys)
    assert main(["modal", COMPRESSOR, "--speed", "fast"]) == 2
    assert "--speed: expected a number" in _one_line_error(capsys)


def test_invalid_model_file(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(pathlib.Path(COMPRESSOR).read_text().replace("kyy = 8e5", "kyz = 8e5", 1))
    assert main(["modal", str(bad)]) == 2
    line = _one_line_error(capsys)
    assert f"{bad}: bearings[0]: unknown key 'kyz'" in line


def test_analysis_value_error_is_reported(capsys):
    assert main(["modal", COMPRESSOR, "--modes", "999"]) == 2
    assert "n_modes" in _one_line_error(capsys)


def test_usage_errors_return_2(capsys):
    assert main(["campbell", COMPRESSOR]) == 2                 # --speeds is required
    assert "--speeds" in capsys.readouterr().err
    assert main(["frobnicate", COMPRESSOR]) == 2
    assert main(["modal", COMPRESSOR, "--unit", "rps"]) == 2
    assert main(["modal", COMPRESSOR, "--modes", "0"]) == 2
    assert main(["--help"]) == 0


def test_parse_range():
    np.testing.assert_array_equal(parse_range("0:10:3"), [0.0, 5.0, 10.0])
    np.testing.assert_array_equal(parse_range("5"), [5.0])
    np.testing.assert_array_equal(parse_range("1, 2,3"), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(parse_range("1e5:1e9:5", log=True), [1e5, 1e6, 1e7, 1e8, 1e9])


@pytest.mark.filterwarnings("ignore:.*found in sys.modules")
def test_python_dash_m(capsys, monkeypatch):
    # what `python -m rotorjax.cli --version` runs, in-process (no second interpreter start-up)
    monkeypatch.setattr(sys, "argv", ["rotorjax", "--version"])
    with pytest.raises(SystemExit) as e:
        runpy.run_module("rotorjax.cli", run_name="__main__", alter_sys=False)
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"rotorjax {rj.__version__}"


def test_output_formats_known_without_matplotlib_are_ones_matplotlib_writes():
    """The extensions -o accepts without importing matplotlib are all in the installed Agg canvas's list."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from rotorjax._cli_figures import AGG_FORMATS
    assert AGG_FORMATS <= set(FigureCanvasAgg(Figure()).get_supported_filetypes())

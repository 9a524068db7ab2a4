"""CLI commands unbalance, transient and report (small model, few speeds)."""
import pathlib
import re

import numpy as np
import pytest

from rotorjax.cli import main
from rotorjax import Forcing, Newmark, SaveAt
from rotorjax.io import load_model
from rotorjax.units import to_rads

ROOT = pathlib.Path(__file__).resolve().parents[1]
COMPRESSOR = str(ROOT / "examples" / "compressor.toml")


def test_unbalance_prints_the_api684_table_and_writes_plots(capsys, tmp_path):
    import rotorjax as rj
    from rotorjax.design.api684 import api684_report
    bode, polar = tmp_path / "bode.png", tmp_path / "polar.png"
    argv = ["unbalance", COMPRESSOR, "--speeds", "0:12000:61", "--operating", "3000:8000", "--unbalance",
            "3:1e-4", "--clearance", "3:2e-4", "-o", str(bode), "--polar", str(polar)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert bode.stat().st_size > 10_000 and polar.stat().st_size > 10_000
    rotor = load_model(COMPRESSOR)
    res = rj.unbalance_response(rotor, to_rads(np.linspace(0, 12000, 61), "rpm"), [rj.Unbalance(node=3, amount=1e-4)])
    rep = api684_report(res, 3, (float(to_rads(3000.0, "rpm")), float(to_rads(8000.0, "rpm"))), {3: 2e-4})
    assert rep.table() in out
    rows = [ln.split() for ln in out.splitlines() if re.match(r"^\s+\d[\d.]*\s+[\d.]+\s+", ln)]
    peaks = [r for r in rows if len(r) == 7]
    assert len(peaks) == len(rep.peaks) >= 2
    for r, (p, side, req) in zip(peaks, rep.peaks):
        assert float(r[0]) == pytest.approx(float(p.speed) * 30 / np.pi, rel=1e-5)
        assert r[3] == side
    clear = [r for r in rows if len(r) == 6]
    assert len(clear) == 1 and float(clear[0][1]) == pytest.approx(200.0)
    assert float(clear[0][2]) == pytest.approx(150.0)          # 75 % of the diametral clearance
    assert (clear[0][5] == "yes") == (rep.clearances[0].response <= 1.5e-4)
    # --strict: a failing check (a critical speed inside the range here) gives exit status 1
    assert main(argv[:8] + ["--strict"]) == (0 if rep.ok else 1)


def test_unbalance_default_is_the_api684_standard_unbalance(capsys):
    from rotorjax.design.api684 import standard_unbalance
    assert main(["unbalance", COMPRESSOR, "--speeds", "0:12000:61", "--operating", "3000:8000"]) == 0
    out = capsys.readouterr().out
    rotor = load_model(COMPRESSOR)
    u = standard_unbalance(float(rotor.mass), float(to_rads(8000.0, "rpm")))
    m = re.search(r"([\d.]+) g mm at node (\d+)", out)
    assert float(m.group(1)) == pytest.approx(1e6 * u, rel=1e-3)


@pytest.mark.parametrize("argv, message", [
    (["--unbalance", "3"], "--unbalance"),
    (["--unbalance", "99:1e-4"], "does not exist"),
    (["--operating", "8000:3000"], "--operating"),
    (["--clearance", "3"], "--clearance"),
])
def test_unbalance_bad_input(capsys, argv, message):
    assert main(["unbalance", COMPRESSOR, "--speeds", "0:1000:3"] + argv) == 2
    assert message in capsys.readouterr().err


def test_transient_constant_speed_orbit_waterfall_and_progress(capsys, tmp_path):
    orbit, wf = tmp_path / "orbit.png", tmp_path / "wf.png"
    argv = ["transient", COMPRESSOR, "--speed", "3000", "--duration", "0.4", "--outputs", "401", "--substeps", "2",
            "--unbalance", "3:1e-4", "-o", str(orbit), "--waterfall", str(wf)]
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "100.0% 400/400" in cap.err                     # progress is on in the CLI
    m = re.search(r"last half: x pk-pk ([\d.]+) um", cap.out)
    assert m and float(m.group(1)) > 0
    assert orbit.stat().st_size > 10_000 and wf.stat().st_size > 10_000
    # the same run from the library: the printed amplitude matches
    import rotorjax as rj
    from rotorjax.analysis.time.transient import transient
    rotor = load_model(COMPRESSOR)
    t = np.linspace(0, 0.4, 401)
    res = transient(rotor, t, speed=float(to_rads(3000.0, "rpm")),
                    forcing=Forcing(unbalances=[rj.Unbalance(node=3, amount=1e-4)]), solver=Newmark(substeps=2),
                    saveat=SaveAt(probes=[(3, "x"), (3, "y")]))
    x = np.asarray(res.displacement(3, "x"))
    assert float(m.group(1)) == pytest.approx(1e6 * np.ptp(x[t >= 0.2]), rel=1e-3)
    assert main(argv[:-4] + ["--quiet"]) == 0
    assert "%" not in capsys.readouterr().err


def test_transient_needs_a_speed(capsys):
    assert main(["transient", COMPRESSOR]) == 2
    assert "--speed" in capsys.readouterr().err


@pytest.mark.slow
def test_report_writes_a_multipage_pdf(capsys, tmp_path):
    pdf = tmp_path / "report.pdf"
    assert main(["report", COMPRESSOR, "--speeds", "0:12000:25", "--operating", "3000:8000", "--modes", "4",
                 "-o", str(pdf)]) == 0
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF")
    assert len(re.findall(rb"/Type\s*/Page\b", data)) == 7     # 4 text pages + Campbell, Bode, log dec


def test_report_refuses_an_unknown_format_before_computing(capsys, tmp_path):
    assert main(["report", COMPRESSOR, "--speeds", "0:1000:3", "-o", str(tmp_path / "r.docx")]) == 2
    assert ".pdf or .html" in capsys.readouterr().err


@pytest.mark.slow
def test_report_html_has_every_section(tmp_path):
    page = tmp_path / "report.html"
    assert main(["report", COMPRESSOR, "--speeds", "0:12000:25", "--operating", "3000:8000", "--modes", "4",
                 "-o", str(page)]) == 0
    text = page.read_text()
    for head in ("Model and modes", "Campbell diagram", "Critical speeds and separation margins",
                 "Unbalance response (API 684)", "Stability"):
        assert f"<h2>{head}</h2>" in text
    assert text.count("data:image/png;base64,") == 3

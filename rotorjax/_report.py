"""One-file analysis report of a model (``rotorjax report``): PDF (matplotlib PdfPages) or HTML.

Pages: model summary and modal table at the maximum operating speed; Campbell diagram with the
synchronous critical speeds; critical speeds with their separation margins and the API 617
required margins (amplification factors from the unbalance run); unbalance response with the
API 684 standard unbalance and its table; stability (log decrement against speed, onset speed).
Private to the command-line layer: it calls the analyses and the plots.
"""
from __future__ import annotations

import base64
import html
import io
import os

import numpy as np

from .analysis import campbell, modal, stability_threshold, unbalance_response
from .design.api684 import api684_report, required_margin, standard_unbalances
from .plot import plot_campbell_log_dec
from .units import from_rads, to_rads

__all__ = ["write_report", "report_sections"]


def _text_figure(title, text):
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(8.27, 11.69))
    fig.text(0.06, 0.96, title, fontsize=14, fontweight="bold", va="top")
    fig.text(0.06, 0.92, text, family="monospace", fontsize=7.5, va="top")
    return fig


def report_sections(rotor, speeds, unit="rpm", n_modes=12, operating=None, title="model"):
    """Compute the report's content: a list of ``(heading, text, figure or None)``.

    Parameters
    ----------
    rotor : Rotor
    speeds : (n,) array
        Sweep speeds in ``unit``.
    unit : {'rpm', 'rad/s', 'Hz'}
    n_modes : int
    operating : (lo, hi), optional
        Operating range in ``unit`` (default: the last speed / 1.25 for both ends).
    title : str
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = np.asarray(to_rads(np.asarray(speeds, float), unit), dtype=float)
    lo, hi = (float(to_rads(v, unit)) for v in (operating if operating is not None else (speeds[-1] / 1.25,) * 2))
    out = []
    # 1. model and modes
    m = modal(rotor, hi, n_modes)
    head = (f"{title}: {rotor.n_nodes} nodes, {rotor.n_elements} elements, {rotor.n_dof} DOFs, "
            f"mass {float(rotor.mass):.4g} kg\noperating range {from_rads(lo, unit):.6g} - {from_rads(hi, unit):.6g} "
            f"{unit}\n\nmodes at the maximum continuous speed (frequencies in Hz)\n")
    out.append(("Model and modes", head + m.table(freq_unit="Hz"), None))
    # 2. Campbell
    cr = campbell(rotor, w, n_modes=n_modes, harmonics=(1,))
    fig = plt.figure(figsize=(9, 6))
    cr.plot(harmonics=(1,), unit=unit, ax=fig.add_subplot(111))
    out.append(("Campbell diagram", "", fig))
    # 4 (computed first: its AFs feed the margins). unbalance response with the API 684 standard unbalance
    unb = standard_unbalances(rotor, hi)
    res = unbalance_response(rotor, w, unb)
    node = unb[0].node
    rep = api684_report(res, node, (lo, hi))
    # 3. critical speeds with separation margins
    rows = [f"{'critical [' + unit + ']':>16} {'whirl':>9} {'log dec':>8} {'SM [%]':>8} {'AF':>7} {'req. [%]':>9} "
            f"{'pass':>5}"]
    for c in cr.critical:
        if int(c.whirl) < 0:
            continue
        s = float(c.speed)
        if s < lo:
            side, sm = "below", 100.0 * (lo - s) / lo
        elif s > hi:
            side, sm = "above", 100.0 * (s - hi) / hi
        else:
            side, sm = "inside", -100.0 * min((s - lo) / lo, (hi - s) / hi)
        near = [p for p, _, _ in rep.peaks if abs(p.speed - s) <= 0.05 * s]
        af = near[0].af if near else None
        req = None if side == "inside" else required_margin(af, side)
        ok = "NO" if side == "inside" else ("-" if req is None else ("yes" if sm >= req else "NO"))
        rows.append(f"{float(from_rads(s, unit)):16.6g} {c.whirl_name:>9} {float(c.log_dec):8.3g} {sm:8.3g} "
                    f"{'-' if af is None else f'{af:.3g}':>7} {'-' if req is None else f'{req:.3g}':>9} {ok:>5}")
    out.append(("Critical speeds and separation margins",
                "forward synchronous critical speeds (API 617 2.6.2.10 required margins; AF from the unbalance "
                "response)\n" + "\n".join(rows), None))
    fig = plt.figure(figsize=(9, 6))
    res.plot(node, "major", unit=unit, operating=(lo, hi), peaks=True, ax=fig.add_subplot(111))
    u_txt = ", ".join(f"{1e6 * float(u.amount):.4g} g mm at node {u.node}" for u in unb)
    out.append(("Unbalance response (API 684)", f"standard unbalance 6350 W/N: {u_txt}\n\n" + rep.table(speed_unit=unit),
                fig))
    # 5. stability
    thr = stability_threshold(rotor, w, n_modes=n_modes, campbell_result=cr)
    if thr.status == "stable":
        st = f"stable: no tracked mode becomes unstable up to {speeds[-1]:g} {unit}"
    else:
        st = (f"{'onset of instability' if thr.status == 'threshold' else 'unstable at the first speed'}: "
              f"{float(from_rads(thr.speed, unit)):.6g} {unit} (mode {thr.mode})")
    ld = np.asarray(m.log_dec)[np.asarray(m.valid)]
    st += f"\nsmallest log decrement at the maximum continuous speed: {float(np.min(ld)):.4g}"
    fig = plt.figure(figsize=(9, 6))
    plot_campbell_log_dec(cr, unit=unit, ax=fig.add_subplot(111))
    out.append(("Stability", st, fig))
    return out


def write_report(rotor, path, speeds, unit="rpm", n_modes=12, operating=None, title="model"):
    """Write the report to ``path`` (``.pdf``: multi-page PDF; ``.html``/``.htm``: one HTML page).

    Raises
    ------
    ValueError
        For another file extension.
    """
    ext = os.path.splitext(str(path))[1].lower()
    if ext not in (".pdf", ".html", ".htm"):
        raise ValueError(f"report output: use a .pdf or .html file name, got {path!r}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sections = report_sections(rotor, speeds, unit, n_modes, operating, title)
    if ext == ".pdf":
        from matplotlib.backends.backend_pdf import PdfPages
        with PdfPages(path) as pdf:
            for head, text, fig in sections:
                if text:
                    tf = _text_figure(head, text)
                    pdf.savefig(tf)
                    plt.close(tf)
                if fig is not None:
                    fig.suptitle(head)
                    pdf.savefig(fig, bbox_inches="tight")
                    plt.close(fig)
        return
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>rotorjax report: {html.escape(title)}"
             "</title></head><body style='font-family:sans-serif;max-width:1000px;margin:auto'>",
             f"<h1>rotorjax report: {html.escape(title)}</h1>"]
    for head, text, fig in sections:
        parts.append(f"<h2>{html.escape(head)}</h2>")
        if text:
            parts.append(f"<pre>{html.escape(text)}</pre>")
        if fig is not None:
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
            plt.close(fig)
            parts.append(f"<img alt='{html.escape(head)}' style='max-width:100%' "
                         f"src='data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}'>")
    parts.append("</body></html>")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(parts))

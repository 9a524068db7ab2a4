"""3-D mode shape plot of a :class:`~rotorjax.ModalResult`.

The shaft axis runs along the plot's first axis, the lateral displacements
``x`` and ``y`` along the other two (``(axial, x, y)`` is right-handed, so the
drawn sense of rotation is the physical one). Each node's orbit over one
period, ``x(t) = Re(X e^{i w t})``, ``y(t) = Re(Y e^{i w t})``, is drawn and
coloured by the node's whirl (blue forward, orange backward), together with
the deflected shaft line at ``t = 0``.

Artists carry a ``gid``: ``'orbit<k>'`` (orbit of node ``k``), ``'shaft<s>'``
(deflected line of shaft ``s``), ``'shaft-nodes'`` (the ``t = 0`` node points),
``'axis'`` (undeformed centre line), ``'disks'`` and ``'bearings'``.
"""
from __future__ import annotations

import numpy as np

from .._whirl import WHIRL_NAMES
from ..units import from_rads
from ._style import WHIRL_STYLE, fmt_value, new_figure, unit_name

__all__ = ["plot_mode_shape", "node_amplitudes"]

_SHAFT_COLORS = ("black", "#7b4f2c", "#2f5d5d", "#5b2f6b")


def _topology(modal_result, rotor):
    topo = getattr(modal_result, "topology", None)
    if topo is None and rotor is not None:
        topo = rotor.topology
    if topo is None:
        raise ValueError("plot_mode_shape: the modal result has no topology; pass rotor=...")
    return topo


def node_amplitudes(modal_result, mode=0, rotor=None, normalize=True):
    """Complex node amplitudes of one mode, as drawn by :func:`plot_mode_shape`.

    Parameters
    ----------
    modal_result : ModalResult
    mode : int
        Mode index (column of ``modal_result.modes``).
    rotor : Rotor, optional
        Source of the topology when the result carries none.
    normalize : bool
        Multiply the shape by one complex constant so that the largest orbit
        has semi-major axis 1 and that node is at the end of its major axis at
        ``t = 0``. This only rescales the mode and shifts the time origin.

    Returns
    -------
    X, Y, A, B : (n_nodes,) complex
        Amplitudes of ``x``, ``y``, ``alpha``, ``beta`` of every node (0 where
        the DOF is fixed).
    """
    topo = _topology(modal_result, rotor)
    modes = np.asarray(modal_result.modes)
    n_modes = modes.shape[1]
    if not 0 <= int(mode) < n_modes:
        raise ValueError(f"plot_mode_shape.mode: must be between 0 and {n_modes - 1}, got {mode!r}")
    valid = getattr(modal_result, "valid", None)
    if valid is not None and not bool(np.asarray(valid)[int(mode)]):
        raise ValueError(f"plot_mode_shape.mode: mode {mode} is padding (modal_result.valid is False)")
    v = modes[:, int(mode)].astype(complex)
    if v.shape[0] != len(topo.free):
        raise ValueError(f"plot_mode_shape: mode shapes have {v.shape[0]} DOFs but the topology has "
                         f"{len(topo.free)} free DOFs")
    index = {g: i for i, g in enumerate(topo.free)}
    nn = topo.n_nodes

    def comp(d):
        return np.array([v[index[4 * k + d]] if 4 * k + d in index else 0.0 for k in range(nn)], dtype=complex)

    X, Y, A, B = comp(0), comp(1), comp(2), comp(3)
    if normalize:
        rf, rb = 0.5 * np.abs(X + 1j * Y), 0.5 * np.abs(X - 1j * Y)
        a = rf + rb
        k = int(np.argmax(a))
        if a[k] > 0:
            # |Re(v e^{i tau})|^2 = (|v|^2 + Re((X^2 + Y^2) e^{2 i tau})) / 2 is largest at tau = -arg(X^2+Y^2)/2
            c = np.exp(-0.5j * np.angle(X[k] ** 2 + Y[k] ** 2)) / a[k]
            X, Y, A, B = X * c, Y * c, A * c, B * c
    return X, Y, A, B


def _arrow_head(zk, Xk, Yk, tau, s, color):
    """Triangle (3 vertices in the orbit plane) pointing along the motion at phase ``tau``."""
    e = np.exp(1j * tau)
    p = np.array([np.real(Xk * e), np.real(Yk * e)])
    t = np.array([np.real(1j * Xk * e), np.real(1j * Yk * e)])   # d/dtau
    nt = np.hypot(*t)
    if nt == 0:
        t = np.array([1.0, 0.0])
    else:
        t = t / nt
    nrm = np.array([-t[1], t[0]])
    tip, b1, b2 = p + 0.6 * s * t, p - 0.4 * s * t + 0.32 * s * nrm, p - 0.4 * s * t - 0.32 * s * nrm
    return [(zk, *tip), (zk, *b1), (zk, *b2)], color


def _hermite(L, n):
    """Cubic Hermite shape functions (value, L*slope at 0, value, L*slope at 1) on n points."""
    s = np.linspace(0.0, 1.0, n)
    return s * L, np.stack([1 - 3 * s**2 + 2 * s**3, (s - 2 * s**2 + s**3) * L, 3 * s**2 - 2 * s**3,
                            (-s**2 + s**3) * L], axis=1)


def plot_mode_shape(modal_result, mode=0, rotor=None, ax=None, n_points=73, unit="rpm", freq_unit="Hz",
                    normalize=True, smooth=True, arrows=True, legend=True):
    """3-D mode shape: node orbits along the shaft and the deflected shaft at ``t = 0``.

    Parameters
    ----------
    modal_result : ModalResult
        Output of :func:`rotorjax.modal`.
    mode : int
        Mode index.
    rotor : Rotor, optional
        Only used for its topology when ``modal_result.topology`` is None.
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        3-D axes to draw into (create with ``projection='3d'``); default a new figure.
    n_points : int
        Points per orbit (one period, closed).
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the speed in the title.
    freq_unit : {'Hz', 'rad/s', 'rpm'}
        Unit of the frequency in the title.
    normalize : bool
        Scale (and phase) the shape so the largest orbit has semi-major axis 1
        (see :func:`node_amplitudes`); otherwise plot ``modal_result.modes`` as is.
    arrows : bool
        Mark the sense of whirl with an arrow head on the larger orbits.
    smooth : bool
        Draw the shaft line between nodes with the cubic (Euler-Bernoulli
        Hermite) interpolation of the node displacements and rotations,
        instead of straight segments.
    legend : bool
        Add a legend.

    Returns
    -------
    mpl_toolkits.mplot3d.axes3d.Axes3D

    Notes
    -----
    Orbits are coloured by the whirl of each node's translation (blue
    forward, orange backward); the whirl named in the title is
    ``modal_result.whirl``, which may also account for the tilt (slope)
    orbits, so a mode can be called mixed while all drawn orbits share one
    colour. Node positions are ``topology.node_position`` (each shaft of a
    multi-shaft rotor starts at 0); pedestal (support) DOFs are not drawn.
    Bearings are drawn as pedestals below their node, disks as diamonds on
    the shaft line.
    """
    from matplotlib.lines import Line2D

    un, fn = unit_name(unit), unit_name(freq_unit)
    n_points = int(n_points)
    if n_points < 3:
        raise ValueError(f"plot_mode_shape.n_points: must be at least 3, got {n_points}")
    topo = _topology(modal_result, rotor)
    X, Y, A, B = node_amplitudes(modal_result, mode, rotor=rotor, normalize=normalize)
    own = ax is None
    if own:
        fig = new_figure(figsize=(10.0, 6.0))
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.03, top=0.9)
        ax = fig.add_subplot(projection="3d")
    elif getattr(ax, "name", "") != "3d":
        raise ValueError("plot_mode_shape.ax: needs 3-D axes, e.g. fig.add_subplot(projection='3d')")
    z = np.asarray(topo.node_position, dtype=float)
    nn = topo.n_nodes
    rf, rb = 0.5 * np.abs(X + 1j * Y), 0.5 * np.abs(X - 1j * Y)
    size = rf + rb
    sig = size > 1e-3 * (size.max() if size.size else 0.0)
    node_whirl = np.where(~sig, 0, np.where(rf >= rb, 1, -1))

    tau = np.linspace(0.0, 2 * np.pi, n_points)
    e = np.exp(1j * tau)
    big = size >= 0.25 * (size.max() if size.size else 0.0)
    heads = []
    for k in range(nn):
        st = WHIRL_STYLE[int(node_whirl[k])] if sig[k] else WHIRL_STYLE[0]
        ax.plot(np.full(n_points, z[k]), np.real(X[k] * e), np.real(Y[k] * e), color=st["color"], lw=1.4,
                alpha=0.9, gid=f"orbit{k}")
        if arrows and sig[k] and big[k]:
            heads.append(_arrow_head(z[k], X[k], Y[k], 0.5 * np.pi, 0.22 * float(size.max()), st["color"]))

    if heads:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection
        ax.add_collection3d(Poly3DCollection([h[0] for h in heads], facecolors=[h[1] for h in heads],
                                             edgecolors=[h[1] for h in heads], linewidths=0.6, alpha=0.95))

    # undeformed centre line and deflected shaft at t = 0, shaft by shaft
    shafts = sorted(set(topo.node_shaft))
    el_nodes, el_shaft = np.asarray(topo.element_nodes), np.asarray(topo.element_shaft)
    for s in shafts:
        els = sorted(el_nodes[el_shaft == s].tolist(), key=lambda n: z[n])
        nodes = sorted({n for e_ in els for n in (e_, e_ + 1)}, key=lambda n: z[n])
        ax.plot([z[nodes[0]], z[nodes[-1]]], [0, 0], [0, 0], color="0.55", lw=0.9, linestyle=(0, (4, 3)),
                gid="axis")
        if smooth:
            zs, xs, ys = [], [], []
            for n0 in els:
                L = z[n0 + 1] - z[n0]
                loc, H = _hermite(L, 16)
                # x-z plane: (x, beta = dx/dz); y-z plane: (y, -alpha = dy/dz)
                xe = H @ np.array([X[n0], B[n0], X[n0 + 1], B[n0 + 1]])
                ye = H @ np.array([Y[n0], -A[n0], Y[n0 + 1], -A[n0 + 1]])
                zs.append(z[n0] + loc)
                xs.append(np.real(xe))
                ys.append(np.real(ye))
            zs, xs, ys = np.concatenate(zs), np.concatenate(xs), np.concatenate(ys)
        else:
            zs, xs, ys = z[nodes], np.real(X[nodes]), np.real(Y[nodes])
        ax.plot(zs, xs, ys, color=_SHAFT_COLORS[s % len(_SHAFT_COLORS)], lw=2.2, gid=f"shaft{s}",
                solid_capstyle="round")
    ax.plot(z, np.real(X), np.real(Y), linestyle="none", marker="o", ms=3.5, color="black", gid="shaft-nodes")

    if len(shafts) == 1:
        handles = [Line2D([], [], color=_SHAFT_COLORS[0], lw=2.2, label="Shaft at t = 0")]
    else:
        handles = [Line2D([], [], color=_SHAFT_COLORS[s % len(_SHAFT_COLORS)], lw=2.2,
                          label=f"Shaft {s} at t = 0") for s in shafts]
    present = set(node_whirl[sig].tolist())
    for w in (1, -1):
        if w in present:
            handles.append(Line2D([], [], color=WHIRL_STYLE[w]["color"], lw=1.4,
                                  label=f"{WHIRL_STYLE[w]['label'].split()[0]} orbit"))

    disk_nodes = [d if np.ndim(d) == 0 else d[0] for d in (topo.disk_nodes or ())]
    if disk_nodes:
        dn = np.asarray(disk_nodes, dtype=int)
        ax.plot(z[dn], np.real(X[dn]), np.real(Y[dn]), linestyle="none", marker="D", ms=9, mfc="#6a3d9a",
                mec="white", mew=0.8, gid="disks", zorder=5)
        handles.append(Line2D([], [], linestyle="none", marker="D", ms=8, mfc="#6a3d9a", mec="white",
                              label="Disk"))
    bnodes = []
    for b in topo.bearing_nodes or ():
        b = (b,) if np.ndim(b) == 0 else tuple(b)
        bnodes.append(int(b[0]))
        if len(b) > 1 and int(b[1]) >= 0:
            bnodes.append(int(b[1]))
    if bnodes:
        bn = np.asarray(bnodes, dtype=int)
        lim = max(float(np.max(np.abs(np.concatenate([np.real(X), np.imag(X), np.real(Y), np.imag(Y)])))),
                  1e-12)
        ax.plot(z[bn], np.zeros(bn.size), np.full(bn.size, -1.15 * lim), linestyle="none", marker="^", ms=10,
                mfc="#2ca02c", mec="black", mew=0.6, gid="bearings")
        for zb in z[bn]:
            ax.plot([zb, zb], [0, 0], [-1.15 * lim, 0], color="#2ca02c", lw=0.9, linestyle=":")
        handles.append(Line2D([], [], linestyle="none", marker="^", ms=9, mfc="#2ca02c", mec="black",
                              label="Bearing"))

    # limits: equal lateral scale, elongated box along the shaft
    lat = np.concatenate([np.abs(X), np.abs(Y)])
    r = 1.2 * float(lat.max()) if lat.size and lat.max() > 0 else 1.0
    ax.set_ylim(-r, r)
    ax.set_zlim(-r, r)
    zmin, zmax = float(z.min()), float(z.max())
    pad = 0.03 * (zmax - zmin if zmax > zmin else 1.0)
    ax.set_xlim(zmin - pad, zmax + pad)
    try:
        ax.set_box_aspect((2.6, 1.0, 1.0), zoom=1.28 if own else 1.0)
    except Exception:  # pragma: no cover - very old matplotlib
        pass
    ax.view_init(elev=20, azim=-45)
    ax.set_xlabel("Axial position [m]")
    ax.set_ylabel("x")
    ax.set_zlabel("y")
    ax.tick_params(labelsize=8)

    i = int(mode)
    wd = float(np.asarray(modal_result.wd)[i])
    zeta = float(np.asarray(modal_result.damping_ratio)[i])
    ld = float(np.asarray(modal_result.log_dec)[i])
    w = WHIRL_NAMES.get(int(np.asarray(modal_result.whirl)[i]), "mixed")
    speed = float(np.asarray(modal_result.speed))
    ax.set_title(f"Mode {i}: {fmt_value(float(from_rads(wd, freq_unit)))} {fn}, {w} whirl\n"
                 f"ζ = {zeta:.3g}, log dec = {ld:.3g}   (speed {fmt_value(float(from_rads(speed, unit)))} {un})",
                 fontsize=11)
    if own:
        # the 3-D box is zoomed to use the (wide) figure; do not clip it to the square axes area
        for art in list(ax.lines) + list(ax.collections):
            art.set_clip_on(False)
    if legend:
        if own:
            ax.figure.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.01, 0.99), fontsize=8.5,
                             frameon=False)
        else:
            ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    return ax

"""Models saved by ROSS (``ross-rotordynamics`` 3.1, ``Rotor.save``) in and out.

ROSS writes a TOML file with ``ross_version``, a ``[parameters]`` table (rotor-level
damping) and one table per element named ``"<Class>_<tag>"``.  :func:`load_ross` maps
it onto a rotorjax :class:`~rotorjax.model.Rotor` with 4 lateral DOFs per node
``(x, y, alpha, beta)`` (the lateral DOF order and signs of ROSS's 6-DOF elements are
rotorjax's, checked by the element-matrix tests), and :func:`save_ross` writes a
rotorjax model back in that format.

Mapping (ROSS -> rotorjax):

- ``ShaftElement``: :class:`~rotorjax.model.ShaftElement` at node ``n``; ``idr, odr``
  different from ``idl, odl``: a tapered element (Genta & Gugliotta 1988);
  ``shear_method_calc`` -> ``shear_method``; ``alpha, beta`` -> ``rayleigh_alpha,
  rayleigh_beta``; several elements on one node pair are layers (their matrices add).
- ``[parameters] alpha, beta`` (rotor proportional damping ``C0 = alpha M0 + beta K0``
  over shaft, disks and point masses; ROSS then ignores element damping): the same
  ``alpha, beta`` on every shaft element plus ``alpha M`` damping on disks and point masses.
- ``DiskElement`` -> :class:`~rotorjax.model.Disk`.
- ``BearingElement``/``SealElement``: :class:`~rotorjax.model.Bearing` with the speed table
  and its ``interpolation`` (``'linear'`` or ``'pchip'``); mass coefficients ``mxx..myy``.
- ``PointMass`` on a shaft node: a point-mass :class:`~rotorjax.model.NodalElement`.
- A bearing linked (``n_link``) to a point mass that sits on a ground bearing (ROSS's support
  model): the bearing with a :class:`~rotorjax.model.Support` (pedestal mass and its diagonal
  stiffness and damping to ground).

Axial and torsional data (``kzz, czz, mzz``, the point masses' ``mz``, the elements' axial
and torsional matrices) are dropped: a warning lists nonzero bearing values.  Anything
else is refused with a ``ValueError`` naming the element: modal damping
(``modal_damping_ratio``), coefficients tabulated against whirl frequency, speed-dependent
mass coefficients, torque on shaft elements, bearing subclasses whose coefficients ROSS
does not save (ball, roller, magnetic, fluid-film bearing models), couplings, motors,
point-mass supports other than "one bearing to one point mass on one ground bearing with
``kxy = kyx = cxy = cyx = 0`` and ``mx = my``".

Outside a coefficient table's speed range rotorjax holds the end values, while ROSS
extrapolates linearly from the end slopes: results agree inside the tables' range.
"""
from __future__ import annotations

import math
import tomllib
import warnings
from pathlib import Path

import numpy as np

from ..model import Bearing, Disk, Material, NodalElement, Rotor, ShaftElement, Support

__all__ = ["load_ross", "ross_from_dict", "save_ross", "is_ross_file"]

_K8 = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
_MASS = ("mxx", "mxy", "myx", "myy")
_AXIAL = ("kzz", "czz", "mzz")
_SUPPORTED = ("ShaftElement", "DiskElement", "BearingElement", "SealElement", "PointMass")


def is_ross_file(path):
    """True if ``path`` is a TOML file written by ROSS ``Rotor.save`` (has a top-level ``ross_version``)."""
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return False
    return "ross_version" in data and "parameters" in data


def load_ross(path):
    """Read a model saved by ROSS 3.1 ``Rotor.save`` (TOML) as a rotorjax :class:`Rotor`.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.

    Returns
    -------
    Rotor
        4 lateral DOFs per node; node numbers are ROSS's shaft node numbers (a point-mass
        support becomes the bearing's :class:`Support`).

    Raises
    ------
    ValueError
        For ROSS features rotorjax cannot represent, naming the element (see the module notes).
    """
    path = Path(path)
    with open(path, "rb") as f:
        data = tomllib.load(f)
    return ross_from_dict(data, source=str(path))


def _elements(data, source):
    """``[(class name, table name, table)]`` in file order; unknown classes refused by name."""
    out = []
    for key, val in data.items():
        if key in ("ross_version", "parameters") or key.startswith("_"):
            continue
        cls = key.split("_")[0]
        if cls not in _SUPPORTED or not isinstance(val, dict):
            why = {"CouplingElement": "couplings join two rotors; rotorjax has no coupling element",
                   "MotorElement": "motors act on the torsional DOF, which rotorjax does not model"}.get(
                cls, "ROSS does not save its coefficients (it recomputes them from the bearing model); "
                     "convert it to a BearingElement with coefficient tables in ROSS first")
            raise ValueError(f"load_ross({source}): element {key!r} ({cls}) is not supported: {why}")
        out.append((cls, key, val))
    return out


def _arr(v):
    return np.atleast_1d(np.asarray(v, dtype=float))


def _coefficient(key, name, v, n_speed):
    """A coefficient as a scalar or a table matching the speed axis."""
    a = _arr(v)
    if n_speed is None or a.size == 1:
        if a.size != 1:
            raise ValueError(f"element {key!r}: {name} has {a.size} values but no speed table")
        return float(a[0])
    if a.size != n_speed:
        raise ValueError(f"element {key!r}: {name} has {a.size} values but the speed table has {n_speed}")
    return a


def _bearing_parts(key, b):
    """Keyword arguments of :class:`Bearing` (less node/support) from a ROSS bearing/seal table."""
    if b.get("frequency") is not None and np.size(b["frequency"]) > 0:
        raise ValueError(f"load_ross: element {key!r}: coefficients tabulated against whirl frequency are not "
                         f"supported (rotorjax tabulates against rotor speed only)")
    sp = b.get("speed")
    n_speed = None
    kw = {}
    if sp is not None and np.size(sp) > 1:
        sp = _arr(sp)
        n_speed = sp.size
        order = np.argsort(sp)
        if np.any(np.diff(sp[order]) <= 0):
            raise ValueError(f"load_ross: element {key!r}: the speed table repeats a speed: {sp.tolist()}")
        kw["speeds"] = sp[order]
        kw["interpolation"] = "pchip" if b.get("interpolation", "pchip") == "pchip" and n_speed > 2 else "linear"
    else:
        order = None
    for f in _K8:
        v = _coefficient(key, f, b.get(f, 0.0 if f not in ("kyy", "cyy") else b.get(f[0] + "xx", 0.0)), n_speed)
        kw[f] = v if np.ndim(v) == 0 else v[order]
    for f in _MASS:
        v = _arr(b.get(f, 0.0))
        if np.any(v != v[0]):
            raise ValueError(f"load_ross: element {key!r}: speed-dependent mass coefficient {f} is not supported "
                             f"(values {v.tolist()})")
        kw[f] = float(v[0])
    dropped = [f for f in _AXIAL if np.any(_arr(b.get(f, 0.0)) != 0)]
    return kw, dropped


def _material(key, m):
    try:
        return Material(E=float(m["E"]), rho=float(m["rho"]), G=float(m["G_s"]), name=str(m.get("name", "material")))
    except (KeyError, TypeError) as err:
        raise ValueError(f"load_ross: element {key!r}: material table incomplete ({err})") from None


def ross_from_dict(data, source="<dict>"):
    """Build a :class:`Rotor` from the parsed TOML of a ROSS file (see :func:`load_ross`)."""
    par = data.get("parameters", {})
    if par.get("modal_damping_ratio") is not None:
        raise ValueError(f"load_ross({source}): modal damping (parameters.modal_damping_ratio) is not supported; "
                         f"use proportional damping (alpha, beta)")
    g_alpha, g_beta = float(par.get("alpha", 0.0) or 0.0), float(par.get("beta", 0.0) or 0.0)
    els = _elements(data, source)
    shafts = [(k, e) for c, k, e in els if c == "ShaftElement"]
    if not shafts:
        raise ValueError(f"load_ross({source}): the file has no ShaftElement")
    elemental = any(float(e.get("alpha", 0.0)) != 0 or float(e.get("beta", 0.0)) != 0 for _, e in shafts)
    use_global = g_alpha != 0 or g_beta != 0
    if use_global and elemental:
        warnings.warn(f"load_ross({source}): rotor-level (alpha, beta) and element damping both given; as ROSS "
                      f"does, the rotor-level proportional damping is used and the element damping ignored",
                      UserWarning, stacklevel=3)
    elements = []
    for key, e in shafts:
        if float(e.get("torque", 0.0)) != 0:
            raise ValueError(f"load_ross({source}): element {key!r}: torque is not supported (ROSS's torque "
                             f"stiffness differs from rotorjax's Zorzi & Nelson form)")
        a, b = (g_alpha, g_beta) if use_global else (float(e.get("alpha", 0.0)), float(e.get("beta", 0.0)))
        try:
            elements.append(ShaftElement(
                L=float(e["L"]), outer_diameter=float(e["odl"]), inner_diameter=float(e["idl"]),
                outer_diameter_right=float(e.get("odr", e["odl"])), inner_diameter_right=float(e.get("idr", e["idl"])),
                material=_material(key, e.get("material", {})), n=None if e.get("n") is None else int(e["n"]),
                shear=bool(e.get("shear_effects", True)), rotary_inertia=bool(e.get("rotary_inertia", True)),
                gyroscopic=bool(e.get("gyroscopic", True)), axial_force=float(e.get("axial_force", 0.0)),
                rayleigh_alpha=a, rayleigh_beta=b, shear_method=str(e.get("shear_method_calc", "cowper"))))
        except (KeyError, ValueError) as err:
            raise ValueError(f"load_ross({source}): element {key!r}: {err}") from None
    shaft_nodes = {int(e["n"]) + d for _, e in shafts if e.get("n") is not None for d in (0, 1)}
    disks, nodal = [], []
    for c, key, e in els:
        if c == "DiskElement":
            d = Disk(node=int(e["n"]), m=float(e["m"]), Id=float(e["Id"]), Ip=float(e["Ip"]), name=str(e.get("tag", key)))
            disks.append(d)
            if use_global and g_alpha != 0:
                nodal.append(NodalElement(node=d.node, C=g_alpha * np.diag([d.m, d.m, d.Id, d.Id]),
                                          name=f"{d.name} (rotor alpha damping)"))
    # point masses: on shaft nodes, or supports
    pms = {}
    for c, key, e in els:
        if c != "PointMass":
            continue
        m = e.get("m")
        mx, my = float(e.get("mx", m)), float(e.get("my", m))
        n = int(e["n"])
        if n in shaft_nodes:
            Mn = np.diag([mx, my, 0.0, 0.0])
            nodal.append(NodalElement(node=n, M=Mn, C=g_alpha * Mn if use_global else None, name=str(e.get("tag", key))))
        else:
            if n in pms:
                raise ValueError(f"load_ross({source}): element {key!r}: two point masses at support node {n}")
            pms[n] = (key, mx, my)
    brg = [(c, key, e) for c, key, e in els if c in ("BearingElement", "SealElement")]
    ground_at = {}
    for c, key, e in brg:
        n = int(e["n"])
        if n in pms:
            if e.get("n_link") is not None:
                raise ValueError(f"load_ross({source}): element {key!r}: a bearing between two point masses "
                                 f"(n={n}, n_link={e['n_link']}) is not supported")
            if n in ground_at:
                raise ValueError(f"load_ross({source}): element {key!r}: two ground bearings under the point "
                                 f"mass at node {n}")
            ground_at[n] = (key, e)
    bearings, dropped, linked = [], [], set()
    for c, key, e in brg:
        n = int(e["n"])
        if n in pms:
            continue
        if n not in shaft_nodes:
            raise ValueError(f"load_ross({source}): element {key!r}: node {n} is neither a shaft node nor a "
                             f"point mass")
        kw, dr = _bearing_parts(key, e)
        dropped += [f"{key}.{f}" for f in dr]
        support = None
        link = e.get("n_link")
        if link is not None:
            link = int(link)
            support = _support(source, key, link, pms, ground_at, g_alpha if use_global else 0.0, dropped)
            if link in linked:
                raise ValueError(f"load_ross({source}): element {key!r}: the point mass at node {link} carries "
                                 f"two bearings; a rotorjax Support carries one")
            linked.add(link)
        try:
            bearings.append(Bearing(node=n, support=support, name=str(e.get("tag", key)), **kw))
        except ValueError as err:
            raise ValueError(f"load_ross({source}): element {key!r}: {err}") from None
    for n, (key, _, _) in pms.items():
        if n not in linked:
            raise ValueError(f"load_ross({source}): element {key!r}: the point mass at node {n} is not linked "
                             f"(n_link) to a shaft bearing")
    if dropped:
        warnings.warn(f"load_ross({source}): axial/torsional coefficients dropped (rotorjax models the 4 lateral "
                      f"DOFs): {', '.join(dropped)}", UserWarning, stacklevel=3)
    return Rotor(elements, disks=disks, bearings=bearings, nodal=nodal)


def _support(source, key, link, pms, ground_at, alpha, dropped):
    """The :class:`Support` of a bearing linked to the point mass at ``link`` (ROSS's support model)."""
    if link not in pms:
        raise ValueError(f"load_ross({source}): element {key!r}: n_link={link} is not a point mass off the shaft "
                         f"(a bearing between two shaft nodes is not supported)")
    pkey, mx, my = pms[link]
    if mx != my:
        raise ValueError(f"load_ross({source}): element {pkey!r}: a support mass needs mx == my, got {mx}, {my}")
    if link not in ground_at:
        raise ValueError(f"load_ross({source}): element {pkey!r}: the point mass at node {link} has no bearing "
                         f"to ground")
    gkey, g = ground_at[link]
    kw, dr = _bearing_parts(gkey, g)
    dropped += [f"{gkey}.{f}" for f in dr]
    vals = {}
    for f in _K8 + _MASS:
        v = np.asarray(kw[f], dtype=float)
        if v.ndim and np.any(v != v.flat[0]):
            raise ValueError(f"load_ross({source}): element {gkey!r}: a support's ground bearing must have "
                             f"constant coefficients ({f} varies with speed)")
        vals[f] = float(v.flat[0])
    bad = [f for f in ("kxy", "kyx", "cxy", "cyx", "mxy", "myx") if vals[f] != 0] + (
        ["mxx != myy"] if vals["mxx"] != vals["myy"] else [])
    if bad:
        raise ValueError(f"load_ross({source}): element {gkey!r}: a support's ground bearing must be diagonal "
                         f"with mxx == myy (rotorjax Support), got nonzero {', '.join(bad)}")
    m = mx + vals["mxx"]
    return Support(m=m, kxx=vals["kxx"], kyy=vals["kyy"], cxx=vals["cxx"] + alpha * mx, cyy=vals["cyy"] + alpha * mx)


# ----------------------------------------------------------------------------- writing
def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in np.asarray(v, dtype=float).tolist()) + "]"
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"save_ross: cannot write the non-finite value {x!r}")
    return repr(x)


def _table(name, d):
    lines = [f'["{name}"]']
    sub = []
    for k, v in d.items():
        if v is None:
            continue
        if isinstance(v, dict):
            sub.append((k, v))
        else:
            lines.append(f"{k} = {_toml_value(v)}")
    for k, v in sub:
        lines.append("")
        lines.append(f'["{name}".{k}]')
        lines += [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


def save_ross(rotor, path):
    """Write ``rotor`` as a ROSS 3.1 ``Rotor.save`` TOML file (readable by ``ross.Rotor.load``).

    Parameters
    ----------
    rotor : Rotor
    path : str or Path

    Raises
    ------
    ValueError
        For what ROSS cannot represent: several shafts or speed ratios other than 1,
        fixed DOFs, inter-shaft bearings, internal damping (``eta_v``, ``eta_h``),
        added mass, massless elements, torque, nodal elements other than point masses
        with ``mx == my`` (with, at most, the ``alpha M`` damping :func:`load_ross`
        adds for a rotor-level ``alpha``).

    Notes
    -----
    A :class:`Support` becomes ROSS's support model: a point mass on a new node linked
    (``n_link``) to the bearing, on a diagonal ground bearing (link nodes are numbered
    right after the last shaft node, as ROSS requires; shaft elements are written in node
    order).  A point mass on a shaft node is written as a ``DiskElement`` with
    ``Id = Ip = 0`` (a ROSS 3.1 ``PointMass`` on a shaft node adds three massless DOFs and
    makes ROSS's mass matrix singular).  Element proportional damping is written per
    element (ROSS's element ``alpha, beta``); the ``alpha M`` disk and point-mass damping
    :func:`load_ross` creates for a rotor-level ``alpha`` is written back as the
    rotor-level ``alpha, beta`` when every shaft element carries the same pair.
    """
    topo = rotor.topology
    if rotor.n_shafts != 1 or not np.allclose(np.asarray(rotor.speed_ratios), 1.0):
        raise ValueError("save_ross: ROSS rotors have one shaft at speed ratio 1")
    if topo.fixed:
        raise ValueError("save_ross: fixed DOFs (Rotor.fixed) have no ROSS equivalent")
    s = {k: np.asarray(getattr(rotor.shaft, k), dtype=float) for k in (
        "L", "outer_diameter", "inner_diameter", "outer_taper", "inner_taper", "E", "G", "rho", "added_mass",
        "axial_force", "torque", "eta_v", "eta_h", "shear", "rotary_inertia", "gyroscopic", "inertia",
        "rayleigh_alpha", "rayleigh_beta", "hutchinson")}
    for f, why in (("eta_v", "internal viscous damping"), ("eta_h", "internal hysteretic damping"),
                   ("added_mass", "added mass"), ("torque", "torque")):
        if np.any(s[f] != 0):
            raise ValueError(f"save_ross: shaft element {int(np.flatnonzero(s[f])[0])}: {why} ({f}) has no "
                             f"ROSS equivalent")
    if np.any(s["inertia"] != 1):
        raise ValueError(f"save_ross: shaft element {int(np.flatnonzero(s['inertia'] != 1)[0])}: massless "
                         f"elements have no ROSS equivalent")
    disk_names = rotor.names[0] if rotor.names else ()
    dm = {k: np.asarray(getattr(rotor.disks, k), dtype=float) for k in ("m", "Id", "Ip")}
    ra, rb = s["rayleigh_alpha"], s["rayleigh_beta"]
    uniform = bool(np.all(ra == ra[0]) and np.all(rb == rb[0]) and (ra[0] != 0 or rb[0] != 0))
    g_alpha = float(ra[0]) if uniform else 0.0
    # nodal elements: point masses (M = diag(mx, my, 0, 0)), possibly with alpha M damping; alpha M disk damping
    nK, nC, nM = (np.asarray(x, dtype=float) for x in (rotor.nodal_K, rotor.nodal_C, rotor.nodal_M))
    disk_at = {n: i for i, n in enumerate(topo.disk_nodes)}
    pms = []
    for i, node in enumerate(topo.nodal_nodes):
        K, C, M = nK[i], nC[i], nM[i]
        if np.any(K != 0):
            raise ValueError(f"save_ross: nodal element {i} at node {node} has stiffness; ROSS has no such element")
        if np.any(M != 0):
            if np.any(M != np.diag(np.diag(M))) or np.any(M[2:, 2:] != 0):
                raise ValueError(f"save_ross: nodal element {i} at node {node}: only point masses "
                                 f"(M = diag(mx, my, 0, 0)) have a ROSS equivalent")
            if not np.allclose(C, g_alpha * M, rtol=1e-12, atol=0):
                raise ValueError(f"save_ross: nodal element {i} at node {node}: damping other than the rotor-level "
                                 f"alpha M has no ROSS equivalent")
            pms.append((node, M[0, 0], M[1, 1]))
        else:
            j = disk_at.get(node)
            Md = None if j is None else np.diag([dm["m"][j], dm["m"][j], dm["Id"][j], dm["Id"][j]])
            if Md is None or not uniform or not np.allclose(C, g_alpha * Md, rtol=1e-12, atol=0):
                raise ValueError(f"save_ross: nodal element {i} at node {node}: damping other than the rotor-level "
                                 f"alpha M of a disk has no ROSS equivalent")
    if uniform and g_alpha != 0:
        damped = {n for n, C in zip(topo.nodal_nodes, nC) if np.any(C != 0)}
        if set(topo.disk_nodes) - damped or any(n not in damped for n, _, _ in pms):
            uniform, g_alpha = False, 0.0       # not ROSS's rotor-level damping: write it per element
    out = ["# Written by rotorjax.io.save_ross (ROSS 3.1 Rotor.save format).", "",
           'ross_version = "3.1.0"', "", "[parameters]", "default_damping_ratio = 0.0",
           f"alpha = {_toml_value(float(ra[0]) if uniform else 0.0)}",
           f"beta = {_toml_value(float(rb[0]) if uniform else 0.0)}", ""]
    mats = {}
    # ROSS numbers link (support) nodes after its last shaft element's node: write elements in node order
    for i in sorted(range(len(topo.element_nodes)), key=lambda k: topo.element_nodes[k]):
        n = topo.element_nodes[i]
        key = (s["E"][i], s["G"][i], s["rho"][i])
        name = mats.setdefault(key, f"rotorjax_mat_{len(mats)}")
        out.append(_table(f"ShaftElement_ShaftElement {i}", dict(
            L=s["L"][i], idl=s["inner_diameter"][i], odl=s["outer_diameter"][i],
            idr=s["inner_diameter"][i] + s["inner_taper"][i], odr=s["outer_diameter"][i] + s["outer_taper"][i],
            n=int(n), axial_force=s["axial_force"][i], torque=0.0, shear_effects=bool(s["shear"][i]),
            rotary_inertia=bool(s["rotary_inertia"][i]), gyroscopic=bool(s["gyroscopic"][i]),
            shear_method_calc="hutchinson" if s["hutchinson"][i] else "cowper", tag=f"ShaftElement {i}",
            alpha=0.0 if uniform else ra[i], beta=0.0 if uniform else rb[i],
            material=dict(name=name, rho=s["rho"][i], E=s["E"][i], G_s=s["G"][i], color="#525252"))))
    for j, n in enumerate(topo.disk_nodes):
        tag = (disk_names[j] if j < len(disk_names) and disk_names[j] else f"Disk {j}")
        out.append(_table(f"DiskElement_{tag}", dict(n=int(n), m=dm["m"][j], Id=dm["Id"][j], Ip=dm["Ip"][j],
                                                       tag=tag, scale_factor=1.0, color="Firebrick")))
    brg = [rotor.bearings.row(i) for i in range(rotor.n_bearings)]
    sps = rotor.supports
    supports = [{f: getattr(sps, f)[i] for f in ("m", "kxx", "kyy", "cxx", "cyy")}
                for i in range(rotor.topology.n_supports)]
    bnames = rotor.names[1] if len(rotor.names) > 1 else ()
    next_node = topo.n_nodes
    for i, (b, (node, node2, si)) in enumerate(zip(brg, topo.bearing_nodes)):
        if node2 >= 0:
            raise ValueError(f"save_ross: bearing {i} joins two shafts (node2); ROSS rotors have one shaft")
        tag = bnames[i] if i < len(bnames) and bnames[i] else f"Bearing {i}"
        d = _bearing_table(b, node, tag)
        if si >= 0:
            sp = supports[si]
            link = next_node
            next_node += 1
            d["n_link"] = link
            m = float(sp["m"])
            cx, cy = float(sp["cxx"]) - g_alpha * m, float(sp["cyy"]) - g_alpha * m
            out.append(_table(f"BearingElement_{tag}", d))
            out.append(_table(f"PointMass_{tag} support mass", dict(n=link, m=m, mx=m, my=m, mz=m,
                                                                   tag=f"{tag} support mass")))
            g = dict(n=link, kxx=[float(sp["kxx"])], kxy=[0.0], kyx=[0.0], kyy=[float(sp["kyy"])], cxx=[cx], cxy=[0.0],
                     cyx=[0.0], cyy=[cy], kzz=[0.0], czz=[0.0], mxx=[0.0], mxy=[0.0], myx=[0.0], myy=[0.0],
                     mzz=[0.0], interpolation="linear", tag=f"{tag} support", scale_factor=1.0)
            out.append(_table(f"BearingElement_{tag} support", g))
        else:
            out.append(_table(f"BearingElement_{tag}", d))
    for k, (node, mx, my) in enumerate(pms):
        # a point mass on a shaft node: a ROSS 3.1 PointMass there adds 3 massless DOFs (singular M),
        # so it is written as a disk without inertia
        if mx != my:
            raise ValueError(f"save_ross: the point mass at node {node} has mx != my ({mx}, {my}); ROSS 3.1 "
                             f"point masses on shaft nodes are unusable and a disk has one mass")
        out.append(_table(f"DiskElement_PointMass {k}", dict(n=int(node), m=mx, Id=0.0, Ip=0.0,
                                                            tag=f"PointMass {k}", scale_factor=1.0,
                                                            color="DarkSalmon")))
    Path(path).write_text("\n".join(out))


def _bearing_table(b, node, tag):
    """A ROSS BearingElement table from a rotorjax bearing's numbers."""
    sp = b.get("speeds")
    d = {"n": int(node)}
    if sp is not None:
        sp = np.asarray(sp, dtype=float)
        d["speed"] = sp
    for f in _K8 + _MASS:
        v = np.asarray(b.get(f, 0.0), dtype=float)
        if sp is not None:
            v = np.broadcast_to(v, sp.shape) if v.ndim == 0 else v
        d[f] = np.atleast_1d(v)
    n = 1 if sp is None else sp.size
    d.update(kzz=np.zeros(n), czz=np.zeros(n), mzz=np.zeros(n),
             interpolation=b.get("interpolation", "linear"), tag=tag, scale_factor=1.0)
    return d

"""Rotor models from TOML files (see ``docs/model_format.md``).

A model file describes materials, shaft sections, disks, bearings, nodal
elements and fixed DOFs; :func:`load_model` turns it into a
:class:`~rotorjax.Rotor` through the public constructors, so every check the
constructors make applies.  On top of them the loader rejects unknown keys,
missing required keys, wrong value types and unknown material names, each
with a ``ValueError`` naming the table (``bearings[1]``, ``shaft[0].elements[2]``,
indices counted from 0 in file order) and the key.

All quantities are SI (metres, kilograms, seconds, newtons, pascals); only
the speeds at which bearing coefficients are tabulated take a unit, set by
``[units] speed``.
"""
from __future__ import annotations

import difflib
import math
import os
import re
import tomllib

import numpy as np

from .._limits import check_memory
from ..model import Bearing, Disk, Material, NodalElement, Rotor, ShaftElement, Support, magnetic_pull, point_mass
from ..units import SPEED_UNITS, to_rads

__all__ = ["load_model", "loads_model", "model_from_dict", "SPEED_UNITS"]

_DOFS = ("x", "y", "alpha", "beta")

_TOP_KEYS = ("name", "description", "units", "materials", "shaft", "disks", "bearings", "point_masses", "nodal",
             "magnetic_pull", "fixed")
_UNITS_KEYS = ("speed", "length")
_MATERIAL_KEYS = ("name", "E", "rho", "G", "nu")
# element properties that a [[shaft]] section may set for all its elements
_ELEMENT_PROPS = ("outer_diameter", "inner_diameter", "shear", "rotary_inertia", "gyroscopic", "inertia", "added_mass",
                  "axial_force", "torque", "eta_v", "eta_h")
_BOOL_PROPS = ("shear", "rotary_inertia", "gyroscopic", "inertia")
_SECTION_KEYS = ("material", "shaft", "speed_ratio", "start_node", "n_elements", "length", "elements") + _ELEMENT_PROPS
_ELEMENT_KEYS = ("L", "n", "material") + _ELEMENT_PROPS
_DISK_INERTIA = ("m", "Id", "Ip")
_DISK_GEOMETRY = ("material", "width", "outer_diameter", "inner_diameter")
_DISK_KEYS = ("node", "name") + _DISK_INERTIA + _DISK_GEOMETRY
_COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
_BEARING_KEYS = ("node", "node2", "name") + _COEFFS + ("speeds", "support")
_SUPPORT_KEYS = ("m", "kxx", "kyy", "cxx", "cyy")
_POINT_MASS_KEYS = ("node", "m", "name")
_NODAL_KEYS = ("node", "K", "C", "M", "name")
_MAGNETIC_KEYS = ("node", "k_m", "offset", "rim_length", "name")


# ----------------------------------------------------------------------------- public API
def load_model(path):
    """Load a rotor model from a TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        Path of the model file (format: ``docs/model_format.md``).

    Returns
    -------
    Rotor
        The model, built with the public constructors.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the file is not valid TOML or does not describe a valid model; the
        message starts with the file path and names the table and key.

    Examples
    --------
    >>> import rotorjax
    >>> from rotorjax.io import load_model
    >>> rotor = load_model("examples/compressor.toml")      # doctest: +SKIP
    >>> rotorjax.modal(rotor, 0.0, 4).wd                     # doctest: +SKIP
    """
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: model file not found") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a directory, not a model file") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})") from None
    return loads_model(text, source=path)


def loads_model(text, source=None):
    """Build a rotor model from TOML text.

    Parameters
    ----------
    text : str
        The model in the TOML format of ``docs/model_format.md``.
    source : str, optional
        A name for the text (a file path) put at the start of error messages.

    Returns
    -------
    Rotor

    Raises
    ------
    ValueError
        If the text is not valid TOML or does not describe a valid model.
    """
    if not isinstance(text, str):
        raise ValueError(f"loads_model: expected TOML text as a str, got {type(text).__name__}")
    if text.startswith("\ufeff"):          # a UTF-8 byte-order mark (Windows editors) is not TOML content
        text = text[1:]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(_prefix(source, f"invalid TOML: {e}")) from None
    return model_from_dict(data, source=source)


def model_from_dict(data, source=None):
    """Build a rotor model from an already parsed TOML document.

    Parameters
    ----------
    data : dict
        The document as returned by ``tomllib.load`` (tables as dicts, arrays
        as lists).
    source : str, optional
        A name (file path) put at the start of error messages.

    Returns
    -------
    Rotor

    Raises
    ------
    ValueError
        Naming the table and key of the first problem found.
    """
    try:
        return _build(data)
    except ValueError as e:
        raise ValueError(_prefix(source, str(e))) from None


# ----------------------------------------------------------------------------- helpers
def _prefix(source, msg):
    return msg if source is None else f"{source}: {msg}"


def _typename(v):
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    if isinstance(v, dict):
        return "table"
    return type(v).__name__


def _show(v):
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _check_keys(where, table, allowed, required=()):
    """Reject unknown keys and report the first missing required key."""
    for k in table:
        if k not in allowed:
            close = difflib.get_close_matches(k, allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            if where != "top level" and k in _TOP_KEYS:
                hint += (f"; {k!r} is a top-level key: in TOML, top-level keys must come before the first "
                         f"[table] or [[table]] header")
            raise ValueError(f"{where}: unknown key {k!r} (allowed: {', '.join(allowed)}){hint}")
    for k in required:
        if k not in table:
            raise ValueError(f"{where}: missing required key {k!r}")


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(where, key, v):
    if not _is_num(v):
        raise ValueError(f"{where}.{key}: expected a number, got {_typename(v)} {_show(v)}")
    return float(v)


def _int(where, key, v):
    if not isinstance(v, int) or isinstance(v, bool):
        raise ValueError(f"{where}.{key}: expected an integer, got {_typename(v)} {_show(v)}")
    return v


def _node(where, key, v):
    v = _int(where, key, v)
    if v < 0:
        raise ValueError(f"{where}.{key}: a node number must be non-negative, got {v}")
    return v


def _bool(where, key, v):
    if not isinstance(v, bool):
        raise ValueError(f"{where}.{key}: expected true or false, got {_typename(v)} {_show(v)}")
    return v


def _str(where, key, v):
    if not isinstance(v, str):
        raise ValueError(f"{where}.{key}: expected a string, got {_typename(v)} {_show(v)}")
    return v


def _num_or_table(where, key, v):
    """A number or a 1-D array of numbers (a coefficient tabulated against speed)."""
    if _is_num(v):
        return float(v)
    if isinstance(v, list) and v and all(_is_num(x) for x in v):
        return np.asarray(v, dtype=float)
    raise ValueError(f"{where}.{key}: expected a number or a non-empty array of numbers, got {_typename(v)} "
                     f"{_show(v)}")


def _num_array(where, key, v):
    if isinstance(v, list) and v and all(_is_num(x) for x in v):
        return np.asarray(v, dtype=float)
    raise ValueError(f"{where}.{key}: expected a non-empty array of numbers, got {_typename(v)} {_show(v)}")


def _matrix4(where, key, v):
    ok = (isinstance(v, list) and len(v) == 4
          and all(isinstance(r, list) and len(r) == 4 and all(_is_num(x) for x in r) for r in v))
    if not ok:
        raise ValueError(f"{where}.{key}: expected a 4x4 array of numbers (4 rows of 4), got {_show(v)}")
    return np.asarray(v, dtype=float)


def _table(where, v):
    if not isinstance(v, dict):
        raise ValueError(f"{where}: expected a table, got {_typename(v)} {_show(v)}")
    return v


def _tables(data, key):
    """An array of tables (``[[key]]``) from the document, or an empty list."""
    v = data.get(key, [])
    if isinstance(v, dict):
        raise ValueError(f"{key}: expected an array of tables, write [[{key}]] (double brackets) for each entry")
    if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
        raise ValueError(f"{key}: expected an array of tables ([[{key}]]), got {_typename(v)} {_show(v)}")
    return v


def _construct(where, fn, *args, **kwargs):
    """Call a constructor and put the table location in front of its ValueError."""
    try:
        return fn(*args, **kwargs)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None


# ----------------------------------------------------------------------------- the model
def _build(data):
    _table("top level", data)
    _check_keys("top level", data, _TOP_KEYS, required=("shaft",))
    for k in ("name", "description"):
        if k in data:
            _str("top level", k, data[k])
    speed_unit = _units(data.get("units", {}))
    materials = _materials(_tables(data, "materials"))

    def material(where, name):
        _str(where, "material", name)
        if name not in materials:
            known = ", ".join(repr(m) for m in materials) or "none"
            raise ValueError(f"{where}.material: unknown material {name!r} (defined in [[materials]]: {known})")
        return materials[name]

    sections = _tables(data, "shaft")
    if not sections:
        raise ValueError("shaft: the model needs at least one [[shaft]] section")
    elements, element_where, ratios = [], [], {}
    for i, sec in enumerate(sections):
        els, wheres = _section(f"shaft[{i}]", sec, material, ratios)
        elements += els
        element_where += wheres

    disks = [_disk(f"disks[{i}]", t, material) for i, t in enumerate(_tables(data, "disks"))]
    bearings = [_bearing(f"bearings[{i}]", t, speed_unit) for i, t in enumerate(_tables(data, "bearings"))]
    nodal, nodal_where = [], []
    for i, t in enumerate(_tables(data, "point_masses")):
        w = f"point_masses[{i}]"
        nodal_where.append(w)
        _check_keys(w, t, _POINT_MASS_KEYS, required=("node", "m"))
        nodal.append(_construct(w, point_mass, _node(w, "node", t["node"]), _num(w, "m", t["m"]),
                                name=_str(w, "name", t.get("name", ""))))
    for i, t in enumerate(_tables(data, "nodal")):
        w = f"nodal[{i}]"
        nodal_where.append(w)
        _check_keys(w, t, _NODAL_KEYS, required=("node",))
        mats = {k: _matrix4(w, k, t[k]) for k in ("K", "C", "M") if k in t}
        if not mats:
            raise ValueError(f"{w}: give at least one of 'K', 'C', 'M'")
        nodal.append(_construct(w, NodalElement, node=_node(w, "node", t["node"]),
                                name=_str(w, "name", t.get("name", "")), **mats))
    for i, t in enumerate(_tables(data, "magnetic_pull")):
        w = f"magnetic_pull[{i}]"
        nodal_where.append(w)
        _check_keys(w, t, _MAGNETIC_KEYS, required=("node", "k_m", "offset", "rim_length"))
        kw = {} if "name" not in t else {"name": _str(w, "name", t["name"])}
        nodal.append(_construct(w, magnetic_pull, _node(w, "node", t["node"]), _num(w, "k_m", t["k_m"]),
                                _num(w, "offset", t["offset"]), _num(w, "rim_length", t["rim_length"]), **kw))
    fixed = _fixed(data.get("fixed", []))

    n_shafts = max(e.shaft for e in elements) + 1
    speed_ratios = None
    if ratios:
        for s in ratios:
            if s >= n_shafts:
                raise ValueError(f"{ratios[s][1]}.speed_ratio: shaft {s} has no elements")
        speed_ratios = [ratios[s][0] if s in ratios else 1.0 for s in range(n_shafts)]
    try:
        return Rotor(elements, disks, bearings, nodal, fixed, speed_ratios)
    except ValueError as e:
        raise ValueError(_file_names(str(e), element_where, nodal_where)) from None


def _file_names(msg, element_where, nodal_where):
    """Rewrite ``Rotor.<part>[i]`` in a Rotor error to the table it came from in the file."""
    def sub(m):
        part, i = m.group(1), int(m.group(2))
        if part == "elements" and i < len(element_where):
            return element_where[i]
        if part == "nodal" and i < len(nodal_where):
            return nodal_where[i]
        return f"{part}[{i}]"

    msg = re.sub(r"Rotor\.(elements|disks|bearings|nodal)\[(\d+)\]", sub, msg)
    return (msg.replace("Rotor.elements:", "shaft:").replace("Rotor.fixed", "fixed")
            .replace("Rotor.speed_ratios", "shaft speed_ratio"))


def _units(units):
    w = "units"
    _table(w, units)
    _check_keys(w, units, _UNITS_KEYS)
    unit = _str(w, "speed", units.get("speed", "rad/s"))
    if unit.lower() not in (u.lower() for u in SPEED_UNITS):
        raise ValueError(f"units.speed: unknown speed unit {unit!r}; use one of {', '.join(map(repr, SPEED_UNITS))}")
    if "length" in units and _str(w, "length", units["length"]) != "m":
        raise ValueError(f"units.length: lengths are always SI metres; only 'm' is accepted, got {units['length']!r}")
    return unit


def _materials(tables):
    out = {}
    for i, t in enumerate(tables):
        w = f"materials[{i}]"
        _check_keys(w, t, _MATERIAL_KEYS, required=("name", "E", "rho"))
        name = _str(w, "name", t["name"])
        if name in out:
            raise ValueError(f"{w}.name: material {name!r} is defined twice")
        kw = {k: _num(w, k, t[k]) for k in ("E", "rho", "G", "nu") if k in t}
        out[name] = _construct(w, Material, name=name, **kw)
    return out


def _props(where, table):
    """Element properties (diameters, switches, loads, damping) present in ``table``."""
    out = {}
    for k in _ELEMENT_PROPS:
        if k in table:
            v = table[k]
            out[k] = _bool(where, k, v) if k in _BOOL_PROPS else _num(where, k, v)
    return out


def _section(where, sec, material, ratios):
    """Shaft elements of one [[shaft]] section."""
    _check_keys(where, sec, _SECTION_KEYS)
    shaft = _int(where, "shaft", sec.get("shaft", 0))
    if shaft < 0:
        raise ValueError(f"{where}.shaft: must be a non-negative integer, got {shaft}")
    if "speed_ratio" in sec:
        r = _num(where, "speed_ratio", sec["speed_ratio"])
        if shaft in ratios and ratios[shaft][0] != r:
            raise ValueError(f"{where}.speed_ratio: shaft {shaft} already has speed_ratio {ratios[shaft][0]!r} "
                             f"(from {ratios[shaft][1]}), got {r!r}")
        ratios.setdefault(shaft, (r, where))
    mat = material(where, sec["material"]) if "material" in sec else None
    defaults = _props(where, sec)
    has_n, has_el = "n_elements" in sec, "elements" in sec
    if has_n == has_el:
        raise ValueError(f"{where}: give either 'elements' (a list of element tables) or 'n_elements' with "
                         f"'length' (a uniform section)" + (", not both" if has_n else ""))
    if has_n:
        if "length" not in sec:
            raise ValueError(f"{where}: missing required key 'length' (total length split into n_elements)")
        n = _int(where, "n_elements", sec["n_elements"])
        if n < 1:
            raise ValueError(f"{where}.n_elements: must be at least 1, got {n}")
        check_memory(f"{where}.n_elements = {n}", 4 * (n + 1), "model")     # before building n elements
        length = _num(where, "length", sec["length"])
        if not (math.isfinite(length) and length > 0):
            raise ValueError(f"{where}.length: must be positive and finite, got {length!r}")
        if "outer_diameter" not in defaults:
            raise ValueError(f"{where}: missing required key 'outer_diameter'")
        if mat is None:
            raise ValueError(f"{where}: missing required key 'material'")
        specs = [dict(L=length / n, material=mat, **defaults) for _ in range(n)]
        wheres = [f"{where} (element {j})" for j in range(n)]
    else:
        if "length" in sec:
            raise ValueError(f"{where}.length: only with 'n_elements'; give each element's 'L' in 'elements'")
        els = sec["elements"]
        if not isinstance(els, list) or not els or not all(isinstance(e, dict) for e in els):
            raise ValueError(f"{where}.elements: expected a non-empty array of tables, got {_typename(els)} "
                             f"{_show(els)}")
        specs, wheres = [], []
        for j, e in enumerate(els):
            we = f"{where}.elements[{j}]"
            _check_keys(we, e, _ELEMENT_KEYS, required=("L",))
            spec = dict(defaults)
            spec.update(_props(we, e))
            spec["L"] = _num(we, "L", e["L"])
            spec["material"] = material(we, e["material"]) if "material" in e else mat
            if spec["material"] is None:
                raise ValueError(f"{we}: missing required key 'material' (set it on the element or the section)")
            if "outer_diameter" not in spec:
                raise ValueError(f"{we}: missing required key 'outer_diameter' (set it on the element or the "
                                 f"section)")
            if "n" in e:
                spec["n"] = _node(we, "n", e["n"])
            specs.append(spec)
            wheres.append(we)
    if "start_node" in sec:
        specs[0].setdefault("n", _node(where, "start_node", sec["start_node"]))
    return [_construct(w, ShaftElement, shaft=shaft, **s) for w, s in zip(wheres, specs)], wheres


def _disk(where, t, material):
    _check_keys(where, t, _DISK_KEYS, required=("node",))
    node = _node(where, "node", t["node"])
    name = _str(where, "name", t.get("name", ""))
    inertia = [k for k in _DISK_INERTIA if k in t]
    geometry = [k for k in _DISK_GEOMETRY if k in t]
    if inertia and geometry:
        raise ValueError(f"{where}: give either the inertias (m, Id, Ip) or the geometry (material, width, "
                         f"outer_diameter, inner_diameter), not both (got {', '.join(inertia + geometry)})")
    if inertia:
        for k in _DISK_INERTIA:
            if k not in t:
                raise ValueError(f"{where}: missing required key {k!r} (a disk by inertia needs m, Id and Ip)")
        return _construct(where, Disk, node=node, name=name, **{k: _num(where, k, t[k]) for k in _DISK_INERTIA})
    for k in ("material", "width", "outer_diameter"):
        if k not in t:
            raise ValueError(f"{where}: missing required key {k!r} (a disk needs either m, Id, Ip or material, "
                             f"width, outer_diameter)")
    mat = material(where, t["material"])
    geo = {k: _num(where, k, t[k]) for k in ("width", "outer_diameter", "inner_diameter") if k in t}
    return _construct(where, Disk.from_geometry, node=node, material=mat, name=name, **geo)


def _bearing(where, t, speed_unit):
    _check_keys(where, t, _BEARING_KEYS, required=("node", "kxx"))
    kw = {"node": _node(where, "node", t["node"])}
    if "node2" in t:
        kw["node2"] = _node(where, "node2", t["node2"])
    kw["name"] = _str(where, "name", t.get("name", ""))
    for k in _COEFFS:
        if k in t:
            kw[k] = _num_or_table(where, k, t[k])
    tabulated = [k for k in _COEFFS if isinstance(kw.get(k), np.ndarray)]
    if "speeds" in t:
        kw["speeds"] = to_rads(_num_array(where, "speeds", t["speeds"]), speed_unit)
    elif tabulated:
        raise ValueError(f"{where}.{tabulated[0]}: a table of values needs 'speeds' (in [units] speed, "
                         f"here {speed_unit!r})")
    if "support" in t:
        ws = f"{where}.support"
        s = _table(ws, t["support"])
        _check_keys(ws, s, _SUPPORT_KEYS, required=("m", "kxx"))
        kw["support"] = _construct(ws, Support, **{k: _num(ws, k, s[k]) for k in _SUPPORT_KEYS if k in s})
    return _construct(where, Bearing, **kw)


def _fixed(v):
    if not isinstance(v, list):
        raise ValueError(f"fixed: expected an array of [node, dof] pairs, got {_typename(v)} {_show(v)}")
    out = []
    for i, f in enumerate(v):
        w = f"fixed[{i}]"
        if not (isinstance(f, list) and len(f) == 2):
            raise ValueError(f"{w}: expected a [node, dof] pair such as [0, \"x\"], got {_show(f)}")
        node = _fixed_node(w, f[0])
        dof = f[1]
        if not isinstance(dof, str) or dof not in _DOFS:
            raise ValueError(f"{w}: unknown DOF {_show(dof)}; use one of {', '.join(map(repr, _DOFS))}")
        out.append((node, dof))
    return out


def _fixed_node(where, v):
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ValueError(f"{where}: the node must be a non-negative integer, got {_typename(v)} {_show(v)}")
    return v

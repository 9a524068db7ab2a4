"""The TOML format of uncertain parameters (``rotorjax montecarlo MODEL --spec uncertain.toml``).

Every uncertain parameter is a multiplicative factor on nominal values of the model, of mean 1 (the way
tolerances are quoted); see ``docs/uq.md`` for the format and ``examples/compressor_uncertain.toml``.
"""
from __future__ import annotations

import tomllib

import numpy as np
import jax.numpy as jnp

from ..analysis.linear.campbell import campbell
from .distributions import LogNormal, Normal, TruncatedNormal, Uniform

__all__ = ["UncertainSpec", "load_spec", "spec_from_dict"]

_TARGETS = {"bearing": ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"), "disk": ("m", "Id", "Ip"),
            "shaft": ("outer_diameter", "inner_diameter", "E", "G", "rho", "L", "added_mass")}
_DISTS = ("lognormal", "normal", "truncnormal", "uniform")
_ANALYSIS_KEYS = {"speeds", "unit", "modes", "basis", "method", "seed", "log_dec_min", "batch_size",
                  "chunk_size"}


class UncertainSpec:
    """Parsed spec: ``distributions`` (dict name -> Distribution of the factor), ``parameters`` (the
    target of each), ``analysis`` settings, and :meth:`function` (``fn(params)`` for one sample)."""

    def __init__(self, parameters, analysis):
        self.parameters = parameters
        self.analysis = analysis
        self.distributions = {p["name"]: p["dist"] for p in parameters}

    def apply(self, rotor, params):
        """The rotor with every factor applied (traceable)."""
        for p in self.parameters:
            f = params[p["name"]]
            t, idx = p["target"], p["index"]
            if t == "bearing":
                rotor = rotor.with_bearing(idx, **{k: _bearing_value(rotor, idx, k) * f for k in p["fields"]})
            elif t == "disk":
                changes = {}
                for k in p["fields"]:
                    v = getattr(rotor.disks, k)
                    changes[k] = v.at[idx].multiply(f) if idx is not None else v * f
                rotor = rotor.with_disks(**changes)
            else:
                changes = {}
                for k in p["fields"]:
                    v = getattr(rotor.shaft, k)
                    changes[k] = v * f if idx is None else v.at[jnp.asarray(idx)].multiply(f)
                rotor = rotor.with_shaft(**changes)
        return rotor

    def function(self, rotor, speeds, n_modes, basis=None):
        """``fn(params) -> {'wd', 'log_dec'}`` (each ``(n_speeds, n_modes)``): the Campbell diagram of a sample."""

        def fn(params):
            res = campbell(self.apply(rotor, params), speeds, n_modes, basis=basis)
            return {"wd": res.wd, "log_dec": res.log_dec}
        return fn


def _bearing_value(rotor, i, field):
    """Nominal coefficient ``field`` of bearing ``i`` (its unpadded table, or the constant)."""
    return rotor.bearings.row(i)[field]


def _err(where, msg):
    return ValueError(f"{where}: {msg}")


def spec_from_dict(data, rotor=None, source="spec"):
    """An :class:`UncertainSpec` from the parsed TOML table (checked against ``rotor`` when given)."""
    if not isinstance(data, dict):
        raise _err(source, "expected a table")
    unknown = set(data) - {"analysis", "parameter"}
    if unknown:
        raise _err(source, f"unknown key(s) {sorted(unknown)}; expected [analysis] and [[parameter]]")
    analysis = dict(data.get("analysis", {}))
    bad = set(analysis) - _ANALYSIS_KEYS
    if bad:
        raise _err(f"{source} [analysis]", f"unknown key(s) {sorted(bad)}; allowed {sorted(_ANALYSIS_KEYS)}")
    params = data.get("parameter", [])
    if not params:
        raise _err(source, "no [[parameter]] given")
    out, names = [], set()
    for i, t in enumerate(params):
        where = f"{source} parameter[{i}]"
        target = t.get("target")
        if target not in _TARGETS:
            raise _err(where, f"target must be one of {sorted(_TARGETS)}, got {target!r}")
        fields = t.get("fields", [t["field"]] if "field" in t else None)
        if not fields:
            raise _err(where, "give field = NAME or fields = [NAMES]")
        for f in fields:
            if f not in _TARGETS[target]:
                raise _err(where, f"field {f!r} is not a {target} field; use one of {_TARGETS[target]}")
        idx = t.get("index")
        if target == "bearing" and not isinstance(idx, int):
            raise _err(where, f"a bearing parameter needs an integer index, got {idx!r}")
        if rotor is not None and target == "bearing" and not 0 <= idx < rotor.n_bearings:
            raise _err(where, f"bearing {idx} does not exist (the model has {rotor.n_bearings})")
        if rotor is not None and target == "disk" and idx is not None and not 0 <= idx < rotor.disks.m.shape[0]:
            raise _err(where, f"disk {idx} does not exist (the model has {rotor.disks.m.shape[0]})")
        name = t.get("name", f"{target}{'' if idx is None else idx}.{'+'.join(fields)}")
        if name in names:
            raise _err(where, f"duplicate name {name!r}")
        names.add(name)
        kind = t.get("distribution", "lognormal")
        try:
            if kind == "lognormal":
                dist = LogNormal(1.0, float(t["cov"]))
            elif kind == "normal":
                dist = Normal(1.0, float(t["cov"]))
            elif kind == "truncnormal":
                dist = TruncatedNormal(1.0, float(t["cov"]), float(t.get("low", 0.0)),
                                       float(t.get("high", np.inf)))
            elif kind == "uniform":
                dist = Uniform(float(t["low"]), float(t["high"]))
            else:
                raise _err(where, f"distribution must be one of {_DISTS}, got {kind!r}")
        except KeyError as e:
            raise _err(where, f"distribution {kind!r} needs {e.args[0]!r}") from None
        except ValueError as e:
            raise _err(where, str(e)) from None
        out.append(dict(name=name, target=target, index=idx, fields=tuple(fields), dist=dist))
    return UncertainSpec(out, analysis)


def load_spec(path, rotor=None):
    """Read an uncertain-parameter spec from a TOML file."""
    with open(path, "rb") as f:
        try:
            data = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{path}: invalid TOML: {e}") from None
    return spec_from_dict(data, rotor, source=str(path))

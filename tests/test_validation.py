"""Bad input gives a clear ValueError naming the field and value, raised when the model is built."""
import numpy as np
import pytest

import rotorjax as rj

from helpers import STEEL, compressor


def el(**kw):
    args = dict(L=0.25, outer_diameter=0.05, material=STEEL)
    args.update(kw)
    return rj.ShaftElement(**args)


@pytest.mark.parametrize("kw, match", [
    (dict(L=0.0), r"ShaftElement\.L: must be positive, got 0\.0"),
    (dict(L=-1.0), r"ShaftElement\.L: must be positive, got -1\.0"),
    (dict(outer_diameter=0.0), r"ShaftElement\.outer_diameter: must be positive"),
    (dict(inner_diameter=0.05), r"ShaftElement\.inner_diameter: must be below outer_diameter \(0\.05\), got 0\.05"),
    (dict(inner_diameter=-0.01), r"ShaftElement\.inner_diameter: must be non-negative"),
    (dict(L=float("nan")), r"ShaftElement\.L: must be finite, got nan"),
    (dict(outer_diameter=float("inf")), r"ShaftElement\.outer_diameter: must be finite, got inf"),
    (dict(material="steel"), r"ShaftElement\.material: expected a Material"),
    (dict(eta_v=-1e-4), r"ShaftElement\.eta_v: must be non-negative"),
])
def test_shaft_element_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        el(**kw)


@pytest.mark.parametrize("kw, match", [
    (dict(E=0.0, rho=7800.0), r"Material\.E: must be positive, got 0\.0"),
    (dict(E=2e11, rho=-1.0), r"Material\.rho: must be positive, got -1\.0"),
    (dict(E=2e11, rho=7800.0, nu=0.5), r"Material\.nu: Poisson ratio must lie in \(-1, 0\.5\), got 0\.5"),
    (dict(E=2e11, rho=7800.0, nu=-1.2), r"Material\.nu: .* got -1\.2"),
    (dict(E=2e11, rho=7800.0, G=6e10), r"Material\.G: .*implies Poisson ratio 0\.6667"),
    (dict(E=2e11, rho=7800.0, G=8e10, nu=0.3), r"Material\.G: G=80000000000\.0 disagrees"),
    (dict(E=float("nan"), rho=7800.0), r"Material\.E: must be finite"),
])
def test_material_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        rj.Material(**kw)


def test_nodes_that_do_not_exist():
    els = [el() for _ in range(3)]
    with pytest.raises(ValueError, match=r"Rotor\.disks\[0\]: node 7 does not exist \(the model has nodes 0\.\.3\)"):
        rj.Rotor(els, disks=[rj.Disk(7, 1.0, 0.1, 0.2)])
    with pytest.raises(ValueError, match=r"Rotor\.bearings\[1\]: node 4 does not exist"):
        rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(4, kxx=1e6)])
    with pytest.raises(ValueError, match=r"Rotor\.bearings\[0\]\.node2: node 9 does not exist"):
        rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e6, node2=9)])
    with pytest.raises(ValueError, match=r"Rotor\.fixed: unknown DOF 'z'"):
        rj.Rotor(els, fixed=[(0, "z")])
    with pytest.raises(ValueError, match=r"Disk\.node: must be a non-negative integer, got -1"):
        rj.Disk(-1, 1.0, 0.1, 0.2)
    with pytest.raises(ValueError, match=r"dof_index: node 5 does not exist"):
        rj.Rotor(els).dof_index(5, "x")


def test_bearing_table_errors():
    with pytest.raises(ValueError, match=r"Bearing\.speeds: must be strictly increasing, got \[100\.0, 50\.0\]"):
        rj.Bearing(0, kxx=[1e6, 2e6], speeds=[100.0, 50.0])
    with pytest.raises(ValueError, match=r"Bearing\.cxx: table has 3 values but speeds has 2"):
        rj.Bearing(0, kxx=[1e6, 2e6], cxx=[1.0, 2.0, 3.0], speeds=[50.0, 100.0])
    with pytest.raises(ValueError, match=r"Bearing\.kxx: a table of 2 values needs Bearing\.speeds"):
        rj.Bearing(0, kxx=[1e6, 2e6])
    with pytest.raises(ValueError, match=r"Bearing\.kxy: must be finite, got nan"):
        rj.Bearing(0, kxx=1e6, kxy=float("nan"))
    with pytest.raises(ValueError, match=r"Bearing\.speeds: must be non-negative"):
        rj.Bearing(0, kxx=[1e6, 2e6], speeds=[-1.0, 100.0])
    with pytest.raises(ValueError, match=r"Bearing\.node2: must differ from node \(2\)"):
        rj.Bearing(2, kxx=1e6, node2=2)


def test_speed_errors():
    r = compressor(6)
    with pytest.raises(ValueError, match=r"campbell\.speeds: must be non-negative, got min -10\.0"):
        rj.campbell(r, np.array([-10.0, 0.0, 10.0]))
    with pytest.raises(ValueError, match=r"campbell\.speeds: must be finite"):
        rj.campbell(r, np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match=r"modal\.speed: must be non-negative, got -5\.0"):
        rj.modal(r, -5.0)
    with pytest.raises(ValueError, match=r"modal\.speed: must be finite, got nan"):
        rj.modal(r, float("nan"))
    with pytest.raises(ValueError, match=r"Rotor\.speed_ratios: a speed ratio of zero is not allowed"):
        rj.Rotor([el(), el(shaft=1)], speed_ratios=[1.0, 0.0])


def test_disconnected_shaft_and_massless_state_space():
    with pytest.raises(ValueError, match=r"shaft 0 is not one connected chain"):
        rj.Rotor([el(n=0), el(n=2)])
    r = rj.Rotor([el(inertia=False), el()], bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(2, kxx=1e6)])
    with pytest.raises(ValueError, match=r"mass matrix: generalised coordinates \[0, 1, 2, 3\] carry no mass"):
        rj.modal(r, 0.0)


def test_float64_policy_refuses_float32():
    import jax
    jax.config.update("jax_enable_x64", False)
    try:
        with pytest.raises(RuntimeError, match="rotorjax needs float64"):
            rj.modal(compressor(6), 0.0)
    finally:
        jax.config.update("jax_enable_x64", True)

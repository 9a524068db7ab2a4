"""Tests of the TOML model format (rotorjax.io)."""
import pathlib
import re

import jax
import numpy as np
import pytest

import rotorjax as rj
from rotorjax.io import load_model, loads_model, model_from_dict
from rotorjax.model.bearing import bearing_coefficients

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
DOCS = ROOT / "docs" / "model_format.md"
RPM = 2 * np.pi / 60


_assemble = jax.jit(rj.assemble)      # one compilation per topology, reused across speeds and rotors


def assert_same_rotor(r1, r2, speeds=None):
    """Same topology and the same numbers (every pytree leaf to 1e-12 relative); with ``speeds``,
    also the same assembled M, K, C, G at those speeds (to 1e-12 relative to the largest entry)."""
    assert r1.n_nodes == r2.n_nodes
    assert r1.n_dof == r2.n_dof
    assert r1.n_elements == r2.n_elements
    assert r1.topology == r2.topology
    l1, t1 = jax.tree_util.tree_flatten(r1)
    l2, t2 = jax.tree_util.tree_flatten(r2)
    assert t1 == t2
    for a, b in zip(l1, l2):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-12, atol=0)
    for s in speeds or ():
        a, b = _assemble(r1, s), _assemble(r2, s)
        for k in ("M", "K", "C", "G"):
            A, B = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
            scale = max(np.abs(B).max(), 1e-300)
            assert np.abs(A - B).max() <= 1e-12 * scale, (k, s)


# ------------------------------------------------------------------ examples vs Python
def test_compressor_example_matches_python():
    steel = rj.Material(E=211e9, rho=7810.0, nu=0.3, name="steel")
    elements = [rj.ShaftElement(0.25, 0.05, material=steel) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, steel, 0.07, 0.28, 0.05, name="impeller 1"),
             rj.Disk.from_geometry(4, steel, 0.07, 0.35, 0.05, name="impeller 2")]
    bearings = [rj.Bearing(n, kxx=1e6, kyy=8e5, cxx=50.0, cyy=50.0, name=name)
                for n, name in ((0, "drive end"), (6, "non-drive end"))]
    ref = rj.Rotor(elements, disks, bearings)
    rotor = load_model(EXAMPLES / "compressor.toml")
    assert rotor.n_nodes == 7 and rotor.n_dof == 28
    np.testing.assert_allclose(rotor.nodes_pos, np.linspace(0, 1.5, 7), rtol=0, atol=1e-12)
    assert_same_rotor(rotor, ref, speeds=(0.0, 150.0, 700.0))
    assert rotor.names[0] == ("impeller 1", "impeller 2")


def test_ozguven_ozkan_example_matches_python():
    steel = rj.Material(E=2.068e11, G=7.9538e10, rho=7833.0)
    elements = [rj.ShaftElement(1.27 / 8, 0.1016, material=steel, eta_v=0.0002) for _ in range(8)]
    bearings = [rj.Bearing(n, kxx=1.7513e7, kyy=1.7513e7, cxx=1.7513e3, cyy=1.7513e3) for n in (0, 8)]
    ref = rj.Rotor(elements, bearings=bearings)
    rotor = load_model(EXAMPLES / "ozguven_ozkan.toml")
    assert rotor.n_nodes == 9 and rotor.n_dof == 36
    np.testing.assert_allclose(np.asarray(rotor.shaft.eta_v), 0.0002)
    assert_same_rotor(rotor, ref, speeds=(0.0, 150.0, 700.0))


def test_tabulated_example_matches_python_and_converts_rpm():
    steel = rj.Material(E=2.1e11, rho=7850.0, nu=0.3)
    Ls = [0.15, 0.25, 0.10, 0.25, 0.15]
    ds = [0.04, 0.04, 0.06, 0.04, 0.04]
    elements = [rj.ShaftElement(L, d, material=steel) for L, d in zip(Ls, ds)]
    sp = np.array([2400.0, 6000.0, 9600.0]) * RPM
    common = dict(speeds=sp, kxx=[4.0e6, 6.0e6, 8.0e6], kxy=[2.0e5, 8.0e5, 1.6e6], kyx=[-4.0e5, -1.2e6, -2.2e6],
                  kyy=[6.0e6, 8.0e6, 1.0e7], cxx=[6.0e3, 4.8e3, 3.9e3], cyy=[7.5e3, 6.0e3, 4.9e3])
    bearings = [rj.Bearing(1, cxy=[3.0e2, 2.4e2, 1.8e2], cyx=[3.0e2, 2.4e2, 1.8e2], name="inboard", **common),
                rj.Bearing(4, support=rj.Support(m=25.0, kxx=2.0e7, kyy=3.0e7, cxx=2.0e3), name="outboard",
                           **common)]
    ref = rj.Rotor(elements, [rj.Disk(3, 20.0, 0.12, 0.22)], bearings)
    rotor = load_model(EXAMPLES / "tabulated_bearings.toml")
    assert rotor.n_nodes == 6 and rotor.n_dof == 6 * 4 + 2       # + the pedestal's x, y
    assert rotor.topology.n_supports == 1
    # the rpm table is stored in rad/s
    stored = np.asarray(rotor.bearings.row(0)["speeds"])
    np.testing.assert_allclose(stored, [251.32741228718345, 628.3185307179587, 1005.3096491487338], rtol=1e-15)
    # interpolation at a tabulated speed and halfway between two
    K, C = bearing_coefficients(rotor.bearings.row(0), 6000.0 * RPM)
    np.testing.assert_allclose(np.asarray(K), [[6.0e6, 8.0e5], [-1.2e6, 8.0e6]], rtol=1e-12)
    np.testing.assert_allclose(np.asarray(C), [[4.8e3, 2.4e2], [2.4e2, 6.0e3]], rtol=1e-12)
    K, _ = bearing_coefficients(rotor.bearings.row(0), 4200.0 * RPM)
    assert float(K[0, 0]) == pytest.approx(5.0e6, rel=1e-12)
    assert_same_rotor(rotor, ref, speeds=(0.0, 3000 * RPM, 7800 * RPM, 12000 * RPM))


@pytest.mark.parametrize("unit, factor", [("rpm", RPM), ("Hz", 2 * np.pi), ("rad/s", 1.0), ("RPM", RPM)])
def test_speed_units(unit, factor):
    text = f"""
[units]
speed = "{unit}"
[[materials]]
name = "s"
E = 2e11
rho = 7800
[[shaft]]
material = "s"
n_elements = 2
length = 1.0
outer_diameter = 0.05
[[bearings]]
node = 0
speeds = [10.0, 20.0]
kxx = [1e6, 2e6]
"""
    r = loads_model(text)
    np.testing.assert_allclose(np.asarray(r.bearings.row(0)["speeds"]), np.array([10.0, 20.0]) * factor, rtol=1e-15)


def test_default_speed_unit_is_rad_per_s():
    r = loads_model(MINIMAL + "[[bearings]]\nnode = 0\nspeeds = [1.0, 2.0]\nkxx = [1e6, 2e6]\n")
    np.testing.assert_array_equal(np.asarray(r.bearings.row(0)["speeds"]), [1.0, 2.0])


def _doc_block(marker, lang):
    text = DOCS.read_text()
    m = re.search(rf"<!-- {marker} -->\n```{lang}\n(.*?)```", text, re.S)
    assert m, f"block {marker} not found in {DOCS}"
    return m.group(1)


def test_docs_full_example_matches_its_python_version():
    rotor = loads_model(_doc_block("full-example", "toml"))
    ns = {}
    exec(_doc_block("full-example-python", "python"), ns)
    ref = ns["rotor"]
    assert rotor.n_shafts == 2 and rotor.n_nodes == 8
    assert rotor.n_dof == 8 * 4 + 2 - 2            # pedestal adds 2, two fixed DOFs
    np.testing.assert_array_equal(np.asarray(rotor.speed_ratios), [1.0, -1.5])
    assert rotor.topology.bearing_nodes[2] == (2, 6, -1)
    assert_same_rotor(rotor, ref)         # every number and the topology: the same matrices follow


def test_load_and_loads_agree_and_accept_str_path():
    p = EXAMPLES / "compressor.toml"
    assert_same_rotor(load_model(str(p)), loads_model(p.read_text()), speeds=None)


def test_model_from_dict():
    import tomllib
    data = tomllib.loads((EXAMPLES / "ozguven_ozkan.toml").read_text())
    assert_same_rotor(model_from_dict(data), load_model(EXAMPLES / "ozguven_ozkan.toml"), speeds=None)


def test_uniform_section_equals_explicit_elements():
    a = loads_model(MINIMAL)
    b = loads_model(MINIMAL.replace("n_elements = 2\nlength = 1.0\n",
                                    "elements = [{ L = 0.5 }, { L = 0.5 }]\n"))
    c = loads_model(MINIMAL.replace("n_elements = 2\nlength = 1.0\n", "")
                    + "[[shaft.elements]]\nL = 0.5\n[[shaft.elements]]\nL = 0.5\n")
    assert_same_rotor(a, b)
    assert_same_rotor(a, c)


def test_element_overrides_and_switches():
    text = """
[[materials]]
name = "a"
E = 2e11
rho = 7800
[[materials]]
name = "b"
E = 1e11
rho = 4000
nu = 0.33
[[shaft]]
material = "a"
outer_diameter = 0.05
shear = false
torque = 50.0
elements = [
  { L = 0.3 },
  { L = 0.2, material = "b", inner_diameter = 0.01, shear = true, gyroscopic = false, rotary_inertia = false, added_mass = 1.5, axial_force = -200.0, eta_v = 1e-4, eta_h = 0.01 },
]
[[shaft]]
shaft = 1
start_node = 3
material = "a"
outer_diameter = 0.04
n_elements = 1
length = 0.1
"""
    r = loads_model(text)
    a = rj.Material(2e11, 7800)
    b = rj.Material(1e11, 4000, nu=0.33)
    ref = rj.Rotor([rj.ShaftElement(0.3, 0.05, material=a, shear=False, torque=50.0),
                    rj.ShaftElement(0.2, 0.05, 0.01, b, shear=True, gyroscopic=False, rotary_inertia=False,
                                    added_mass=1.5, axial_force=-200.0, torque=50.0, eta_v=1e-4, eta_h=0.01),
                    rj.ShaftElement(0.1, 0.04, material=a, n=3, shaft=1)])
    assert r.n_nodes == 5
    assert_same_rotor(r, ref)


def test_point_mass_nodal_magnetic_fixed():
    text = """fixed = [[2, "x"], [2, "alpha"]]
""" + MINIMAL + """
[[point_masses]]
node = 1
m = 3.0
[[nodal]]
node = 0
M = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0.1, 0], [0, 0, 0, 0.1]]
[[magnetic_pull]]
node = 1
k_m = -2e5
offset = 0.02
rim_length = 0.3
"""
    r = loads_model(text)
    mat = rj.Material(2e11, 7800)
    ref = rj.Rotor([rj.ShaftElement(0.5, 0.05, material=mat) for _ in range(2)],
                   nodal=[rj.point_mass(1, 3.0), rj.NodalElement(0, M=np.diag([0, 0, 0.1, 0.1])),
                          rj.magnetic_pull(1, -2e5, 0.02, 0.3)],
                   fixed=[(2, "x"), (2, "alpha")])
    assert r.n_dof == 12 - 2
    assert_same_rotor(r, ref, speeds=None)


# ------------------------------------------------------------------ errors
MINIMAL = """
[[materials]]
name = "steel"
E = 2e11
rho = 7800
[[shaft]]
material = "steel"
n_elements = 2
length = 1.0
outer_diameter = 0.05
"""
BEARING = "[[bearings]]\nnode = 0\nkxx = 1e6\n"


def _err(text, match):
    with pytest.raises(ValueError, match=match):
        loads_model(text)


@pytest.mark.parametrize("text, match", [
    # unknown keys, everywhere
    (MINIMAL + BEARING + "[[bearings]]\nnode = 2\nkxz = 1e6\n", r"bearings\[1\]: unknown key 'kxz' \(allowed: .*kxx"),
    ("bearing = 1\n" + MINIMAL, r"top level: unknown key 'bearing'.*did you mean 'bearings'"),
    (MINIMAL.replace("rho = 7800", "rho = 7800\nrhoo = 1"), r"materials\[0\]: unknown key 'rhoo'"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\ndiameter = 0.05"), r"shaft\[0\]: unknown key 'diameter'"),
    (MINIMAL.replace("n_elements = 2\nlength = 1.0\n", "elements = [{ L = 1.0, Length = 2 }]\n"),
     r"shaft\[0\]\.elements\[0\]: unknown key 'Length'"),
    (MINIMAL + "[[disks]]\nnode = 1\nm = 1\nId = 1\nIp = 1\nmass = 3\n", r"disks\[0\]: unknown key 'mass'"),
    (MINIMAL + BEARING + "support = { m = 1, kxx = 1e6, kxy = 1 }\n", r"bearings\[0\]\.support: unknown key 'kxy'"),
    ("[units]\nspeeds = 'rpm'\n" + MINIMAL, r"units: unknown key 'speeds'"),
    (MINIMAL + "[[point_masses]]\nnode = 1\nm = 1\nJ = 2\n", r"point_masses\[0\]: unknown key 'J'"),
    (MINIMAL + "[[nodal]]\nnode = 1\nD = 1\n", r"nodal\[0\]: unknown key 'D'"),
    (MINIMAL + "[[magnetic_pull]]\nnode = 1\nk_m = 1\noffset = 0\nrim_length = 1\nl = 2\n",
     r"magnetic_pull\[0\]: unknown key 'l'"),
    # missing required fields
    (MINIMAL + "[[bearings]]\nnode = 0\n", r"bearings\[0\]: missing required key 'kxx'"),
    (MINIMAL + "[[bearings]]\nkxx = 1e6\n", r"bearings\[0\]: missing required key 'node'"),
    (MINIMAL.replace("E = 2e11\n", ""), r"materials\[0\]: missing required key 'E'"),
    (MINIMAL.replace("name = \"steel\"\n", ""), r"materials\[0\]: missing required key 'name'"),
    (MINIMAL.replace("outer_diameter = 0.05", ""), r"shaft\[0\]: missing required key 'outer_diameter'"),
    (MINIMAL.replace("length = 1.0\n", ""), r"shaft\[0\]: missing required key 'length'"),
    (MINIMAL.replace("n_elements = 2\nlength = 1.0\n", ""), r"shaft\[0\]: give either 'elements'.*'n_elements'"),
    (MINIMAL.replace("length = 1.0\n", "elements = [{ L = 1.0 }]\n"), r"shaft\[0\]: .*not both"),
    (MINIMAL.replace("n_elements = 2\nlength = 1.0\n", "elements = [{ L = 1.0 }, { outer_diameter = 0.1 }]\n"),
     r"shaft\[0\]\.elements\[1\]: missing required key 'L'"),
    (MINIMAL.replace('material = "steel"\n', "", 1).replace('material = "steel"\n', ""),
     r"shaft\[0\]: missing required key 'material'"),
    (MINIMAL + "[[disks]]\nnode = 1\nmaterial = 'steel'\nouter_diameter = 0.2\n",
     r"disks\[0\]: missing required key 'width'"),
    (MINIMAL + "[[disks]]\nnode = 1\nm = 1\nIp = 1\n", r"disks\[0\]: missing required key 'Id'"),
    (MINIMAL + "[[point_masses]]\nnode = 1\n", r"point_masses\[0\]: missing required key 'm'"),
    (MINIMAL + "[[magnetic_pull]]\nnode = 1\nk_m = 1\noffset = 0\n",
     r"magnetic_pull\[0\]: missing required key 'rim_length'"),
    (MINIMAL + BEARING + "support = { kxx = 1e6 }\n", r"bearings\[0\]\.support: missing required key 'm'"),
    (MINIMAL + "[[nodal]]\nnode = 1\n", r"nodal\[0\]: give at least one of 'K', 'C', 'M'"),
    ("[[materials]]\nname = 's'\nE = 1\nrho = 1\n", r"top level: missing required key 'shaft'"),
    # unknown materials
    (MINIMAL.replace('material = "steel"', 'material = "stel"'),
     r"shaft\[0\]\.material: unknown material 'stel' \(defined in \[\[materials\]\]: 'steel'\)"),
    (MINIMAL.replace("n_elements = 2\nlength = 1.0\n", "elements = [{ L = 1.0, material = 'iron' }]\n"),
     r"shaft\[0\]\.elements\[0\]\.material: unknown material 'iron'"),
    (MINIMAL + "[[disks]]\nnode = 1\nmaterial = 'alu'\nwidth = 0.1\nouter_diameter = 0.2\n",
     r"disks\[0\]\.material: unknown material 'alu'"),
    (MINIMAL + "[[materials]]\nname = 'steel'\nE = 1e11\nrho = 1\n", r"materials\[1\]\.name: material 'steel' is defined twice"),
    # wrong types
    (MINIMAL + "[[bearings]]\nnode = 0\nkxx = '1e6'\n", r"bearings\[0\]\.kxx: expected a number .*got string '1e6'"),
    (MINIMAL + "[[bearings]]\nnode = 'zero'\nkxx = 1e6\n", r"bearings\[0\]\.node: expected an integer, got string"),
    (MINIMAL + "[[bearings]]\nnode = 1.0\nkxx = 1e6\n", r"bearings\[0\]\.node: expected an integer, got number"),
    (MINIMAL + "[[bearings]]\nnode = -1\nkxx = 1e6\n", r"bearings\[0\]\.node: a node number must be non-negative"),
    (MINIMAL + BEARING + "speeds = '0:100'\n", r"bearings\[0\]\.speeds: expected a non-empty array of numbers"),
    (MINIMAL + "[[bearings]]\nnode = 0\nkxx = [1e6, 'a']\nspeeds = [1, 2]\n", r"bearings\[0\]\.kxx: expected a number"),
    (MINIMAL + BEARING + "support = 3\n", r"bearings\[0\]\.support: expected a table, got number"),
    (MINIMAL.replace("n_elements = 2", "n_elements = 2.5"), r"shaft\[0\]\.n_elements: expected an integer"),
    (MINIMAL.replace("n_elements = 2", "n_elements = 0"), r"shaft\[0\]\.n_elements: must be at least 1"),
    (MINIMAL.replace("length = 1.0", "length = -1.0"), r"shaft\[0\]\.length: must be positive"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\nshear = 'yes'"), r"shaft\[0\]\.shear: expected true or false"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\nshear = 1"), r"shaft\[0\]\.shear: expected true or false"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\neta_v = true"), r"shaft\[0\]\.eta_v: expected a number, got boolean"),
    (MINIMAL.replace("E = 2e11", "E = '2e11'"), r"materials\[0\]\.E: expected a number, got string"),
    (MINIMAL.replace('name = "steel"', "name = 3"), r"materials\[0\]\.name: expected a string"),
    (MINIMAL + "[[nodal]]\nnode = 1\nK = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n", r"nodal\[0\]\.K: expected a 4x4 array"),
    (MINIMAL.replace("[[materials]]", "[materials]", 1), r"materials: expected an array of tables, write \[\[materials\]\]"),
    (MINIMAL + "fixed = [[0, 'x']]\n", r"shaft\[0\]: unknown key 'fixed'.*top-level keys must come before"),
    ("disks = 3\n" + MINIMAL, r"disks: expected an array of tables"),
    ("fixed = [[0, 'z']]\n" + MINIMAL, r"fixed\[0\]: unknown DOF 'z'"),
    ("fixed = [0, 'x']\n" + MINIMAL, r"fixed\[0\]: expected a \[node, dof\] pair"),
    ("fixed = [['0', 'x']]\n" + MINIMAL, r"fixed\[0\]: the node must be a non-negative integer"),
    ("fixed = 'x'\n" + MINIMAL, r"fixed: expected an array of \[node, dof\] pairs"),
    ("name = 1\n" + MINIMAL, r"top level\.name: expected a string"),
    ("[units]\nspeed = 'rps'\n" + MINIMAL, r"units\.speed: unknown speed unit 'rps'"),
    ("[units]\nlength = 'mm'\n" + MINIMAL, r"units\.length: lengths are always SI metres"),
    # the constructors' own checks, with the table in front
    (MINIMAL + "[[bearings]]\nnode = 0\nkxx = [1e6, 2e6]\nspeeds = [1, 2, 3]\n",
     r"bearings\[0\]: Bearing\.kxx: table has 2 values but speeds has 3"),
    (MINIMAL + "[[bearings]]\nnode = 0\nkxx = [1e6, 2e6]\n", r"bearings\[0\]\.kxx: a table of values needs 'speeds'"),
    (MINIMAL + "[[bearings]]\nnode = 0\nkxx = [1e6, 2e6]\nspeeds = [2, 1]\n",
     r"bearings\[0\]: Bearing\.speeds: must be strictly increasing"),
    (MINIMAL + "[[bearings]]\nnode = 0\nnode2 = 1\nkxx = 1\nsupport = { m = 1, kxx = 1 }\n",
     r"bearings\[0\]: Bearing\.support: an inter-shaft bearing"),
    (MINIMAL.replace("E = 2e11", "E = -2e11"), r"materials\[0\]: Material\.E: must be positive"),
    (MINIMAL.replace("E = 2e11", "E = 2e11\nG = 8e10\nnu = 0.1"), r"materials\[0\]: Material\.G: .*disagrees"),
    (MINIMAL.replace("outer_diameter = 0.05", "outer_diameter = 0.05\ninner_diameter = 0.06"),
     r"shaft\[0\] \(element 0\): ShaftElement\.inner_diameter: must be below outer_diameter"),
    (MINIMAL + "[[disks]]\nnode = 1\nm = 1\nId = 1\nIp = 1\nwidth = 0.1\n",
     r"disks\[0\]: give either the inertias .* not both"),
    (MINIMAL + "[[disks]]\nnode = 1\nm = -1\nId = 1\nIp = 1\n", r"disks\[0\]: Disk\.m: must be positive"),
    (MINIMAL + "[[disks]]\nnode = 7\nm = 1\nId = 1\nIp = 1\n", r"^disks\[0\]: node 7 does not exist"),
    (MINIMAL + BEARING + "[[bearings]]\nnode = 1\nnode2 = 5\nkxx = 1\n", r"^bearings\[1\]\.node2: node 5 does not exist"),
    (MINIMAL + "[[point_masses]]\nnode = 1\nm = 1\n[[magnetic_pull]]\nnode = 4\nk_m = 1\noffset = 0\nrim_length = 1\n",
     r"^magnetic_pull\[0\]: node 4 does not exist"),
    ("fixed = [[3, 'x']]\n" + MINIMAL, r"^fixed: node 3 does not exist"),
    (MINIMAL + "[[nodal]]\nnode = 1\nM = [[1, 2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
     r"nodal\[0\]: NodalElement\.M: must be symmetric"),
    (MINIMAL + "[[point_masses]]\nnode = 1\nm = 0\n", r"point_masses\[0\]: point_mass\.m: must be positive"),
    (MINIMAL + "[[magnetic_pull]]\nnode = 1\nk_m = 1\noffset = 0\nrim_length = 0\n",
     r"magnetic_pull\[0\]: magnetic_pull\.rim_length: must be positive"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\nspeed_ratio = 1.0")
     + "[[shaft]]\nmaterial = 'steel'\nn_elements = 1\nlength = 0.5\nouter_diameter = 0.05\nspeed_ratio = 2.0\n",
     r"shaft\[1\]\.speed_ratio: shaft 0 already has speed_ratio 1\.0 \(from shaft\[0\]\), got 2\.0"),
    (MINIMAL.replace("length = 1.0", "length = 1.0\nshaft = 1"), r"^shaft: shaft indices must be 0\.\.1 without gaps"),
    # not TOML at all
    (MINIMAL + "[[bearings]\nnode = 0\n", r"invalid TOML"),
])
def test_errors_name_table_and_key(text, match):
    _err(text, match)


def test_speed_ratios_for_two_shafts():
    text = MINIMAL + ("[[shaft]]\nshaft = 1\nspeed_ratio = -2.0\nmaterial = 'steel'\nn_elements = 1\nlength = 0.5\n"
                      "outer_diameter = 0.04\n")
    r = loads_model(text)
    np.testing.assert_array_equal(np.asarray(r.speed_ratios), [1.0, -2.0])
    assert r.n_nodes == 5


def test_error_from_file_names_the_path(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(MINIMAL + BEARING + "[[bearings]]\nnode = 2\nkxz = 1e6\n")
    with pytest.raises(ValueError, match=re.escape(str(p)) + r": bearings\[1\]: unknown key 'kxz'"):
        load_model(p)
    p.write_text("this is = = not toml")
    with pytest.raises(ValueError, match=re.escape(str(p)) + ": invalid TOML"):
        load_model(p)
    p.write_bytes(b"\xff\xfe bad")
    with pytest.raises(ValueError, match=re.escape(str(p)) + ": not a UTF-8 text file"):
        load_model(p)


def test_missing_file(tmp_path):
    p = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError, match="nope.toml: model file not found"):
        load_model(p)


def test_loads_model_rejects_non_text():
    with pytest.raises(ValueError, match="expected TOML text as a str"):
        loads_model(b"x = 1")


def test_paper004_rig_example_has_the_tables_geometry():
    """examples/paper004_rig.toml reproduces paper 004 Table 4 (node locations, element diameters) and Table 1
    (disk masses and polar moments); its total mass equals the closed-form shaft mass
    rho pi/4 sum(d^2 L) plus the disks (1e-12)."""
    x = np.array([0.001, 0.015, 0.030, 0.051, 0.066, 0.081, 0.096, 0.101, 0.116, 0.133, 0.148, 0.163, 0.178,
                  0.193, 0.208, 0.225, 0.240, 0.255, 0.270, 0.285, 0.300, 0.315, 0.330, 0.341, 0.356, 0.371,
                  0.386, 0.401, 0.406, 0.419, 0.436, 0.451, 0.466, 0.480, 0.490, 0.500])     # Table 4 [m]
    d = np.array([0.010] * 7 + [0.012] * 20 + [0.010] * 8)
    rotor = load_model(EXAMPLES / "paper004_rig.toml")
    assert rotor.n_elements == 35 and rotor.n_nodes == 36
    np.testing.assert_allclose(rotor.nodes_pos, x - x[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.asarray(rotor.shaft.outer_diameter), d, rtol=0, atol=0)
    disks = {n: (float(m), float(ip)) for n, m, ip in zip(rotor.topology.disk_nodes, np.asarray(rotor.disks.m), np.asarray(rotor.disks.Ip))}
    assert disks == {3: (0.5, 0.00041), 18: (0.4, 0.00038), 25: (0.4, 0.00038)}
    M = np.asarray(_assemble(rotor, 0.0).M)
    ix = [rotor.dof_index(n, "x") for n in range(rotor.n_nodes)]
    total = M[np.ix_(ix, ix)].sum()                   # rigid translation: u^T M u
    expect = 7850.0 * np.pi / 4 * np.sum(d**2 * np.diff(x)) + 1.3
    assert total == pytest.approx(expect, rel=1e-12)

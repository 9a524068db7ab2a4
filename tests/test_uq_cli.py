"""`rotorjax montecarlo MODEL --spec uncertain.toml`: the spec format, its errors, the summary table."""
import numpy as np
import pytest

from rotorjax.cli import main
from rotorjax.io import loads_model
from rotorjax.uq.spec import spec_from_dict

MODEL = """
[[materials]]
name = "steel"
E = 211e9
rho = 7810.0
nu = 0.3

[[shaft]]
material = "steel"
n_elements = 2
length = 0.6
outer_diameter = 0.04

[[disks]]
node = 1
m = 8.0
Id = 0.03
Ip = 0.06

[[bearings]]
node = 0
kxx = 2e6
cxx = 100.0

[[bearings]]
node = 2
kxx = 2e6
cxx = 100.0
"""

SPEC = """
[analysis]
speeds = "0:3000:3"
unit = "rpm"
modes = 2
method = "lhs"
log_dec_min = 0.05
batch_size = 8
chunk_size = 16

[[parameter]]
name = "k"
target = "bearing"
index = 0
fields = ["kxx", "kyy"]
cov = 0.2

[[parameter]]
target = "disk"
fields = ["m"]
distribution = "uniform"
low = 0.9
high = 1.1
"""


def test_montecarlo_cli(tmp_path, capsys):
    model, spec = tmp_path / "m.toml", tmp_path / "u.toml"
    model.write_text(MODEL)
    spec.write_text(SPEC)
    out = tmp_path / "mc.npz"
    assert main(["montecarlo", str(model), "--spec", str(spec), "-n", "16", "--no-progress", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "mode 1 wd at 3000 rpm [Hz]" in text and "P(<0.05)" in text and "(no failed samples)" in text
    z = np.load(out)
    assert z["wd"].shape == (16, 3, 2) and z["param_k"].shape == (16,) and np.all(z["result"] == 0)
    # the factor scales the nominal stiffness: the bounce frequency rises with k
    i = np.argsort(z["param_k"])
    assert z["wd"][i[-1], 0, 0] > z["wd"][i[0], 0, 0]


@pytest.mark.parametrize("edit, match", [
    (("target = \"disk\"", "target = \"hub\""), "target must be one of"),
    (("fields = [\"m\"]", "fields = [\"mass\"]"), "field 'mass' is not a disk field"),
    (("index = 0", "index = 5"), "bearing 5 does not exist"),
    (("low = 0.9\n", ""), "needs 'low'"),
])
def test_spec_errors_name_the_field(edit, match):
    import tomllib
    rotor = loads_model(MODEL)
    with pytest.raises(ValueError, match=match):
        spec_from_dict(tomllib.loads(SPEC.replace(*edit)), rotor)

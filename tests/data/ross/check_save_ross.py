"""Round trip ROSS -> rotorjax -> ROSS: load files written by rotorjax.io.save_ross in ROSS 3.1 and
compare ROSS's lateral eigenvalues with the stored reference of the original ROSS model.

    /tmp/rossvenv/bin/python tests/data/ross/check_save_ross.py DIR

``DIR`` holds ``<model>.toml`` files written by ``save_ross(load_ross(original), DIR/<model>.toml)``.
Prints the largest relative eigenvalue difference per model at its first, middle and last speed (a manual check: the tests
cannot run ROSS).
"""
import json
import sys
from pathlib import Path

import numpy as np
import ross as rs

sys.path.insert(0, str(Path(__file__).parent))
from generate import lateral_eigenvalues  # noqa: E402

ref = json.loads((Path(__file__).parent / "reference.json").read_text())
for f in sorted(Path(sys.argv[1]).glob("*.toml")):
    m = ref["models"][f.stem]
    rotor = rs.Rotor.load(f)
    worst = []
    n = len(m["speeds"])
    for i in sorted({0, n // 2, n - 1}):
        w = m["speeds"][i]
        r = np.asarray(m["eigenvalues"][i][0]) + 1j * np.asarray(m["eigenvalues"][i][1])
        r = r[r.imag > 1e-6 * np.abs(r)]
        e = lateral_eigenvalues(rotor, w)
        e = e[e.imag > 1e-6 * np.abs(e)][:r.size]
        worst.append(float(np.max(np.abs(e - r) / np.abs(r))))
    print(f.stem, "max relative eigenvalue difference per speed:", ["%.1e" % x for x in worst])

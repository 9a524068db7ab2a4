"""API 684 peaks of a resonance that lands exactly on a grid point (audit item: it used to be dropped).

The undamped Jeffcott rotor (massless Euler-Bernoulli shaft, pinned ends, disk at midspan) has its only
lateral natural frequency at ``wn = sqrt(48 EI / (L^3 m))`` (closed form); an unbalance sweep whose grid
contains ``wn`` is singular there.  The peak must be reported at ``wn`` with an infinite amplification
factor, the API 617 required margin of an undamped mode below the operating range (``min(16, 17 (1 - 1/(AF - 1.5)))
-> 16 %``) and the
separation margin from the operating range.
"""
import math

import numpy as np

import rotorjax as rj
from rotorjax.analysis.linear.forced import unbalance_response
from rotorjax.analysis.linear.unbalance import Unbalance, peaks

from helpers import STEEL

L, D, M = 1.2, 0.03, 20.0
WN = math.sqrt(48.0 * 211e9 * (math.pi * D**4 / 64) / L**3 / M)


def test_resonance_on_a_grid_point_is_reported_as_a_flagged_peak():
    els = [rj.ShaftElement(L=L / 2, outer_diameter=D, material=STEEL, inertia=False, shear=False) for _ in range(2)]
    rotor = rj.Rotor(els, disks=[rj.Disk(1, m=M, Id=0.1, Ip=0.2)], fixed=[(0, "x"), (0, "y"), (2, "x"), (2, "y")])
    speeds = np.concatenate([np.linspace(0.2 * WN, WN, 41), np.linspace(WN, 2.0 * WN, 41)[1:]])
    res = unbalance_response(rotor, speeds, [Unbalance(node=1, amount=1e-4)])
    k = int(np.argmin(np.abs(speeds - WN)))
    assert bool(np.asarray(res.singular)[k]) and int(np.sum(np.asarray(res.singular))) == 1
    op = (1.3 * WN, 1.6 * WN)
    pk = peaks(res, 1, "x", operating=op)
    assert len(pk) == 1
    p = pk[0]
    assert p.singular and p.index == k
    assert abs(p.speed - WN) <= 1e-12 * WN
    assert p.amplitude == math.inf and p.af == math.inf
    assert abs(p.required - 16.0) <= 1e-12      # API 617: min(16, 17 (1 - 1/(AF - 1.5))) at AF = inf
    assert abs(p.margin - 100.0 * (op[0] - WN) / op[0]) <= 1e-9
    assert p.ok is True          # 23 % margin against 16 % required
    # the same resonance half a grid step off the point: a finite, refined peak at the same speed
    off = speeds + 0.5 * (speeds[1] - speeds[0])
    q = peaks(unbalance_response(rotor, off, [Unbalance(node=1, amount=1e-4)]), 1, "x")
    assert len(q) == 1 and not q[0].singular and abs(q[0].speed - WN) <= 1e-3 * WN

"""Shared model builders for the tests."""
import numpy as np

import rotorjax as rj

STEEL = rj.Material(E=211e9, rho=7810, nu=0.3)


def compressor(n_el=6, kxx=1e6, kyy=8e5, cxx=0.0, kxy=0.0, kyx=0.0, **kw):
    """The 1.5 m x 50 mm shaft with two disks and two bearings, split into ``n_el`` elements."""
    L = 1.5 / n_el
    els = [rj.ShaftElement(L=L, outer_diameter=0.05, material=STEEL, **kw) for _ in range(n_el)]
    n1, n2 = int(round(0.5 / L)), int(round(1.0 / L))
    disks = [rj.Disk.from_geometry(n1, STEEL, 0.07, 0.28, 0.05), rj.Disk.from_geometry(n2, STEEL, 0.07, 0.35, 0.05)]
    brg = [rj.Bearing(0, kxx=kxx, kyy=kyy, cxx=cxx, kxy=kxy, kyx=kyx),
           rj.Bearing(n_el, kxx=kxx, kyy=kyy, cxx=cxx, kxy=kxy, kyx=kyx)]
    return rj.Rotor(els, disks=disks, bearings=brg)


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b) / np.abs(b))


def lines(ax, gid):
    """The Line2D objects of ``ax`` tagged with ``gid``."""
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]

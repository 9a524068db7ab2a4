"""Reliability-based design: the lightest shaft of examples/compressor.toml whose first natural frequency
stays at least 25 % above the running speed with probability 0.99, under uncertain bearing stiffness
(lognormal, CoV 20 %) and disk masses (normal, CoV 3 %).

The failure probability is smoothed (logistic, width 0.02 in the margin) and differentiated exactly with the
samples held fixed (common random numbers); SLSQP (scipy) minimises the shaft mass over two diameters
(the outer quarters and the middle half of the shaft).  Run from the repository root::

    OPENBLAS_NUM_THREADS=1 python examples/rbdo_uncertain.py [--n 256]

Measured (loaded 2-core machine, fresh cache): 256 samples, 28 SLSQP iterations to diameters 32.3 / 46.3 mm,
shaft mass 23.00 -> 16.35 kg with the smoothed probability at its bound 0.01; 265 s wall, 114 s CPU. The
logistic smoothing is conservative in the tail: the plain indicator is 0 on the design samples and on 1,024
fresh ones. The small version of this problem is tests/test_uq_design.py.
"""
import argparse
import os

import numpy as np
import jax
import jax.numpy as jnp

import rotorjax as rj
import rotorjax.uq as uq

HERE = os.path.dirname(os.path.abspath(__file__))


def main(n=256):
    rotor = rj.io.load_model(os.path.join(HERE, "compressor.toml"))
    speed = 0.8 * float(rj.modal(rotor, 0.0, 2).wn[0]) / 1.25      # nominal design: margin 25 % / 0.8
    ends = np.array([1, 0, 0, 0, 0, 1], dtype=float)                  # elements 0 and 5: design variable 0

    def build(d, p):
        D = d[0] * ends + d[1] * (1 - ends)
        r = rotor.with_shaft(outer_diameter=D)
        for i, (kx, ky) in enumerate(((1e6, 8e5), (1e6, 8e5))):
            r = r.with_bearing(i, kxx=kx * p["k"][i], kyy=ky * p["k"][i])
        return r.with_disks(m=rotor.disks.m * p["m"], Id=rotor.disks.Id * p["m"], Ip=rotor.disks.Ip * p["m"])

    def margin(d, p):           # >= 0 is safe
        return rj.modal(build(d, p), 0.0, 2).wn[0] / speed - 1.25

    def mass(d):
        return rotor.with_shaft(outer_diameter=d[0] * ends + d[1] * (1 - ends)).shaft_mass

    dists = {"k": uq.LogNormal(jnp.ones(2), 0.2), "m": uq.Normal(jnp.ones(2), 0.03)}
    samples = uq.sample(dists, n, jax.random.key(0), "lhs")
    d0 = jnp.array([0.05, 0.05])
    p0 = jax.jit(lambda d: uq.failure_probability(margin, d, samples, 0.02))(d0)
    r = uq.rbdo(mass, margin, d0, samples, p_max=0.01, width=0.02, bounds=[(0.02, 0.08)] * 2)
    print(f"running speed {speed:.1f} rad/s; {n} samples (LHS)")
    print(f"initial: diameters {np.asarray(d0) * 1e3} mm, shaft mass {float(mass(d0)):.2f} kg, "
          f"P(margin < 25 %) = {float(p0):.4f}")
    print(f"optimum: diameters {np.round(np.asarray(r.design) * 1e3, 2)} mm, shaft mass {float(r.cost):.2f} kg, "
          f"smoothed P = {float(r.probability):.4f}, sample P = {float(r.probability_indicator):.4f} "
          f"({r.iterations} SLSQP iterations, {r.message})")
    # check the design on fresh samples (not those it was optimised on)
    fresh = uq.monte_carlo(lambda p: margin(r.design, p), dists, 4 * n, jax.random.key(1), method="lhs")
    est = fresh.probability(0.0)
    print(f"fresh samples: P(margin < 25 %) = {float(est.value):.4f} +- {float(est.stderr):.4f}")
    return r


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=256, help="samples (default 256)")
    main(ap.parse_args().n)

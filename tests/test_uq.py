"""rotorjax.uq: distributions, sampling, Monte Carlo, statistics, polynomial chaos (closed forms).

The closed form: for w = sqrt(k / m) with lognormal k and m, log w is normal with mean
(mu_k - mu_m) / 2 and variance (s_k^2 + s_m^2) / 4, its Sobol' indices are s_k^2 / (s_k^2 + s_m^2) and
s_m^2 / (s_k^2 + s_m^2); w itself is lognormal (Johnson, Kotz & Balakrishnan 1994, ch. 14).
"""
import concurrent.futures as cf

import numpy as np
import pytest
import jax
import jax.numpy as jnp
from scipy import stats

import rotorjax as rj
import rotorjax.uq as uq
from rotorjax._results import RESULTS
from rotorjax.uq.pce import fit_pce, multi_indices, pce

K = uq.LogNormal(1e6, 0.2)
M = uq.LogNormal(10.0, 0.1)
SK, SM = np.log1p(0.2**2), np.log1p(0.1**2)           # variances of log k, log m
MU = 0.5 * (np.log(1e6) - SK / 2) - 0.5 * (np.log(10.0) - SM / 2)   # mean of log w


def omega(p):
    return jnp.sqrt(p["k"] / p["m"])


def test_marginal_moments_and_copula():
    d = {"k": K, "m": uq.Normal(jnp.array([2.0, 3.0]), 0.1), "u": uq.Uniform(1.0, 2.0),
         "t": uq.TruncatedNormal(0.0, 1.0, -1.0, 2.0),
         "s": uq.Samples(np.random.default_rng(0).exponential(size=2000))}
    p = uq.sample(d, 8192, jax.random.key(0), "lhs")
    assert p["m"].shape == (8192, 2) and p["k"].shape == (8192,)
    np.testing.assert_allclose(np.mean(p["k"]), 1e6, rtol=2e-3)
    np.testing.assert_allclose(np.std(p["k"]) / 1e6, 0.2, rtol=1e-2)
    np.testing.assert_allclose(np.mean(p["m"], 0), [2.0, 3.0], atol=1e-4)
    np.testing.assert_allclose(np.std(p["u"]), 1 / np.sqrt(12), rtol=1e-3)
    tn = stats.truncnorm(-1.0, 2.0)
    np.testing.assert_allclose([np.mean(p["t"]), np.std(p["t"])], [tn.mean(), tn.std()], rtol=2e-3)
    assert p["t"].min() >= -1.0 and p["t"].max() <= 2.0
    np.testing.assert_allclose(np.mean(p["s"]), np.mean(d["s"].values), rtol=5e-3)
    # Gaussian copula: the normal germs of log k and m[0] correlated at 0.8
    R = np.eye(6)
    R[0, 1] = R[1, 0] = 0.8
    q = uq.sample(uq.as_joint(d, R), 20000, jax.random.key(1))
    assert abs(np.corrcoef(np.log(q["k"]), q["m"][:, 0])[0, 1] - 0.8) < 0.01
    # scrambled Sobol' beats plain MC on the mean of k
    e_sob = abs(np.mean(uq.sample(d, 1024, jax.random.key(2), "sobol")["k"]) / 1e6 - 1)
    assert e_sob < 2e-3


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="LogNormal.cov"):
        uq.LogNormal(1.0, -0.1)
    with pytest.raises(ValueError, match="Uniform.high"):
        uq.Uniform(2.0, 1.0)
    with pytest.raises(ValueError, match="leaf 0 is float"):
        uq.as_joint({"k": 1.0})
    with pytest.raises(ValueError, match="positive definite"):
        uq.as_joint({"a": K, "b": M}, [[1.0, 1.5], [1.5, 1.0]])
    with pytest.raises(ValueError, match="method"):
        uq.monte_carlo(omega, {"k": K, "m": M}, 10, jax.random.key(0), method="halton")


def test_monte_carlo_closed_form_chunks_executor_and_failures():
    d = {"k": K, "m": M}
    key = jax.random.key(3)
    res = uq.monte_carlo(omega, d, 3000, key, chunk_size=1024, batch_size=128)
    assert res.n == 3000 and res.n_failed == 0 and res.outputs.shape == (3000,)
    np.testing.assert_allclose(res.outputs, np.sqrt(res.samples["k"] / res.samples["m"]), rtol=1e-14)
    # closed form: w lognormal; mean, std, 90th percentile and P(w < 280) within 4 standard errors
    s = np.sqrt((SK + SM) / 4)
    exact = dict(mean=np.exp(MU + s**2 / 2), p90=np.exp(MU + s * stats.norm.ppf(0.9)),
                 prob=stats.norm.cdf((np.log(280.0) - MU) / s))
    exact["std"] = exact["mean"] * np.sqrt(np.expm1(s**2))
    for est, ref in ((res.mean(), exact["mean"]), (res.std(), exact["std"]), (res.percentile(90), exact["p90"]),
                     (res.probability(280.0), exact["prob"])):
        assert 0 < est.stderr and abs(est.value - ref) < 4 * est.stderr, (est, ref)
    # chunks as executor tasks: the same samples and outputs, bit for bit
    with cf.ThreadPoolExecutor(2) as ex:
        r2 = uq.monte_carlo(omega, d, 3000, key, chunk_size=1024, batch_size=128, executor=ex)
    np.testing.assert_array_equal(r2.outputs, res.outputs)
    # NaN outputs are failed samples, excluded from statistics and counted
    bad = lambda p: jnp.where(p["k"] > 1.3e6, jnp.nan, omega(p))          # noqa: E731
    r3 = uq.monte_carlo(bad, d, 3000, key, chunk_size=1024, batch_size=128)
    nf = int(np.sum(r3.samples["k"] > 1.3e6))
    assert nf > 0 and r3.n_failed == nf and set(np.unique(r3.result)) == {0, RESULTS.nonfinite}
    m = r3.mean()
    assert m.n_failed == nf and m.n == 3000 - nf and np.isfinite(m.value)
    with pytest.raises(ValueError, match="NaN or inf"):
        uq.mean(r3.outputs)                         # without the codes: refused, not a NaN
    # codes returned by fn are kept
    coded = lambda p: (omega(p), jnp.where(p["m"] > 11.5, jnp.int32(4), jnp.int32(0)))  # noqa: E731
    r4 = uq.monte_carlo(coded, d, 500, key, has_result=True)
    assert np.array_equal(r4.result == 4, r4.samples["m"] > 11.5)


def test_pce_closed_form_and_monte_carlo():
    d = {"k": K, "m": M}
    f = lambda p: jnp.stack([jnp.log(omega(p)), omega(p)])               # noqa: E731
    c, res = pce(f, d, 5, jax.random.key(4))
    assert res.n == 3 * multi_indices(2, 5).shape[0]
    # log w is linear in the Hermite germs: exact to round-off
    np.testing.assert_allclose(c.mean[0], MU, rtol=1e-13)
    np.testing.assert_allclose(c.variance[0], (SK + SM) / 4, rtol=1e-10)
    np.testing.assert_allclose(c.sobol_first[:, 0], [SK / (SK + SM), SM / (SK + SM)], rtol=1e-10)
    np.testing.assert_allclose(c.sobol_total[:, 0], c.sobol_first[:, 0], rtol=1e-10)
    # w = exp(a z1 + b z2 + mu): Var = e^{2mu}(e^{2(a2+b2)} - e^{a2+b2}), V_1 = e^{2mu+b2}(e^{2a2} - e^{a2})
    a2, b2 = SK / 4, SM / 4
    V = np.exp(2 * MU) * (np.exp(2 * (a2 + b2)) - np.exp(a2 + b2))
    S1 = np.exp(2 * MU + b2) * (np.exp(2 * a2) - np.exp(a2)) / V
    S2 = np.exp(2 * MU + a2) * (np.exp(2 * b2) - np.exp(b2)) / V
    np.testing.assert_allclose(c.mean[1], np.exp(MU + (a2 + b2) / 2), rtol=1e-8)   # degree-5 truncation
    np.testing.assert_allclose(c.variance[1], V, rtol=1e-6)
    np.testing.assert_allclose(c.sobol_first[:, 1], [S1, S2], rtol=1e-5)
    np.testing.assert_allclose(c.sobol_total[:, 1], [1 - S2, 1 - S1], rtol=1e-5)
    assert np.all(c.residual < 1e-10)
    # against Monte Carlo on the same problem: mean and std within 4 standard errors
    mc = uq.monte_carlo(f, d, 4000, jax.random.key(5))
    m, s = mc.mean(lambda o: o[:, 1]), mc.std(lambda o: o[:, 1])
    assert abs(m.value - c.mean[1]) < 4 * m.stderr and abs(s.value - c.std[1]) < 4 * s.stderr
    # the expansion predicts the MC outputs
    np.testing.assert_allclose(c.predict(mc.germs)[:, 1], mc.outputs[:, 1], rtol=1e-4)
    # a Legendre germ: y = u^2 on U(-1, 1): mean 1/3, var 4/45
    cu = fit_pce({"u": uq.Uniform(-1.0, 1.0)}, np.linspace(-1, 1, 9)[:, None], np.linspace(-1, 1, 9)**2, 2)
    np.testing.assert_allclose([cu.mean, cu.variance], [1 / 3, 4 / 45], rtol=1e-12)


def test_rigid_rotor_on_lognormal_supports():
    """A very stiff shaft on two equal lognormal springs: the bounce frequency is sqrt(2 k / m) with m the
    lognormal mass, so log w is normal: the rotorjax Monte Carlo and PCE reproduce the closed form."""
    steel = rj.Material(E=211e13, rho=7810.0, nu=0.3)
    rot = rj.Rotor([rj.ShaftElement(L=0.5, outer_diameter=0.05, inner_diameter=0.0, material=steel)], [],
                   [rj.Bearing(node=0, kxx=1e6), rj.Bearing(node=1, kxx=1e6)])
    m0 = float(rot.mass)

    def fn(p):
        r = rot.with_shaft(rho=rot.shaft.rho * p["m"] / m0)
        for i in (0, 1):
            r = r.with_bearing(i, kxx=p["k"], kyy=p["k"])
        return jnp.log(rj.modal(r, 0.0, 2).wn[0])

    d = {"k": K, "m": M}
    c, res = pce(fn, d, 1, jax.random.key(6), n=64, batch_size=64)
    exact = 0.5 * np.log(2 * res.samples["k"] / res.samples["m"])
    np.testing.assert_allclose(res.outputs, exact, atol=2e-5)           # shaft flexibility ~1e-5
    mu = MU + 0.5 * np.log(2)
    np.testing.assert_allclose(c.mean, mu, atol=2e-5)
    np.testing.assert_allclose(c.variance, (SK + SM) / 4, rtol=1e-4)
    np.testing.assert_allclose(c.sobol_first, [SK / (SK + SM), SM / (SK + SM)], rtol=1e-4)

"""Uncertainty quantification: distributions, sampling, batched Monte Carlo, statistics, polynomial chaos.

See ``docs/uq.md``.
"""
from .distributions import Distribution, Joint, LogNormal, Normal, Samples, TruncatedNormal, Uniform, as_joint
from .sampling import METHODS, germ_samples, sample, unit_samples
from .montecarlo import MonteCarloResult, evaluate, monte_carlo
from .pce import PolynomialChaos, fit_pce, pce
from .reliability import (RBDOResult, expectation, failure_probability, log_failure_probability, rbdo,
                          smooth_indicator)
from .statistics import Estimate, mean, percentile, probability, std, summary_table

__all__ = ["Distribution", "Joint", "LogNormal", "Normal", "Samples", "TruncatedNormal", "Uniform", "as_joint",
           "METHODS", "germ_samples", "sample", "unit_samples", "MonteCarloResult", "evaluate", "monte_carlo",
           "PolynomialChaos", "fit_pce", "pce", "RBDOResult", "expectation", "failure_probability",
           "log_failure_probability", "rbdo",
           "smooth_indicator", "Estimate", "mean", "percentile", "probability", "std", "summary_table"]

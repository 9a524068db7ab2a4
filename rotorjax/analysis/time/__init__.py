"""The time-domain engine: ports and loads, equilibrium, linearisation, Newmark, RK4, speed profiles, transients."""

"""Linear analysis, stability maps, sweeps and the optimisation layer."""

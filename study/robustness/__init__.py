"""Robustness of the controllers away from the paper's nominal point (issue 14):
Monte Carlo and Sobol sensitivity of closed-loop co-simulations of the FMUs,
run on Dask. `python -m study.robustness --help`; scripts/robustness."""

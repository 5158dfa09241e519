"""Studies built on the library: the paper's reproduction, the MPC study, push maps, benchmarks and baselines.

Nothing in the library imports this package; only the command line does.
"""

"""Sweeps of GA runs on Dask: the grid, the secured cluster, one run as a worker executes it."""

"""Tolerance and Monte Carlo campaigns on Dask."""

"""Measured-data diagnosis (`verify diagnose`): what the simulation gets wrong, its physical cause, the gain.

data (CSV reading and checks) -> replay (measured inputs through a model) -> residuals (fit figures,
signatures) -> candidates (effects and sensor nuisances) -> fitting (grids, robust least squares) ->
decision (null distribution, cross-validation, intervals, signature) -> pipeline -> output.
"""

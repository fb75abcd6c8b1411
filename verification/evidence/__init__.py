"""Cases, simulation evidence, metrics and requirement evaluation, coverage, result diffs."""

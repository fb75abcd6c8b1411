"""Mutation adequacy of the evidence: a catalogue of design-fault mutants (catalogue.yaml) and the
kill matrix of `verify mutate` (run.py). See run.py's docstring for the definitions."""

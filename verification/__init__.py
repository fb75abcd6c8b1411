"""Verification side of the THSA suite: cases, metrics, requirements, traceability, CLI."""

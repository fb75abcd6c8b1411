"""Property-based robustness exploration (Hypothesis) of the requirements."""

"""THSA physics model (paper sections 2-3, parameters Table 2) and its compiled simulator."""

"""Test rigs that are not the diagnosing model (records the diagnosis must get right without being told how
they were made): ``drawn`` is our kernel with drawn calibration, another step and contact regularisation,
coloured noise and drift; ``lumped`` is an independently written lumped model integrated by solve_ivp."""

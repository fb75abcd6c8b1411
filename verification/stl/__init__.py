"""Requirements in signal temporal logic (issue 15), monitored offline by RTAMT.

``signals`` (the catalogue of log channels and derived signals), ``formula`` (RTAMT parsing, unit
checks, robustness normalisation, horizons), ``patterns`` (requirement patterns compiled to STL),
``criterion`` (the ``stl:`` / ``pattern:`` criterion form), ``monitor`` (offline monitoring of one
trace), ``hooks`` (verify run workers, verdicts, exploration, verify check).
"""

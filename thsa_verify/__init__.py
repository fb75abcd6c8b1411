"""thsa-verify: requirements-traced verification of an electro-mechanical THSA.

One namespace: ``thsa_verify.model`` (the physics, knows nothing of verification),
``thsa_verify.verification`` (cases, evidence, requirements, exploration, campaigns, diagnosis,
the CLI) and ``thsa_verify.reports`` (HTML rendering). The repository keeps the design card's
folders at its top (``model/``, ``verification/``, ``reports/``); ``pyproject.toml`` maps them here.
"""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("thsa-verify")
except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
    __version__ = "0+unknown"

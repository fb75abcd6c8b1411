"""The `verify` command line (one module per subcommand group)."""
from thsa_verify.verification.cli.app import main

__all__ = ["main"]

"""``python -m thsa_verify`` is the ``verify`` command."""
import sys

from thsa_verify.verification.cli import main

sys.exit(main())

import sys

from thsa_verify.verification.cli.app import main

sys.exit(main())

"""``python -m ltlreact`` runs the command line."""

import sys

from ltlreact.cli.main import main

sys.exit(main())

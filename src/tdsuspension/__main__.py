"""``python -m tdsuspension`` runs the command-line interface."""

import sys

from .cli import main

# importing the module (the API reference's generator does) must not run the command
if __name__ == "__main__":
    sys.exit(main())

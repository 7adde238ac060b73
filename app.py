"""Start the tetherviz browser explorer on the default preset: `python app.py`."""

import sys

from tetherviz.cli import main

if __name__ == "__main__":
    sys.exit(main(["serve", *sys.argv[1:]]))

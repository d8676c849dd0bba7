"""``python -m airsusp``: the command-line interface."""

from airsusp.cli import main

if __name__ == "__main__":
    main()

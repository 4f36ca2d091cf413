"""``python -m petrigrasp`` is the command line."""

from petrigrasp.cli import run

run()

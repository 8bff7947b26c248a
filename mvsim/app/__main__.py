"""``python -m mvsim.app``: the same as the ``mvsim-app`` command."""

from mvsim.app import run_app

run_app()

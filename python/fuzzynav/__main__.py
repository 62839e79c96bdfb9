"""``python -m fuzzynav``: the ``fuzzynav`` command."""

from fuzzynav.cli import app

app()

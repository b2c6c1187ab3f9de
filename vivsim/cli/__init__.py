"""The `vivsim` command line (Typer): the commands are in vivsim.cli.commands, what they
share in vivsim.cli.common."""

from vivsim.cli.commands import app, main

__all__ = ["app", "main"]

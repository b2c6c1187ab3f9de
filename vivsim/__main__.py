"""`python -m vivsim`: the `vivsim` command."""

from vivsim.cli.commands import main

main()

"""`python -m vivsim.cli`: the `vivsim` command."""

from vivsim.cli.commands import main

main()

"""`python -m vivsim.cli`: the `vivsim` command."""

from vivsim.cli import main

main()

"""`python -m vivsim`: the `vivsim` command."""

from vivsim.cli import main

main()

"""The foundation every other part of vivsim builds on: errors, units, the parameter-model
base, bounded YAML input, reference data, the cores a process may use, numba's cache and
the command line's Ctrl-C at start-up. It imports nothing else of vivsim."""

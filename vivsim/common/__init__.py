"""The foundation every other part of vivsim builds on: errors, units, the parameter-model
base, bounded YAML input, reference data, the cores a process may use and numba's cache.
It imports nothing else of vivsim."""

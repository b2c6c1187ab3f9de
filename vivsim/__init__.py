"""vivsim: vortex-induced vibration of a spring-mounted cylinder and its active control.

Reproduces Ilbeigi, Bagherzadeh & Sharifi (2025), Physics of Fluids 37, 017150. The
package's face: `vivsim.run`, `vivsim.load` and `__version__`; everything else lives in
one folder per concept (README, 'Architecture').
"""

from vivsim.common import interrupt as _interrupt

if _interrupt.command_line_starting():  # Ctrl-C from here on: one line, no traceback
    _interrupt.hold()

from vivsim._version import __version__  # noqa: E402
from vivsim.common.kernel_cache import key_numba_cache as _key_numba_cache  # noqa: E402

_key_numba_cache()  # before any kernel module imports numba

__all__ = ["__version__", "load", "run"]


def run(scenario, out=None, **kwargs):
    """Run a scenario (path, packaged name, LoadedScenario or dict) and return its
    `vivsim.output.result_file.Result`; overrides as `time__end=50` or
    `overrides={"time.end": 50}`. See vivsim.api.run."""
    from vivsim.api import run as _run

    return _run(scenario, out, **kwargs)


def load(path):
    """A result file as an xarray DataTree (needs `pip install "vivsim[xarray]"`).
    See vivsim.api.load."""
    from vivsim.api import load as _load

    return _load(path)

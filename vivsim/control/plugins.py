"""Plug-in controllers: the entry-point group `vivsim.controllers`.

A package adds a controller kind without editing vivsim by declaring, in its pyproject.toml,

    [project.entry-points."vivsim.controllers"]
    my-law = "my_package.control:MyController"

The entry point's name is the scenario's `controller.kind`; the object it loads is a class
(or factory) called as

    MyController(plant, start=..., max_force=..., sensor_noise=..., seed=..., options=...)

with `plant` the vivsim.control.base.NominalPlant, the common `controller` keys, and
`options` the scenario's `controller.options` mapping. If the object has an attribute
`Parameters` (a pydantic model class), `controller.options` is validated by it when the
scenario is loaded (a one-line error naming the key) and passed as that model's instance;
otherwise it is passed as a plain dict. What it returns must implement
vivsim.control.base.Controller (every method there; `n_states` may be 0).
A plug-in cannot shadow a built-in kind.
"""

from __future__ import annotations

from importlib.metadata import EntryPoint, entry_points

from vivsim.common.errors import ScenarioError, VivsimError, one_line
from vivsim.common.yaml_input import short
from vivsim.control.base import Controller

GROUP = "vivsim.controllers"


def plugin_entry_points() -> dict[str, EntryPoint]:
    """The installed plug-ins, name -> entry point (discovered at each call)."""
    return {ep.name: ep for ep in entry_points(group=GROUP)}


def load_plugin(name: str):
    """The class or factory of plug-in `name` (ValueError when it is not installed or fails
    to import)."""
    eps = plugin_entry_points()
    if name not in eps:
        raise ValueError(f"no controller plug-in named {name!r} ({GROUP})")
    try:
        return eps[name].load()
    except Exception as exc:  # noqa: BLE001 - a broken plug-in is one line, not a traceback
        raise ValueError(
            f"controller plug-in {name!r} ({eps[name].value}) failed to load: "
            f"{type(exc).__name__}: {exc}"
        ) from None


def plugin_options(factory, options: dict):
    """`options` validated by the plug-in's `Parameters` model (or the dict as it is)."""
    model = getattr(factory, "Parameters", None)
    return dict(options) if model is None else model.model_validate(dict(options))


def build_plugin(c, plant):
    """The controller of a plug-in kind: its factory called as the module docstring says,
    checked to implement the Controller protocol (ScenarioError naming the plug-in) and
    wrapped so that its own exceptions are reported as the plug-in's (PluginError)."""
    factory = load_plugin(c.kind)
    try:
        controller = factory(plant, start=c.start, max_force=c.max_force,
                             sensor_noise=c.sensor_noise, seed=c.network.seed,
                             options=plugin_options(factory, c.options))  # fmt: skip
    except Exception as exc:  # noqa: BLE001 - the plug-in's code, not vivsim's
        raise PluginError(c.kind, "building it", exc) from None
    missing = _missing(controller)
    if missing:
        raise ScenarioError(
            f"controller plug-in {c.kind!r}: its factory returned {short(controller)}, which "
            f"does not implement vivsim.control.base.Controller (missing: {', '.join(missing)})"
        )
    return PluginController(c.kind, controller)


def _missing(obj) -> list[str]:
    """The members of the Controller protocol that `obj` lacks."""
    if obj is None:
        return ["everything"]
    names = ("kind", "start", "n_states", *(n for n in vars(Controller) if not n.startswith("_")
                                            and callable(getattr(Controller, n))))  # fmt: skip
    return [n for n in dict.fromkeys(names) if not hasattr(obj, n)]


class PluginError(VivsimError):
    """A plug-in controller's own exception, named as the plug-in's (exit 1)."""

    exit_code = 1

    def __init__(self, name: str, doing: str, exc: BaseException):
        super().__init__(f"controller plug-in {name!r} failed while {doing}: "
                         f"{type(exc).__name__}: {one_line(exc)}"[:300])


class PluginController:
    """A plug-in's controller, its calls passed through; an exception it raises becomes a
    PluginError (the run's one-line message names the plug-in, not vivsim)."""

    def __init__(self, name: str, controller):
        self._name, self._inner = name, controller

    def __getattr__(self, attr):
        value = getattr(self._inner, attr)
        if not callable(value):
            return value
        name = self._name

        def call(*args, **kwargs):
            try:
                return value(*args, **kwargs)
            except VivsimError:
                raise
            except Exception as exc:  # noqa: BLE001 - the plug-in's code, not vivsim's
                raise PluginError(name, f"running {attr}", exc) from None

        return call

    def __setattr__(self, attr, value):
        if attr in ("_name", "_inner"):
            object.__setattr__(self, attr, value)
        else:
            setattr(self._inner, attr, value)


def plugin_digest(name: str) -> str:
    """What identifies a plug-in's code: its distribution's version and the digest of the
    source file that defines its factory (a changed plug-in reruns, never reuses)."""
    import hashlib
    import inspect

    ep = plugin_entry_points()[name]
    version = ep.dist.version if ep.dist is not None else ""
    factory = load_plugin(name)
    try:
        source = inspect.getsourcefile(factory) or ""
        code = open(source, "rb").read() if source else b""
    except (OSError, TypeError):
        code = b""
    return hashlib.sha256(version.encode() + b"|" + code).hexdigest()[:16]

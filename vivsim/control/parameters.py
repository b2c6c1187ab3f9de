"""`controller`: the scenario section, composed once from the kinds' registry.

Its keys are the common ones (vivsim.control.base.CommonKeys: start, max_force,
sensor_noise), `kind`, each registered kind's own (vivsim.control.registry: the
sliding-mode family's gains, network, adaptation and variant; pid; lqr; policy; fmu) and a
plug-in's `options` (vivsim.control.plugins). The allowed kinds are the registry's and the
installed plug-ins' names.
"""

from __future__ import annotations

import copy
from typing import Any

from pydantic import Field, ValidationError, create_model, field_validator, model_validator

from vivsim.common.parameters import Strict
from vivsim.control import registry
from vivsim.control.base import CommonKeys


def allowed_kinds() -> list[str]:
    """The built-in kinds and the installed plug-ins' (vivsim.control.plugins)."""
    from vivsim.control.plugins import plugin_entry_points

    built_in = registry.kinds()
    return list(built_in) + sorted(set(plugin_entry_points()) - set(built_in))


class _Checks(Strict):
    """The checks of the composed section (its fields are added by `_section`)."""

    @field_validator("kind", check_fields=False)
    @classmethod
    def _known_kind(cls, kind: str) -> str:
        if kind in registry.kinds():  # no entry-point scan for a built-in kind
            return kind
        allowed = allowed_kinds()
        if kind not in allowed:
            raise ValueError(
                f"controller.kind: {kind!r} is not allowed; allowed: {', '.join(allowed)}"
            )
        return kind

    @model_validator(mode="after")
    def _kind_keys(self):
        if self.kind in registry.kinds():
            entry = registry.entries().get(self.kind)
            if entry is not None and entry.check is not None:
                entry.check(self)
            if self.options:
                raise ValueError(
                    f"controller.options: only for plug-in kinds; '{self.kind}' is built in "
                    "(its keys are controller.gains, .pid, .lqr, ...)"
                )
            return self
        from vivsim.common.yaml_input import validation_message
        from vivsim.control.plugins import load_plugin, plugin_options

        factory = load_plugin(self.kind)
        model = getattr(factory, "Parameters", None)
        try:
            plugin_options(factory, self.options)
        except ValidationError as exc:
            raise ValueError(
                f"controller.options ({self.kind}): {validation_message(exc, model)}"
            ) from None
        return self


    def inputs(self) -> dict[str, str]:
        """The digests of the files the kind names (its entry's `inputs`: a policy, an
        FMU), or a plug-in's (its module's source and its distribution's version):
        scenario.files.scenario_inputs."""
        if self.kind in registry.kinds():
            entry = registry.entries().get(self.kind)
            return entry.inputs(self) if entry is not None and entry.inputs else {}
        from vivsim.control.plugins import plugin_digest

        return {"kind": plugin_digest(self.kind)}


def _section():
    kinds = registry.kinds()
    kind = (str, Field(
        "none",
        description="controller: " + ", ".join(kinds) + " or an installed plug-in's "
        "name (entry-point group vivsim.controllers); external = the command is set from "
        "outside (vivsim.env)",
    ))  # fmt: skip
    options = (dict[str, Any], Field(
        default_factory=dict,
        description="a plug-in's parameters, validated by its own model (plug-in kinds only)",
    ))  # fmt: skip
    common = {name: (f.annotation, copy.copy(f)) for name, f in CommonKeys.model_fields.items()}
    return create_model("ControllerParameters", __base__=_Checks, kind=kind, **common,
                        **registry.keys(), options=options,
                        __doc__="`controller`: the feedback controller of the cross-flow axis.")


ControllerParameters = _section()
#: the built-in kinds; "none" is free vibration (no controller is built)
CONTROLLER_KINDS: tuple[str, ...] = registry.kinds()


def make_controller(kind: str, plant, **keys):
    """The controller of `kind` on `plant` from `controller` keys as a scenario gives them
    (start=0.0, variant="paper", gains={"Gamma": 0.0}, network={"neurons": 5}, ...)."""
    return registry.build(ControllerParameters.model_validate({"kind": kind, **keys}), plant)

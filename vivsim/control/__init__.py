"""Active control of the cross-flow axis: controllers behind one protocol
(vivsim.control.base.Controller), chosen by `controller.kind` from the registry
(vivsim.control.registry): "smc", "nn-simple" and "nn-composite" (the paper's sliding-mode
family, each in a variant of vivsim.control.variants), the classical baselines "pid" and
"lqr", "external" (the command set from outside: vivsim.env), "policy" (a learned
policy) and "fmu" (a controller exported as an FMU, run by fmpy); and any plug-in
installed in the entry-point group "vivsim.controllers" (vivsim.control.plugins). Their
scenario keys: vivsim.control.parameters.

What a plug-in author needs is here: the protocol and its value types.
"""

from vivsim.control.base import Controller, ControlOutput, NominalPlant

__all__ = ["ControlOutput", "Controller", "NominalPlant"]

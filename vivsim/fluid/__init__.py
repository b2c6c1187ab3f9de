"""Fluid models behind one interface (vivsim.fluid.base.FluidModel), chosen by `fluid.model`.

The registry is `FLUID_MODELS`; each model owns its scenario keys (ns_parameters for
the Navier-Stokes model, `WakeOscillatorParameters` in wake_oscillator). A new model:
a module with a class implementing FluidModel (subclass FluidModelBase for the optional
phases), its keys in a parameter model composed into vivsim.scenario.model.Fluid, and a
branch in `make_fluid_model`.
"""

from __future__ import annotations

from vivsim.body.base import BodyMotion
from vivsim.fluid.base import FluidForces, FluidModel, FluidModelBase

__all__ = ["BodyMotion", "FluidForces", "FluidModel", "FluidModelBase", "make_fluid_model",
           "FLUID_MODELS"]  # fmt: skip

#: the registry of `fluid.model` values (the first is the default)
FLUID_MODELS = ("navier-stokes", "wake-oscillator")


def make_fluid_model(scenario) -> FluidModel:
    """Build the fluid model a scenario names (imports the CFD kernels only when needed)."""
    fluid = scenario.fluid
    if fluid.model == "wake-oscillator":
        from vivsim.fluid.wake_oscillator.model import WakeOscillator
        from vivsim.scenario import derive

        return WakeOscillator(fluid.wake, reduced_velocity=derive(scenario).reduced_velocity)
    if fluid.model == "navier-stokes":
        from vivsim.fluid.navier_stokes.model import NavierStokes

        g = fluid.grid
        return NavierStokes(
            reynolds=scenario.flow.reynolds,
            n_theta=g.n_theta,
            n_r=g.n_r,
            r_outer=g.r_outer,
            cfl=fluid.cfl,
            convection=fluid.convection,
            threads=fluid.threads,
        )
    raise ValueError(f"fluid.model: {fluid.model!r}; allowed: {', '.join(FLUID_MODELS)}")

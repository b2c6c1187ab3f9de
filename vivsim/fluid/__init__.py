"""Fluid models behind one interface (vivsim.fluid.base.FluidModel), chosen by `fluid.model`."""

from __future__ import annotations

from .base import BodyMotion, FluidForces, FluidModel

__all__ = ["BodyMotion", "FluidForces", "FluidModel", "make_fluid_model", "FLUID_MODELS"]

FLUID_MODELS = ("navier-stokes", "wake-oscillator")


def make_fluid_model(scenario) -> FluidModel:
    """Build the fluid model a scenario names (imports the CFD kernels only when needed)."""
    fluid = scenario.fluid
    if fluid.model == "wake-oscillator":
        from .wake_oscillator import WakeOscillator

        return WakeOscillator(**fluid.wake.model_dump())
    if fluid.model == "navier-stokes":
        from .navier_stokes import NavierStokes

        g = fluid.grid
        return NavierStokes(
            reynolds=scenario.flow.reynolds,
            n_theta=g.n_theta,
            n_r=g.n_r,
            r_outer=g.r_outer,
            cfl=fluid.cfl,
            convection=fluid.convection,
        )
    raise ValueError(f"fluid.model: {fluid.model!r}; allowed: {', '.join(FLUID_MODELS)}")

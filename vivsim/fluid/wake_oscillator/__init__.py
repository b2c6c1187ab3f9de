"""The wake-oscillator model (`fluid.model: wake-oscillator`): a van der Pol wake coupled
to the body (vivsim.fluid.wake_oscillator.model), for fast controller development.

This module is its registry entry (vivsim.fluid.registry); its keys are `fluid.wake`.
"""

from __future__ import annotations

from vivsim.fluid.base import Cost, Flow, FluidEntry
from vivsim.fluid.wake_oscillator.parameters import (
    WakeOscillatorParameters,
    resolution_time_step,
)


def build(p: WakeOscillatorParameters, flow: Flow):
    from vivsim.fluid.wake_oscillator.model import WakeOscillator

    return WakeOscillator(p, reduced_velocity=flow.reduced_velocity)


def time_step(p: WakeOscillatorParameters, flow: Flow) -> float:
    return resolution_time_step(p.strouhal)


#: what the report's quick mode runs: 100 steps a shedding period instead of 250
COARSE = {"fluid.dt": 0.05}


def cost(p: WakeOscillatorParameters) -> Cost:
    return Cost(source=f"fluid.wake.strouhal: {p.strouhal:g}")


ENTRY = FluidEntry(
    name="wake-oscillator",
    description="wake-oscillator coefficients",
    parameters=WakeOscillatorParameters,
    section="wake",
    build=build,
    time_step=time_step,
    cost=cost,
    coarse=COARSE,
)

"""The command an actuator applies over a fluid step: the open-loop schedule, or the
controller's output turned into the actuator's command (sample and hold)."""

from __future__ import annotations

import math

from vivsim.actuation.parameters import ActuatorParameters


def open_loop(p: ActuatorParameters, t: float) -> float:
    """mean + amplitude sin(2 pi frequency t)."""
    c = p.command
    return c.mean + c.amplitude * math.sin(2.0 * math.pi * c.frequency * t)


def within_limit(p: ActuatorParameters, command: float) -> float:
    """The command clipped to +-limit (unchanged without a limit)."""
    if p.limit is None:
        return command
    return min(max(command, -p.limit), p.limit)


def from_controller(p: ActuatorParameters, u: float) -> float:
    """The command of a controller's output u: u / gain where a gain is given (u is a lift,
    N/m), else u itself, within +-limit."""
    return within_limit(p, u / p.gain if p.gain is not None else u)


def controller_limit(p: ActuatorParameters) -> float | None:
    """The controller's own saturation (its anti-windup) that `limit` implies, in the
    controller's units: limit |gain| where the controller's output is a lift."""
    if p.limit is None:
        return None
    return p.limit * abs(p.gain) if p.acts_on_flow and p.gain is not None else p.limit

"""A toy plug-in controller: u = -gain * m * omega_n * y' (added damping), no state."""

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from vivsim.control import ControlOutput


class ToyDamper:
    kind = "toy-damper"
    n_states = 0

    class Parameters(BaseModel):
        model_config = ConfigDict(extra="forbid")
        gain: float = Field(2.0, gt=0, description="added damping ratio x 2 (-)")

    def __init__(self, plant, *, start, max_force=None, sensor_noise=0.0, seed=1, options):
        self.plant, self.start, self.max_force = plant, start, max_force
        self.c = options.gain * plant.mass * plant.omega_n

    def initial_state(self, y=0.0, vy=0.0, lift=0.0):
        return np.zeros(0)

    def begin_step(self, t, y, vy, lift, z):
        pass

    def evaluate(self, t, y, vy, lift, z, rates=True):
        u = -self.c * vy
        if self.max_force is not None:
            u = float(np.clip(u, -self.max_force, self.max_force))
        return ControlOutput(u=u, delta_hat=0.0, dz=np.zeros(0))

    def end_step(self, u):
        pass

    def weights(self, z):
        return None

    def recorded_sizes(self):
        return {}

    def recorded(self, z):
        return {}

    def state(self):
        return {}

    def restore(self, state):
        pass


def returns_none(plant, **keys):
    """A broken factory: it builds nothing."""
    return None


class Faulty(ToyDamper):
    """A plug-in whose law raises once it acts."""

    kind = "faulty"

    def evaluate(self, t, y, vy, lift, z, rates=True):
        raise ZeroDivisionError("the plug-in's own bug")

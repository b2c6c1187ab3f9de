"""A new fluid model and a new controller are each one new module plus one registry line.

In a copy of the package, the test adds a 'still-water' fluid model (the potential-flow
added mass alone, no wake) and a 'damper' controller (u = -c_u y') as modules of their
own, and one line to each registry. A scenario then uses both, with their own keys, and
the physics comes out as it must: a free decay at omega = sqrt(K / (m + m_a)), damped at
the rate c_u / (2 (m + m_a)). The test counts what the change touched in the tree.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vivsim

PACKAGE = Path(vivsim.__file__).parent

STILL_WATER = '''"""A fluid at rest: the body feels only the potential-flow added mass (a test model)."""

from pydantic import Field

from vivsim.common.parameters import NonNegative, Strict
from vivsim.common.units import DISPLACED_MASS
from vivsim.fluid.base import Cost, FluidEntry, FluidForces, FluidModelBase


class StillWaterParameters(Strict):
    added_mass_coefficient: NonNegative = Field(1.0, description="C_M (-)")
    dt: NonNegative = Field(0.01, description="time step (s)")


class StillWater(FluidModelBase):
    name = "still-water"

    def __init__(self, p: StillWaterParameters):
        self.m_a, self.dt = p.added_mass_coefficient * DISPLACED_MASS, p.dt

    def stable_dt(self):
        return self.dt

    def advance(self, t, dt, body):
        return FluidForces(-self.m_a * body.ax, -self.m_a * body.ay, self.m_a)

    def initial_force(self, body):
        return FluidForces(-self.m_a * body.ax, -self.m_a * body.ay, self.m_a)

    def state(self):
        return {}

    def restore(self, state):
        pass

    def settings(self):
        return {"added_mass": self.m_a}


ENTRY = FluidEntry(
    name="still-water", description="a fluid at rest (added mass only)",
    parameters=StillWaterParameters, section="still_water",
    build=lambda p, flow: StillWater(p), time_step=lambda p, flow: p.dt,
    cost=lambda p: Cost(source=f"fluid.still_water.dt: {p.dt}"),
)
'''

DAMPER = '''"""u = -c_u y': a damper on the cross-flow axis (a test controller)."""

import numpy as np
from pydantic import Field

from vivsim.common.parameters import Positive, Strict
from vivsim.control.base import ControllerEntry, ControlOutput


class DamperKeys(Strict):
    coefficient: Positive = Field(0.5, description="c_u (N s/m^2)")


class Damper:
    kind = "damper"
    n_states = 0

    def __init__(self, plant, start, coefficient):
        self.plant, self.start, self.coefficient = plant, start, coefficient

    @classmethod
    def from_parameters(cls, c, plant):
        return cls(plant, c.start, c.damper.coefficient)

    def initial_state(self, y=0.0, vy=0.0, lift=0.0):
        return np.zeros(0)

    def begin_step(self, t, y, vy, lift, z):
        pass

    def evaluate(self, t, y, vy, lift, z, rates=True):
        return ControlOutput(u=-self.coefficient * vy, delta_hat=0.0, dz=np.zeros(0))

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


ENTRIES = (ControllerEntry(kind="damper", build=Damper.from_parameters, keys={
    "damper": (DamperKeys, Field(default_factory=DamperKeys, description="the damper"))}),)
'''

RUN = '''
import json
from vivsim.scenario import load_text
from vivsim.scenario.key_table import all_keys
from vivsim.simulation.loop import Simulation

text = """
name: still
flow: {reynolds: 100}
fluid: {model: still-water, still_water: {added_mass_coefficient: 1.0, dt: 0.005}}
structure: {dof: [y], mass: 2.0, stiffness: 3.0, initial: {y: 0.1}}
controller: {kind: damper, start: 0.0, damper: {coefficient: 0.4}}
time: {end: 20.0, sample_every: 0.01}
output: {fields_every: 0, checkpoint_every: 0}
"""
sim = Simulation(load_text(text))
sim.run()
ts = sim.timeseries()
keys = all_keys()
print(json.dumps({"t": ts["t"].tolist(), "y": ts["y"].tolist(), "u": ts["u"].tolist(),
                  "keys": [k for k in keys if "still_water" in k or "damper" in k]}))
'''


def _tree_files(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): p.read_text(encoding="utf-8")
            for p in root.rglob("*.py") if "__pycache__" not in p.parts}  # fmt: skip


def _add_line(path: Path, after: str, line: str) -> None:
    text = path.read_text()
    assert after in text
    path.write_text(text.replace(after, after + line, 1))

@pytest.mark.slow

def test_a_fluid_model_and_a_controller_are_one_module_and_one_line_each(tmp_path):
    copy = tmp_path / "vivsim"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "fluid" / "still_water.py").write_text(STILL_WATER)
    (copy / "control" / "damper.py").write_text(DAMPER)
    _add_line(copy / "fluid" / "registry.py", '    "vivsim.fluid.wake_oscillator",\n',
              '    "vivsim.fluid.still_water",\n')
    _add_line(copy / "control" / "registry.py", '    "vivsim.control.policy",\n',
              '    "vivsim.control.damper",\n')

    before, after = _tree_files(PACKAGE), _tree_files(copy)
    added = sorted(set(after) - set(before))
    changed = {name: [d for d in difflib.unified_diff(before[name].splitlines(),
                                                       after[name].splitlines(), lineterm="")
                      if d[:1] in "+-" and d[:3] not in ("+++", "---")]
               for name in before if before[name] != after.get(name)}  # fmt: skip
    assert added == ["control/damper.py", "fluid/still_water.py"]
    assert sorted(changed) == ["control/registry.py", "fluid/registry.py"]
    assert all(len(lines) == 1 and lines[0].startswith("+") for lines in changed.values())

    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True,
                          text=True, timeout=120, cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    out = json.loads(done.stdout)
    assert sorted(out["keys"]) == ["controller.damper", "controller.damper.coefficient",
                                   "fluid.still_water", "fluid.still_water.added_mass_coefficient",
                                   "fluid.still_water.dt"]  # fmt: skip
    t, y = np.array(out["t"]), np.array(out["y"])
    m_total = 2.0 + math.pi / 4  # the added mass of a circle, C_M = 1
    zeta_omega = 0.4 / (2 * m_total)
    omega = math.sqrt(3.0 / m_total - zeta_omega**2)
    exact = 0.1 * np.exp(-zeta_omega * t) * (np.cos(omega * t)
                                             + zeta_omega / omega * np.sin(omega * t))
    assert abs(y - exact).max() < 1e-6 * 0.1  # RK4 at dt = 0.005: far below 1 ppm

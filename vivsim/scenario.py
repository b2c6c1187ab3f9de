"""Scenario files: pydantic models of SPEC section 3, YAML loading, derived parameters.

Every key is declared here once, with its default, unit and description; the README's
key table is generated from these models (`vivsim.docs.scenario_key_table`). Unknown
keys, wrong types, NaN/inf and out-of-range values are errors, reported as one line
naming the key path, the value and what is allowed (`ScenarioError`), before anything runs.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .errors import ScenarioError
from .units import DIAMETER, DISPLACED_MASS, FREESTREAM_VELOCITY

# Coarsest polar grid the Navier-Stokes solver accepts (vivsim.fluid.navier_stokes.MIN_GRID).
MIN_N_THETA = 32
MIN_N_R = 16
MIN_R_OUTER = 5.0
#: most time-series samples a run may ask for (time.end / time.sample_every)
MAX_SAMPLES = 1e7


class Strict(BaseModel):
    """Base: unknown keys rejected, no str->number coercion, no NaN/inf."""

    model_config = ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, populate_by_name=True, frozen=True
    )


Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class Flow(Strict):
    reynolds: Positive = Field(description="Reynolds number U D / nu (-)")


class Grid(Strict):
    @model_validator(mode="after")
    def _fft_friendly(self) -> Grid:
        if self.n_theta % 4:
            raise ValueError(
                f"fluid.grid.n_theta: {self.n_theta} is not allowed: must be a multiple of 4 "
                "(the grid's quarter symmetry)"
            )
        return self

    n_theta: int = Field(256, ge=MIN_N_THETA, description="cells around the cylinder (-)")
    n_r: int = Field(176, ge=MIN_N_R, description="cells from the wall to the outer boundary (-)")
    r_outer: float = Field(40.0, ge=MIN_R_OUTER, description="outer boundary radius (D)")


class WakeOscillatorParameters(Strict):
    """Facchinetti, de Langre & Biolley (2004) coefficients; see vivsim.fluid.wake_oscillator."""

    epsilon: Positive = Field(0.3, description="van der Pol parameter (-)")
    A: Positive = Field(12.0, description="acceleration-coupling coefficient (-)")
    cl0: Positive = Field(0.3, description="lift amplitude of the fixed cylinder (-)")
    strouhal: Positive = Field(0.2, description="Strouhal number f_s D / U (-)")
    cd0: Positive = Field(1.32, description="mean drag coefficient of the fixed cylinder (-)")
    added_mass_coefficient: NonNegative = Field(1.0, description="potential-flow C_M (-)")
    stall: NonNegative = Field(0.8, description="fluid-damping stall parameter gamma (-)")


class Fluid(Strict):
    model: Literal["navier-stokes", "wake-oscillator"] = Field(
        "navier-stokes", description="fluid model"
    )
    grid: Grid = Field(default_factory=Grid, description="polar O-grid (navier-stokes only)")
    dt: Literal["auto"] | Positive = Field(
        "auto", description="time step (s): auto = from the model's CFL/resolution target"
    )
    cfl: Annotated[float, Field(gt=0, le=1.2)] = Field(
        0.5, description="CFL target of dt: auto (navier-stokes) (-)"
    )
    convection: Literal["quick", "central"] = Field(
        "quick", description="convection scheme (navier-stokes)"
    )
    wake: WakeOscillatorParameters = Field(
        default_factory=WakeOscillatorParameters, description="wake-oscillator coefficients"
    )


class Initial(Strict):
    x: float = Field(0.0, description="initial in-line displacement (m)")
    y: float = Field(0.0, description="initial cross-flow displacement (m)")
    vx: float = Field(0.0, description="initial in-line velocity (m/s)")
    vy: float = Field(0.0, description="initial cross-flow velocity (m/s)")


class Structure(Strict):
    dof: list[Literal["x", "y"]] = Field(description="free degrees of freedom: [x, y], [y] or []")
    mass: Positive | None = Field(None, description="mass m, per metre of span (kg)")
    mass_ratio: Positive | None = Field(None, description="m* = m / (rho pi D^2 / 4) (-)")
    stiffness: Positive | None = Field(
        None, description="spring stiffness K of the y axis, per metre of span (N/m)"
    )
    reduced_velocity: Positive | None = Field(None, description="Ur = U / (f_n D) (-)")
    damping_ratio: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.0, description="structural damping ratio zeta, both axes (-)"
    )
    frequency_ratio: Positive = Field(1.0, description="f_n,x / f_n,y (-)")
    initial: Initial = Field(default_factory=Initial, description="initial state")
    substeps: Annotated[int, Field(ge=1, le=1000)] = Field(
        4, description="RK4 sub-steps of the structure per fluid step (-)"
    )

    @model_validator(mode="after")
    def _mass_and_stiffness(self) -> Structure:
        if len(set(self.dof)) != len(self.dof):
            raise ValueError(f"structure.dof: {self.dof} repeats an axis; allowed: [x, y], [y], []")
        for a, b in (("mass", "mass_ratio"), ("stiffness", "reduced_velocity")):
            if getattr(self, a) is not None and getattr(self, b) is not None:
                raise ValueError(f"structure: both '{a}' and '{b}' given; give one of them")
            if self.dof and getattr(self, a) is None and getattr(self, b) is None:
                raise ValueError(f"structure: '{a}' or '{b}' is required when dof is {self.dof}")
        return self


class Gains(Strict):
    Gamma: NonNegative = Field(1.5, description="learning rate of the network (-)")
    lambda_: Positive = Field(12.0, alias="lambda", description="sliding-surface slope (1/s)")
    k_C: Positive = Field(1.5, description="controller gain (1/s)")
    lambda_D: NonNegative = Field(0.01, description="estimator sliding-surface slope (1/s)")
    k_SE: NonNegative | None = Field(
        None,
        description="state-estimation gain (1/s); null = the variant's (paper 0.01, robust "
        "k_C)",
    )
    k_D: NonNegative = Field(6.0, description="estimation weight in the composite update (-)")

    def as_dict(self) -> dict[str, float]:
        return self.model_dump(by_alias=True)


def _variant_default(name: str) -> str:
    """'default: robust X, paper Y' from the one table of variant settings."""
    from .control.variants import VARIANTS

    values = ", ".join(f"{v} {getattr(row, name)}" for v, row in VARIANTS.items())
    return f"; null = the variant's ({values})"


class Network(Strict):
    neurons: Annotated[int, Field(ge=1, le=10000)] = Field(15, description="RBF neurons n (-)")
    seed: Annotated[int, Field(ge=0)] = Field(1, description="seed of centres and widths (-)")
    scaling: Literal["plant", "paper"] | None = Field(
        None,
        description="input scales and centres: plant = from this scenario's plant and flow, "
        "paper = the paper case's fixed magnitudes" + _variant_default("scaling"),
    )
    input_filter: NonNegative | None = Field(
        None,
        description="time constant of the low-pass filter on the network's u and f_L inputs "
        "(s); 0 = sampled at each fluid step's start" + _variant_default("input_filter"),
    )


class Adaptation(Strict):
    leakage: NonNegative | None = Field(
        None,
        description="e-modification nu in W' = Gamma (mu eps - nu abs(eps) W) (-); 0 = the "
        "paper's law" + _variant_default("leakage"),
    )
    anti_windup: bool | None = Field(
        None,
        description="learn from the augmented error s - chi (no wind-up under saturation)"
        + _variant_default("anti_windup"),
    )


class Controller(Strict):
    kind: Literal["none", "smc", "nn-simple", "nn-composite"] = Field(
        "none", description="controller"
    )
    variant: Literal["robust", "paper"] = Field(
        "robust",
        description="robust = soft switch-on, e-modification, anti-windup, filtered network "
        "inputs, scenario-derived scales; paper = the paper's literal set-up",
    )
    start: NonNegative = Field(100.0, description="switch-on time (s)")
    soft_start: NonNegative | None = Field(
        None,
        description="rate of the soft switch-on reference in units of omega_n (-); 0 = step "
        "switch-on" + _variant_default("soft_start"),
    )
    gains: Gains = Field(default_factory=Gains, description="controller gains (paper table)")
    network: Network = Field(default_factory=Network, description="RBF network")
    adaptation: Adaptation = Field(
        default_factory=Adaptation, description="robustness of the learning law"
    )
    max_force: Positive | None = Field(
        None, description="actuator saturation: abs(u) <= max_force (N/m)"
    )
    sensor_noise: NonNegative = Field(0.0, description="std of noise on measured y (m), y' (m/s)")

    def resolved_variant(self):
        """The variant row with this scenario's per-key overrides (vivsim.control.variants)."""
        from .control.variants import resolve_variant

        return resolve_variant(
            self.variant,
            soft_start=self.soft_start,
            leakage=self.adaptation.leakage,
            anti_windup=self.adaptation.anti_windup,
            input_filter=self.network.input_filter,
            scaling=self.network.scaling,
        )


class Disturbance(Strict):
    amplitude: float = Field(0.5, description="Delta3 amplitude (m/s^2)")
    angular_frequency: NonNegative = Field(math.pi / 2, description="Delta3 angular freq (rad/s)")


class Uncertainty(Strict):
    start: NonNegative = Field(105.0, description="switch-on time (s)")
    stiffness_fraction: float = Field(-0.2, description="Delta1 = fraction * K * y (-)")
    actuator_fraction: float = Field(
        -0.2, description="Delta2 = fraction * b (-); -1 = no actuator"
    )
    disturbance: Disturbance = Field(default_factory=Disturbance, description="Delta3(t)")

    @model_validator(mode="after")
    def _controllable(self) -> Uncertainty:
        if self.actuator_fraction <= -1.0:
            raise ValueError(
                f"uncertainty.actuator_fraction: {self.actuator_fraction} leaves no actuator "
                "(det M = -(b + Delta2)^2 = 0 at -1, reversed below); allowed: > -1"
            )
        return self


class Time(Strict):
    end: Positive = Field(description="end time (s)")
    sample_every: Positive = Field(0.05, description="time-series sampling interval (s)")


class Output(Strict):
    fields_every: NonNegative = Field(5.0, description="field-snapshot interval (s); 0 = none")
    checkpoint_every: NonNegative = Field(20.0, description="checkpoint interval (s); 0 = none")


class Scenario(Strict):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")] = Field(
        description="run name, used for the output file name"
    )
    description: str = Field("", description="free text")
    flow: Flow = Field(description="the flow")
    fluid: Fluid = Field(default_factory=Fluid, description="fluid model")
    structure: Structure = Field(description="the spring-mounted cylinder")
    controller: Controller | None = Field(None, description="feedback controller (absent: none)")
    uncertainty: Uncertainty | None = Field(None, description="plant uncertainty (absent: none)")
    time: Time = Field(description="run length and sampling")
    output: Output = Field(default_factory=Output, description="snapshots and checkpoints")

    @model_validator(mode="after")
    def _times(self) -> Scenario:
        samples = self.time.end / self.time.sample_every
        if samples > MAX_SAMPLES:
            raise ValueError(
                f"time.sample_every: {self.time.sample_every} gives {samples:.3g} samples over "
                f"time.end = {self.time.end}; at most {MAX_SAMPLES:.0e} are allowed"
            )
        if self.time.sample_every >= self.time.end:
            raise ValueError(
                f"time.sample_every: {self.time.sample_every} must be < time.end ({self.time.end})"
            )
        if self.controller is not None and self.controller.kind != "none":
            if self.controller.start >= self.time.end:
                raise ValueError(
                    f"controller.start: {self.controller.start} must be < time.end "
                    f"({self.time.end})"
                )
            if "y" not in self.structure.dof:
                raise ValueError(
                    f"controller.kind: '{self.controller.kind}' acts on y, but structure.dof "
                    f"is {self.structure.dof}; add y"
                )
        if self.uncertainty is not None and "y" not in self.structure.dof:
            raise ValueError(f"uncertainty: acts on y, but structure.dof is {self.structure.dof}")
        if isinstance(self.fluid.dt, float) and self.fluid.dt > self.time.sample_every:
            raise ValueError(
                f"fluid.dt: {self.fluid.dt} must be <= time.sample_every ({self.time.sample_every})"
            )
        return self

    @property
    def controller_kind(self) -> str:
        return "none" if self.controller is None else self.controller.kind


@dataclass(frozen=True)
class Derived:
    """Parameters derived from a scenario, computed in one place.

    f_n is the natural frequency in vacuum, sqrt(K/m) / (2 pi), as in the paper; m* is
    m / (rho pi D^2 / 4). Structural damping c = 2 zeta sqrt(K m) on each axis.
    """

    nu: float
    mass: float
    mass_ratio: float
    stiffness_y: float
    stiffness_x: float
    natural_frequency: float
    reduced_velocity: float
    b: float
    damping_y: float
    damping_x: float


def derive(s: Scenario) -> Derived:
    st = s.structure
    nu = FREESTREAM_VELOCITY * DIAMETER / s.flow.reynolds
    if not st.dof:  # fixed cylinder: nothing moves; keep finite placeholders
        return Derived(nu, math.inf, math.inf, math.inf, math.inf, 0.0, math.inf, 0.0, 0.0, 0.0)
    mass = st.mass if st.mass is not None else st.mass_ratio * DISPLACED_MASS
    if st.stiffness is not None:
        k_y = st.stiffness
    else:
        f_n = FREESTREAM_VELOCITY / (st.reduced_velocity * DIAMETER)
        k_y = mass * (2 * math.pi * f_n) ** 2
    f_n = math.sqrt(k_y / mass) / (2 * math.pi)
    k_x = k_y * st.frequency_ratio**2
    zeta = st.damping_ratio
    return Derived(
        nu=nu,
        mass=mass,
        mass_ratio=mass / DISPLACED_MASS,
        stiffness_y=k_y,
        stiffness_x=k_x,
        natural_frequency=f_n,
        reduced_velocity=FREESTREAM_VELOCITY / (f_n * DIAMETER),
        b=1.0 / mass,
        damping_y=2 * zeta * math.sqrt(k_y * mass),
        damping_x=2 * zeta * math.sqrt(k_x * mass),
    )


# ----------------------------------------------------------------------------- loading

# YAML parsing (bounded) and the one-line error messages live in vivsim.loading.
from .loading import parse_yaml, short  # noqa: E402,F401 - re-exported


def scenario_from_dict(data: dict) -> Scenario:
    from .limits import check_limits
    from .loading import validation_message

    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(validation_message(exc, Scenario)) from None
    except (RecursionError, OverflowError) as exc:
        raise ScenarioError(
            f"scenario too deeply nested or too large: {type(exc).__name__}"
        ) from None
    check_limits(scenario)
    return scenario


@dataclass(frozen=True)
class LoadedScenario:
    scenario: Scenario
    text: str
    path: Path | None

    @property
    def content_hash(self) -> str:
        """Hash of the resolved scenario (not its formatting): keys the report cache."""
        canonical = self.scenario.model_dump_json(by_alias=True)
        return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def load_text(text: str, path: Path | None = None) -> LoadedScenario:
    return LoadedScenario(scenario_from_dict(parse_yaml(text)), text, path)


def load(path: str | Path) -> LoadedScenario:
    from .loading import MAX_SCENARIO_CHARS, one_line

    p = Path(path)
    shown = one_line(p)
    try:
        with open(p, encoding="utf-8") as f:
            text = f.read(MAX_SCENARIO_CHARS + 1)  # bounded: a huge file fails fast
    except FileNotFoundError:
        raise ScenarioError(f"scenario file '{shown}' does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"scenario file '{shown}' is a directory") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"scenario file '{shown}' is not UTF-8 text") from None
    except OSError as exc:
        raise ScenarioError(f"scenario file '{shown}' cannot be read: {exc.strerror}") from None
    return load_text(text, p)


def with_overrides(loaded: LoadedScenario, **changes: Any) -> LoadedScenario:
    """A copy with dotted-key overrides, e.g. {"time.end": 10.0}; re-validated, text re-dumped."""
    data = loaded.scenario.model_dump(by_alias=True, exclude_unset=True)
    for dotted, value in changes.items():
        node = data
        parts = dotted.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    text = yaml.safe_dump(data, sort_keys=False)
    return LoadedScenario(scenario_from_dict(data), text, loaded.path)

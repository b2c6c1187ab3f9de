"""`controller.fmu`: the section's keys, and the FMU file it names read and checked against
them (vivsim.control.fmu runs it). Every problem with the file or the mapping is one
ValueError line when the scenario loads (a ScenarioError, exit 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pydantic import Field

from vivsim.common.errors import one_line
from vivsim.common.parameters import Strict
from vivsim.common.units import UNITS

INSTALL = 'pip install "vivsim[fmu]"'
#: the mapped signals, in the order the FMU is fed them: role -> (what the run gives, unit)
ROLES = {"y": ("y", "m"), "velocity": ("y'", "m/s"), "lift": ("the lift f_L", UNITS["force"])}


class FMUInputs(Strict):
    """`controller.fmu.inputs`: the FMU's input variable fed with each signal (null: none)."""

    y: str | None = Field("y", description="the FMU's Real input fed with y (m, positive +y); "
                          "null = not fed")  # fmt: skip
    velocity: str | None = Field("dy", description="the FMU's Real input fed with y' (m/s); "
                                 "null = not fed")  # fmt: skip
    lift: str | None = Field("lift", description="the FMU's Real input fed with the lift f_L "
                             f"({UNITS['force']}, positive +y); null = not fed")  # fmt: skip


class FMU(Strict):
    """`controller.fmu`: a co-simulation FMU (FMI 2.0) run by fmpy (vivsim.control.fmu)."""

    file: str | None = Field(None, description="the co-simulation FMU (FMI 2.0; kind fmu), "
                             "relative to the working directory")  # fmt: skip
    inputs: FMUInputs = Field(default_factory=FMUInputs,
                              description="the FMU's inputs fed with y, y' and f_L")
    output: str = Field("u", description="the FMU's Real output read as the command u "
                        f"({UNITS['force']}, positive +y)")  # fmt: skip
    start_values: dict[str, bool | int | float] = Field(
        default_factory=dict,
        description="values set on the FMU's parameters or unfed inputs before its "
        "initialization (name -> value)",
    )  # fmt: skip


def fmpy_module():
    """fmpy, or a one-line ValueError saying how to install it."""
    try:
        import fmpy
        import fmpy.fmi2  # noqa: F401 - the FMI 2.0 co-simulation API the run uses
    except ImportError:
        raise ValueError(f"controller.kind fmu needs fmpy, which is not installed: {INSTALL}")\
            from None  # fmt: skip
    return fmpy


@dataclass(frozen=True)
class Interface:
    """What a run needs of a checked FMU: its description, the value references of the fed
    inputs (in ROLES' order; None where not fed) and of the output, the start values."""

    path: str
    description: object  #: fmpy's ModelDescription
    inputs: tuple[int | None, ...]
    output: int
    start_values: tuple[tuple[str, int, object], ...]  #: (type, value reference, value)
    serializable: bool


def read_fmu(section: FMU) -> Interface:
    """The FMU `section.file` checked against the mapping: ValueError (one line) for a
    missing file, one that is no FMU, another FMI version, a model-exchange-only one, no
    binary for this platform, a mapped name it lacks or of the wrong causality or type, an
    unfed input, a start value it cannot take."""
    md = _description(section.file)
    mapping = _Mapping(md, f"the FMU '{one_line(section.file)}'")
    refs = mapping.inputs(section.inputs)
    output = mapping.signal("controller.fmu.output", section.output, "output")
    starts = tuple(mapping.start_value(name, value)
                   for name, value in section.start_values.items())  # fmt: skip
    unfed = [v.name for v in md.modelVariables if v.causality == "input"
             and v.name not in mapping.fed and v.name not in section.start_values]  # fmt: skip
    if unfed:
        raise ValueError(f"controller.fmu.inputs: {mapping.shown} has inputs that nothing "
                         f"feeds: {', '.join(unfed)} (map them in controller.fmu.inputs or "
                         "give them a value in controller.fmu.start_values)")  # fmt: skip
    cs = md.coSimulation
    serializable = bool(cs.canGetAndSetFMUstate and cs.canSerializeFMUstate)
    return Interface(str(section.file), md, refs, output, starts, serializable)


def _description(path: str):
    """fmpy's ModelDescription of the co-simulation FMU at `path` (checks the file)."""
    import zipfile

    where = f"controller.fmu.file: '{one_line(path)}'"
    p = Path(path)
    if not p.exists():
        raise ValueError(f"{where} does not exist")
    if p.is_dir():
        raise ValueError(f"{where} is a directory; give the .fmu file")
    if not zipfile.is_zipfile(p):
        raise ValueError(f"{where} is not an FMU (not a zip archive)")
    try:
        with zipfile.ZipFile(p) as z:
            names = set(z.namelist())
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{where} is not an FMU ({one_line(exc)[:100]})") from None
    if "modelDescription.xml" not in names:
        raise ValueError(f"{where} is not an FMU (no modelDescription.xml in the archive)")
    fmpy = fmpy_module()
    try:
        md = fmpy.read_model_description(str(p), validate=False)
    except Exception as exc:  # noqa: BLE001 - fmpy raises Exception for any bad description
        raise ValueError(f"{where} is not a valid FMU (modelDescription.xml: "
                         f"{one_line(exc)[:150]})") from None  # fmt: skip
    if md.fmiVersion != "2.0":
        raise ValueError(f"{where} is an FMI {md.fmiVersion} FMU; kind fmu runs FMI 2.0 "
                         "co-simulation FMUs (export one for FMI 2.0)")  # fmt: skip
    if md.coSimulation is None:
        raise ValueError(f"{where} is a model-exchange FMU; kind fmu needs a co-simulation "
                         "FMU (export it for co-simulation)")  # fmt: skip
    platforms = fmpy.supported_platforms(str(p))
    if fmpy.platform not in platforms:
        raise ValueError(f"{where} has no binary for this platform ({fmpy.platform}); it "
                         f"has: {', '.join(platforms) or 'none'}")  # fmt: skip
    return md


def _article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


#: what a start value of each FMI type must be, and how a message asks for it
_START_TYPES = {"Real": ((int, float), "a number"), "Integer": ((int,), "an integer"),
                "Boolean": ((bool,), "true or false")}  # fmt: skip


class _Mapping:
    """The scenario's names checked against the FMU's variables (`fed`: name -> role)."""

    def __init__(self, md, shown: str):
        self.md, self.shown = md, shown
        self.variables = {v.name: v for v in md.modelVariables}
        self.fed: dict[str, str] = {}

    def names(self, causality: str) -> str:
        found = [v.name for v in self.md.modelVariables if v.causality == causality]
        return ", ".join(found) if found else "none"

    def signal(self, key: str, name: str, causality: str) -> int:
        """The value reference of the Real `causality` variable `name`."""
        v = self.variables.get(name)
        listed = f"its {causality}s: {self.names(causality)}"
        if v is None:
            hint = ("; name yours with controller.fmu.inputs: {y: NAME, velocity: NAME, "
                    "lift: NAME}" if causality == "input" else "")  # fmt: skip
            raise ValueError(f"{key}: {self.shown} has no variable '{name}' ({listed}{hint})")
        if v.causality != causality:
            raise ValueError(f"{key}: '{name}' is {_article(v.causality)} variable of "
                             f"{self.shown}, not {_article(causality)} ({listed})")  # fmt: skip
        if v.type != "Real":
            raise ValueError(f"{key}: '{name}' is {_article(v.type)} variable of "
                             f"{self.shown}; the signals are Real")  # fmt: skip
        return v.valueReference

    def inputs(self, inputs: FMUInputs) -> tuple[int | None, ...]:
        """The value references of the inputs fed with ROLES' signals (None: not fed)."""
        refs = []
        for role in ROLES:
            name = getattr(inputs, role)
            if name is not None and name in self.fed:
                raise ValueError(f"controller.fmu.inputs.{role}: '{name}' is fed already "
                                 f"(with controller.fmu.inputs.{self.fed[name]})")  # fmt: skip
            if name is not None:
                self.fed[name] = role
            refs.append(None if name is None else
                        self.signal(f"controller.fmu.inputs.{role}", name, "input"))
        return tuple(refs)

    def start_value(self, name: str, value) -> tuple[str, int, object]:
        """(type, value reference, value) of a start value the FMU can take."""
        key = f"controller.fmu.start_values.{name}"
        v = self.variables.get(name)
        if v is None:
            raise ValueError(f"{key}: {self.shown} has no variable '{name}' (its parameters: "
                             f"{self.names('parameter')}; its inputs: {self.names('input')})")
        if v.causality not in ("parameter", "input"):
            raise ValueError(f"{key}: '{name}' is {_article(v.causality)} variable of "
                             f"{self.shown}; only parameters and inputs take start values")
        if name in self.fed:
            raise ValueError(f"{key}: '{name}' is fed by the run (controller.fmu.inputs."
                             f"{self.fed[name]})")  # fmt: skip
        if v.type not in _START_TYPES:
            raise ValueError(f"{key}: '{name}' is {_article(v.type)} variable; start values "
                             "are for Real, Integer and Boolean variables")  # fmt: skip
        types, wanted = _START_TYPES[v.type]
        if isinstance(value, bool) != (v.type == "Boolean") or not isinstance(value, types):
            raise ValueError(f"{key}: '{name}' is {_article(v.type)} variable; give {wanted}")
        return v.type, v.valueReference, value

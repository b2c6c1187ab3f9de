"""`controller.kind: fmu` (vivsim.control.fmu): a controller exported as an FMI 2.0
co-simulation FMU, run by fmpy. The FMUs are built here with pythonfmu (its prebuilt
binaries: no compiler), each from a small Python law.

Agreement: an FMU that is the PD law u = -(k_p y + k_d y') gives, sampled at each step's
start and held, the same run as the same law held at the same instants by a built-in
controller (a `policy` that is exactly linear) to round-off, and differs from the law
evaluated at every RK stage (`lqr`, u = -K [y, y']) by O(dt): the difference halves with dt.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from conftest import WAKE_FREE
from pythonfmu.builder import FmuBuilder

from vivsim.cli import app
from vivsim.common.errors import ScenarioError
from vivsim.common.parameters import file_digest
from vivsim.control.base import PAPER_PLANT
from vivsim.control.classical import lqr_gain
from vivsim.control.fmu import FMUController, FMUError
from vivsim.control.parameters import make_controller
from vivsim.output.result_file import Result
from vivsim.scenario import load_text, with_overrides
from vivsim.simulation.loop import Simulation

LAW = '''\
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class CLASSNAME(Fmi2Slave):
    """u = -(kp y + ki i + kd y'), i' = y: u is computed when read (direct feedthrough),
    the integral i advanced in do_step."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.kp, self.ki, self.kd = 2.0, 0.0, 1.0
        self.YNAME = self.DYNAME = self.LIFTNAME = self.i = 0.0
        for name in ("kp", "ki", "kd"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        for name in ("YNAME", "DYNAME", "LIFTNAME"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(Real("i", causality=Fmi2Causality.local))
        self.register_variable(Real("UNAME", causality=Fmi2Causality.output,
                                    getter=lambda: -self.kp * self.YNAME - self.ki * self.i
                                    - self.kd * self.DYNAME))

    def do_step(self, current_time, step_size):
        self.i += self.YNAME * step_size
        return True
'''

STEPPED = '''\
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Stepped(Fmi2Slave):
    """u = -(2 y + y'), computed in do_step only (no direct feedthrough)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = self.dy = self.lift = self.u = 0.0
        for name in ("y", "dy", "lift"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(Real("u", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.u = -2.0 * self.y - self.dy
        return True
'''

FAULTY = '''\
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Faulty(Fmi2Slave):
    """u = -y; do_step raises from fail_at on; u is nan with give_nan."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fail_at, self.give_nan = 1e9, False
        self.y = self.dy = self.lift = 0.0
        self.register_variable(Real("fail_at", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        self.register_variable(Boolean("give_nan", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.tunable))
        for name in ("y", "dy", "lift"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        self.register_variable(Real("u", causality=Fmi2Causality.output,
                                    getter=lambda: math.nan if self.give_nan else -self.y))

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_at:
            raise RuntimeError("boom in the controller")
        return True
'''


def _law(name: str, y="y", dy="dy", lift="lift", u="u") -> str:
    """LAW with these names (DYNAME before YNAME, which it contains)."""
    text = LAW
    for token, value in (("CLASSNAME", name), ("LIFTNAME", lift), ("DYNAME", dy),
                         ("YNAME", y), ("UNAME", u)):  # fmt: skip
        text = text.replace(token, value)
    return text


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """name -> path of the FMUs the tests run (each module name once: pythonfmu imports an
    FMU's script by its name into this process)."""
    src, out = tmp_path_factory.mktemp("src"), tmp_path_factory.mktemp("fmu")
    scripts = {
        "pd": (_law("PD"), {}),  # no state serialization: a checkpoint replays its samples
        "pd_serial": (_law("PDSerial"), {"canGetAndSetFMUstate": True,
                                         "canSerializeFMUstate": True}),
        "renamed": (_law("Renamed", y="pos", dy="vel", lift="fl", u="force"), {}),
        "stepped": (STEPPED, {}),
        "faulty": ("import math\n" + FAULTY, {}),
    }
    built = {}
    for name, (text, options) in scripts.items():
        script = src / f"vivsim_test_{name}.py"
        script.write_text(text)
        built[name] = FmuBuilder.build_FMU(script, dest=out / f"{name}.fmu", **options)
    return built


BASE = WAKE_FREE.replace("time: {end: 40.0}", "time: {end: 60.0}").replace(
    "checkpoint_every: 10.0", "checkpoint_every: 0.0")


def _scenario(file, start=20.0, fmu=None, **keys):
    """BASE with the FMU `file` (and its other `controller.fmu` keys) from `start`."""
    section = {"kind": "fmu", "start": start, "fmu": {"file": str(file), **(fmu or {})}}
    text = BASE + f"controller: {json.dumps(section)}\n"  # JSON is YAML
    return with_overrides(load_text(text), **keys)


def _run(loaded) -> dict:
    sim = Simulation(loaded)
    sim.run()
    return sim.timeseries()


def _pd_gains(kp, kd) -> dict:
    return {"start_values": {"kp": kp, "kd": kd}}


# -- agreement with the built-in laws -------------------------------------------------------
def test_the_fmu_pd_law_is_the_same_law_held_by_a_builtin_controller(fmus, tmp_path):
    """The FMU and a `policy` that is exactly u = -(kp y + kd y') (relu(a) - relu(-a) = a),
    decided at every step's start and held: the same run to round-off (observed max |dy|
    6e-17 m, 3e-16 of the amplitude; the bound 1e-12: they differ only in the order of a
    few floating-point operations, which a damped closed loop does not amplify)."""
    kp, kd = 3.0, 2.0
    fmu = _run(_scenario(fmus["pd"], fmu=_pd_gains(kp, kd)))
    scale = 100.0  # the policy's action_scale; |u| stays far below it
    w = np.array([[-kp, -kd, 0.0], [kp, kd, 0.0]]) / scale
    np.savez(tmp_path / "pd.npz", W0=w, b0=np.zeros(2), W1=np.array([[1.0, -1.0]]),
             b1=np.zeros(1), activation=np.array("relu"), obs_scale=np.ones(3),
             action_scale=np.array(scale), control_every=np.array(1e-9))  # fmt: skip
    policy = _run(_scenario(fmus["pd"], **{"controller.kind": "policy",
                                          "controller.policy.file": str(tmp_path / "pd.npz")}))
    on = fmu["t"] >= 20.0
    assert np.all(fmu["u"][~on] == 0.0) and np.max(np.abs(fmu["u"][on])) > 0.1
    amplitude = np.max(np.abs(fmu["y"]))
    assert np.max(np.abs(fmu["y"] - policy["y"])) <= 1e-12 * amplitude
    assert np.max(np.abs(fmu["u"] - policy["u"])) <= 1e-12 * np.max(np.abs(fmu["u"]))
    late = fmu["t"] >= 50.0
    assert np.max(np.abs(fmu["y"][late])) < 0.5 * np.max(np.abs(fmu["y"][~on]))  # it acts


def test_the_held_fmu_converges_to_the_law_at_every_rk_stage_at_first_order(fmus):
    """u = -K_lqr [y, y'] from the FMU (held over each step) against `lqr` (the same law
    at every RK stage): max |y_fmu - y_lqr| after switch-on halves with dt (observed
    1.61e-3 and 8.10e-4 m at dt = 0.02 and 0.01 s, ratio 1.99; 0.7 % of the amplitude at
    0.02 s, bound 2 %)."""
    gain = lqr_gain(PAPER_PLANT)[0]
    differences = []
    for dt in (0.02, 0.01):
        held = _run(_scenario(fmus["pd"], fmu=_pd_gains(float(gain[0]), float(gain[1])),
                              **{"fluid.dt": dt}))  # fmt: skip
        staged = _run(_scenario(fmus["pd"], **{"fluid.dt": dt, "controller.kind": "lqr"}))
        on = held["t"] >= 20.0
        differences.append(np.max(np.abs(held["y"][on] - staged["y"][on])))
        assert differences[-1] < 0.02 * np.max(np.abs(staged["y"]))
    assert differences[0] / differences[1] == pytest.approx(2.0, abs=0.15)


def test_other_variable_names_are_mapped(fmus):
    """The same law with inputs pos, vel, fl and output force: the same run, bit for bit."""
    default = _run(_scenario(fmus["pd"], fmu=_pd_gains(3.0, 2.0)))
    mapped = _run(_scenario(fmus["renamed"], fmu={
        **_pd_gains(3.0, 2.0), "inputs": {"y": "pos", "velocity": "vel", "lift": "fl"},
        "output": "force"}))  # fmt: skip
    for name in ("y", "u"):
        np.testing.assert_array_equal(default[name], mapped[name])


# -- how it is stepped ---------------------------------------------------------------------
def _controller(path, **keys) -> FMUController:
    c = make_controller("fmu", PAPER_PLANT, start=0.0, fmu={"file": str(path), **keys})
    assert isinstance(c, FMUController)
    return c


def test_sampled_at_the_step_start_and_held_with_saturation(fmus):
    """Direct feedthrough: the command is the law of the step's start sample, held
    (evaluate gives it at every stage), saturated at max_force."""
    c = make_controller("fmu", PAPER_PLANT, start=0.0, max_force=0.5,
                        fmu={"file": str(fmus["pd"])})  # fmt: skip
    z = c.initial_state()
    c.begin_step(0.0, 0.1, 0.05, 0.3, z)
    assert c.command == pytest.approx(-(2.0 * 0.1 + 1.0 * 0.05), rel=1e-15)
    for y in (0.1, 7.0):  # the stage's own y does not change the held command
        assert c.evaluate(0.01, y, 0.0, 0.0, z).u == c.command
    c.begin_step(0.02, 1.0, 0.0, 0.0, z)
    assert c.command == -2.0 and c.evaluate(0.02, 1.0, 0.0, 0.0, z).u == -0.5
    c.close()


def test_an_fmu_without_feedthrough_lags_one_step(fmus):
    """An FMU that updates u only in fmi2DoStep gives at t_n what it computed from the
    sample of t_(n-1)."""
    c = _controller(fmus["stepped"])
    z = c.initial_state()
    c.begin_step(0.0, 1.0, 0.0, 0.0, z)
    assert c.command == 0.0  # its initial output
    c.begin_step(0.02, 5.0, 1.0, 0.0, z)
    assert c.command == -2.0  # the law of (y, y') = (1, 0), the sample of t = 0
    c.begin_step(0.04, 0.0, 0.0, 0.0, z)
    assert c.command == -11.0
    folder = c._holder[0].folder
    c.close()
    assert folder and not os.path.exists(folder)


@pytest.mark.parametrize("name", ["pd", "pd_serial"])
def test_a_run_resumes_from_a_checkpoint_bit_for_bit(fmus, name):
    """With an integral state in the FMU (ki > 0), sensor noise and saturation: a run
    checkpointed and resumed equals the straight one, whether the FMU serializes its state
    (pd_serial) or its samples are replayed (pd)."""
    sc = _scenario(fmus[name], start=10.0, fmu={"start_values": {"kp": 3.0, "ki": 1.0,
                                                                  "kd": 2.0}}, **{
        "time.end": 30.0, "controller.sensor_noise": 1e-3, "controller.max_force": 0.3})
    # fmt: skip
    straight = Simulation(sc)
    straight.run()
    first = Simulation(sc)
    first.run(end=20.0)
    arrays = {k: np.array(v, copy=True) for k, v in first.checkpoint_arrays().items()}
    assert ("controller/fmu_state" in arrays) == (name == "pd_serial")
    resumed = Simulation(sc)
    resumed.restore(arrays)
    resumed.run()
    a, b = straight.timeseries(), resumed.timeseries()
    assert np.max(np.abs(a["u"])) == pytest.approx(0.3)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    fresh = Simulation(sc)  # without the FMU's state the integral restarts: another run
    fresh.restore({k: v for k, v in arrays.items()
                   if k not in ("controller/fmu_state", "controller/samples")}
                  | {"controller/command": np.array([0.0, math.nan])})  # fmt: skip
    fresh.run()
    assert not np.array_equal(fresh.timeseries()["y"], a["y"])


# -- the cache key -------------------------------------------------------------------------
def test_the_fmu_file_content_is_in_the_scenario_hash(fmus, tmp_path):
    path = tmp_path / "c.fmu"
    path.write_bytes(fmus["pd"].read_bytes())
    first = _scenario(path)
    # the wake calibration that `auto` picked is an input too
    assert "controller.fmu.file" in first.inputs()
    digest = first.content_hash
    assert _scenario(path).content_hash == digest
    path.write_bytes(fmus["pd_serial"].read_bytes())  # another FMU under the same name
    assert _scenario(path).content_hash != digest
    other = _scenario(path, fmu={"start_values": {"kp": 5.0}})
    assert other.content_hash != _scenario(path).content_hash


# -- errors --------------------------------------------------------------------------------
def _rezip(source, target, edit) -> str:
    """A copy of the FMU `source` whose entries `edit(name, data)` rewrites (None: left out)."""
    with zipfile.ZipFile(source) as z, zipfile.ZipFile(target, "w") as out:
        for name in z.namelist():
            data = edit(name, z.read(name))
            if data is not None:
                out.writestr(name, data)
    return str(target)


FMI3 = b"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{0}">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
"""


def _bad_file(kind: str, fmus, tmp_path) -> str:
    path = tmp_path / "c.fmu"
    if kind == "missing":
        return str(path)
    if kind == "folder":
        path.mkdir()
    elif kind == "text":
        path.write_text("not a zip\n")
    elif kind == "no-description":
        return _rezip(fmus["pd"], path, lambda n, d: None if n == "modelDescription.xml" else d)
    elif kind == "bad-xml":
        return _rezip(fmus["pd"], path,
                      lambda n, d: b"<fmiModel" if n == "modelDescription.xml" else d)
    elif kind == "model-exchange":
        def me(name, data):
            if name != "modelDescription.xml":
                return data
            return re.sub(rb"<CoSimulation [^>]*/>", b'<ModelExchange modelIdentifier="PD"/>',
                          data)

        return _rezip(fmus["pd"], path, me)
    elif kind == "fmi3":
        return _rezip(fmus["pd"], path, lambda n, d: FMI3 if n == "modelDescription.xml" else d)
    elif kind == "no-binary":
        return _rezip(fmus["pd"], path, lambda n, d: None if "linux" in n else d)
    return str(path)


@pytest.mark.parametrize("kind, message", [
    ("missing", "does not exist"),
    ("folder", "is a directory"),
    ("text", r"is not an FMU \(not a zip archive\)"),
    ("no-description", r"is not an FMU \(no modelDescription.xml in the archive\)"),
    ("bad-xml", r"is not a valid FMU \(modelDescription.xml: "),
    ("model-exchange", "is a model-exchange FMU; kind fmu needs a co-simulation FMU"),
    ("fmi3", "is an FMI 3.0 FMU; kind fmu runs FMI 2.0 co-simulation FMUs"),
    ("no-binary", r"has no binary for this platform \(linux64\); it has: win64"),
])  # fmt: skip
def test_a_bad_fmu_file_is_one_line(fmus, tmp_path, kind, message):
    file = _bad_file(kind, fmus, tmp_path)
    with pytest.raises(ScenarioError, match=message) as err:
        _scenario(file)
    assert str(err.value).startswith("controller.fmu.file: '") and "\n" not in str(err.value)


@pytest.mark.parametrize("keys, message", [
    ({"inputs": {"velocity": "v_y"}},
     r"controller.fmu.inputs.velocity: the FMU '.*' has no variable 'v_y' \(its inputs: y, dy, "
     r"lift; name yours with controller.fmu.inputs: \{y: NAME, velocity: NAME, lift: NAME\}"),
    ({"output": "force"},
     r"controller.fmu.output: the FMU '.*' has no variable 'force' \(its outputs: u\)"),
    ({"output": "kp"},
     r"controller.fmu.output: 'kp' is a parameter variable of the FMU '.*', not an output "
     r"\(its outputs: u\)"),
    ({"inputs": {"y": "u"}},
     r"controller.fmu.inputs.y: 'u' is an output variable of the FMU '.*', not an input "
     r"\(its inputs: y, dy, lift\)"),
    ({"inputs": {"lift": "y"}},
     r"controller.fmu.inputs.lift: 'y' is fed already \(with controller.fmu.inputs.y\)"),
    ({"inputs": {"lift": None}},
     r"controller.fmu.inputs: the FMU '.*' has inputs that nothing feeds: lift \(map them"),
    ({"start_values": {"kq": 1.0}},
     r"controller.fmu.start_values.kq: the FMU '.*' has no variable 'kq' \(its parameters: "
     r"kp, ki, kd; its inputs: y, dy, lift\)"),
    ({"start_values": {"u": 1.0}},
     "controller.fmu.start_values.u: 'u' is an output variable of the FMU .*; only parameters"),
    ({"start_values": {"kp": True}},
     "controller.fmu.start_values.kp: 'kp' is a Real variable; give a number"),
    ({"start_values": {"y": 1.0}},
     r"controller.fmu.start_values.y: 'y' is fed by the run \(controller.fmu.inputs.y\)"),
])  # fmt: skip
def test_a_mapping_the_fmu_does_not_fit_is_one_line(fmus, keys, message):
    with pytest.raises(ScenarioError, match=message) as err:
        _scenario(fmus["pd"], fmu=keys)
    assert "\n" not in str(err.value)


def test_an_unfed_input_may_be_given_a_value(fmus):
    loaded = _scenario(fmus["pd"], fmu={"inputs": {"lift": None},
                                        "start_values": {"lift": 0.0}})
    assert loaded.scenario.controller.fmu.inputs.lift is None


def test_kind_fmu_needs_a_file_and_fmpy(fmus, monkeypatch):
    with pytest.raises(ScenarioError, match="controller.fmu.file: required for kind 'fmu'"):
        load_text(BASE + "controller: {kind: fmu}\n")
    monkeypatch.setitem(sys.modules, "fmpy", None)  # as if not installed
    with pytest.raises(ScenarioError, match=r'needs fmpy, which is not installed: pip install '
                       r'"vivsim\[fmu\]"') as err:  # fmt: skip
        _scenario(fmus["pd"])
    assert "\n" not in str(err.value)


def test_the_cli_runs_an_fmu_exits_2_for_a_bad_one_and_1_for_a_failing_one(
        fmus, runner, write_scenario, tmp_path):  # fmt: skip
    def run(text, out=tmp_path / "r.h5"):
        result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(out), "-q"])
        line = result.output.strip()
        if result.exit_code != 0:  # an error is one line
            assert len(line.splitlines()) == 1 and "Traceback" not in line, result.output
        return result.exit_code, line

    short = BASE.replace("time: {end: 60.0}", "time: {end: 12.0}")
    good = tmp_path / "good.h5"
    code, line = run(short + f"controller: {{kind: fmu, start: 5.0, fmu: {{file: "
                     f"'{fmus['pd']}'}}}}\n", good)  # fmt: skip
    assert code == 0, line
    recorded = json.loads(str(Result(good).attrs["inputs"]))
    assert recorded["controller.fmu.file"] == file_digest(fmus["pd"])
    code, line = run(short + "controller: {kind: fmu, start: 5.0, fmu: {file: nothere.fmu}}\n")
    assert code == 2 and "controller.fmu.file: 'nothere.fmu' does not exist" in line
    # a process of its own: pythonfmu's FMUs run their Python in the host's interpreter,
    # and one that raised in its do_step can crash the host's collector later (cppfmu #3,
    # a pythonfmu matter; compiled FMUs, Simulink's among them, share no interpreter)
    failing = write_scenario(short + f"controller: {{kind: fmu, start: 5.0, fmu: {{file: "
                             f"'{fmus['faulty']}', start_values: {{fail_at: 8.0}}}}}}\n")
    proc = subprocess.run([sys.executable, "-m", "vivsim", "run", str(failing), "--out",
                           str(tmp_path / "f.h5"), "-q"], capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    code, line = proc.returncode, (proc.stdout + proc.stderr).strip()
    assert code == 1 and len(line.splitlines()) == 1 and "Traceback" not in line, line
    assert re.search(r"the FMU '.*faulty.fmu' failed in fmi2DoStep at t = 8\.0\d* s: .*"
                     r"boom in the controller", line), line


def test_an_fmu_output_that_is_not_finite_is_one_line(fmus):
    sim = Simulation(_scenario(fmus["faulty"], start=5.0, fmu={"start_values": {
        "give_nan": True}}, **{"time.end": 10.0}))  # fmt: skip
    with pytest.raises(FMUError, match=r"gave nan for its output 'u' at t = 5\.0\d* s") as err:
        sim.run()
    assert "\n" not in str(err.value) and FMUError.exit_code == 1

"""A result is reused only when every input is the same (issue 29, item 1): the content of
every file a scenario names (a policy, a calibration, a plug-in's code) is in its hash,
so changing one reruns, and the file records what it was made from."""

from __future__ import annotations

import json
import shutil
import sys

import numpy as np
import pytest
import yaml
from conftest import ROOT, WAKE_FREE

from vivsim.cli import app
from vivsim.output.result_file import Result
from vivsim.scenario import load_text

pytestmark = pytest.mark.reliability

POLICY_RUN = WAKE_FREE + (
    "controller: {kind: policy, start: 10.0, policy: {file: 'POLICY'}}\n"
)


def _run(runner, scenario, out, *extra):
    result = runner.invoke(app, ["run", str(scenario), "--out", str(out), "--json", "-q", *extra])
    assert result.exit_code == 0, result.output
    return json.loads(result.output.strip().splitlines()[-1])


def _refused_then_forced(runner, scenario, out):
    """A changed input: the stored result is not reused, and not overwritten unasked."""
    refused = runner.invoke(app, ["run", str(scenario), "--out", str(out), "-q"])
    assert refused.exit_code == 2 and "input file" in refused.output, refused.output
    return _run(runner, scenario, out, "--force")


def test_a_replaced_policy_file_reruns(runner, write_scenario, tmp_path):
    policy = tmp_path / "policy.npz"
    shutil.copy(ROOT / "examples" / "ppo_policy.npz", policy)
    scenario = write_scenario(POLICY_RUN.replace("POLICY", str(policy)))
    out = tmp_path / "run.h5"
    first = _run(runner, scenario, out)
    assert _run(runner, scenario, out)["reused"]  # the same file: reused
    with np.load(policy) as f:
        arrays = {k: f[k] for k in f.files}
    arrays["action_scale"] = np.array(0.0)  # a policy that never acts
    np.savez(policy, **arrays)
    again = _refused_then_forced(runner, scenario, out)
    assert not again["reused"]
    assert again["summary"]["y_max_controlled"] != first["summary"]["y_max_controlled"]
    recorded = json.loads(str(Result(out).attrs["inputs"]))
    # and the calibration that `fluid.wake.calibration: auto` picked for the paper's cylinder
    assert sorted(recorded) == ["controller.policy.file", "fluid.wake.calibration"]


def test_an_edited_calibration_file_reruns(runner, write_scenario, tmp_path):
    calibration = tmp_path / "cal.yaml"
    shutil.copy(ROOT / "vivsim" / "data" / "calibrations" / "paper-re150.yaml", calibration)
    text = WAKE_FREE.replace("time: {end: 40.0}", "time: {end: 10.0}").replace(
        "{model: wake-oscillator}", f"{{model: wake-oscillator, wake: {{calibration: '{calibration}'}}}}")
    scenario, out = write_scenario(text), tmp_path / "run.h5"
    _run(runner, scenario, out)
    assert _run(runner, scenario, out)["reused"]
    doc = yaml.safe_load(calibration.read_text())
    doc["coefficients"]["stall"] = 0.5 * doc["coefficients"]["stall"]
    calibration.write_text(yaml.safe_dump(doc))
    assert not _refused_then_forced(runner, scenario, out)["reused"]


@pytest.fixture
def toy_plugin(tmp_path, monkeypatch):
    """The test plug-in, 'installed' from a copy whose source the test may edit."""
    package = tmp_path / "pkg"
    shutil.copytree(ROOT / "tests" / "plugin_pkg" / "vivsim_toy_plugin",
                    package / "vivsim_toy_plugin")  # fmt: skip
    dist = tmp_path / "site" / "vivsim_toy_plugin-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: vivsim-toy-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[vivsim.controllers]\ntoy-damper = vivsim_toy_plugin:ToyDamper\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.syspath_prepend(str(package))
    yield package / "vivsim_toy_plugin" / "__init__.py"
    sys.modules.pop("vivsim_toy_plugin", None)


def test_a_changed_plugin_changes_the_hash(toy_plugin):
    text = WAKE_FREE + "controller: {kind: toy-damper, start: 20.0, options: {gain: 3.0}}\n"
    before = load_text(text).content_hash
    assert load_text(text).content_hash == before  # stable while nothing changes
    toy_plugin.write_text(toy_plugin.read_text() + "\n# a new line of the plug-in's code\n")
    assert load_text(text).content_hash != before


def test_a_scenario_without_input_files_keeps_its_hash():
    """No file named, no digest appended: the hashes of stored results stay valid."""
    import hashlib

    from vivsim.scenario.files import HASH_EXCLUDED

    # (the wake model's default, calibration: auto, names the calibration it picks)
    loaded = load_text(WAKE_FREE.replace("{model: wake-oscillator}",
                                         "{model: wake-oscillator, wake: {calibration: null}}"))
    canonical = loaded.scenario.model_dump_json(by_alias=True, exclude=HASH_EXCLUDED)
    assert loaded.inputs() == {}
    assert loaded.content_hash == hashlib.sha256(canonical.encode()).hexdigest()[:16]

"""The CLI end to end on the wake oscillator: run, summary, plot, exit codes."""

from __future__ import annotations

from conftest import WAKE_FREE

from vivsim.cli import app


def test_run_prints_summary_and_plot_writes_pngs(runner, write_scenario, tmp_path):
    path = write_scenario(WAKE_FREE)
    out = tmp_path / "res" / "free.h5"
    result = runner.invoke(app, ["run", str(path), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    assert "y_max / D" in result.output and out.exists()
    # a moving body: its lift's dominant frequency, not 'St' (the fixed cylinder's)
    assert "dominant C_L frequency" in result.output and "St " not in result.output
    result = runner.invoke(app, ["plot", str(out), "--out", str(tmp_path / "png")])
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in (tmp_path / "png").iterdir())
    assert names == [
        "wake-free_forces.png",
        "wake-free_orbit.png",
        "wake-free_x.png",
        "wake-free_y.png",
    ]


def test_end_override_and_directory_output(runner, write_scenario, tmp_path):
    path = write_scenario(WAKE_FREE)
    result = runner.invoke(app, ["run", str(path), "--out", str(tmp_path), "--end", "5", "-q"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "wake-free.h5").exists()


def test_bad_arguments_exit_2(runner, write_scenario, tmp_path):
    path = write_scenario(WAKE_FREE)
    result = runner.invoke(app, ["run", str(path), "--end", "-3", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--end" in result.output
    result = runner.invoke(app, ["plot", str(tmp_path / "missing.h5")])
    assert result.exit_code == 2 and "does not exist" in result.output
    result = runner.invoke(app, ["run", str(path), "--resume", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "no checkpoint" in result.output


def test_animate_writes_a_gif_of_a_small_navier_stokes_run(runner, write_scenario, tmp_path):
    text = WAKE_FREE.replace(
        "fluid: {model: wake-oscillator}",
        "fluid: {model: navier-stokes, grid: {n_theta: 48, n_r: 24, r_outer: 10}}",
    ).replace("end: 40.0", "end: 2.0").replace("fields_every: 0", "fields_every: 0.5")
    out = tmp_path / "ns.h5"
    result = runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["animate", str(out), "--out", str(tmp_path / "w.gif")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "w.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    result = runner.invoke(app, ["animate", str(tmp_path / "ns.h5").replace("ns.h5", "none.h5")])
    assert result.exit_code == 2

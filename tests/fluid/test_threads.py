"""Issue 13, both cores in one run: the Navier-Stokes kernels run on `fluid.threads`
threads (numba prange over radial rows, the direct solver over Fourier modes and FFT rows)
and give bit-identical results for any thread count; the count is restored after a step,
a checkpoint resumes with another count, and a sweep's pool never oversubscribes the cores."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from conftest import WAKE_FREE
from serial_kernels import KERNELS, REFERENCES, kernel_outputs, serial_compile

from vivsim.batch.sweep import threads_per_worker, with_pool_threads
from vivsim.body.base import BodyMotion
from vivsim.cli import app
from vivsim.common.cores import available_cores
from vivsim.common.errors import ScenarioError
from vivsim.fluid.navier_stokes import poisson
from vivsim.fluid.navier_stokes.grid import PolarGrid
from vivsim.fluid.navier_stokes.model import NavierStokes
from vivsim.fluid.navier_stokes.threads import kernel_threads
from vivsim.output.result_file import Result
from vivsim.scenario import load_text, with_overrides
from vivsim.simulation.loop import Simulation

pytestmark = [pytest.mark.verification, pytest.mark.slow]

NS = """\
name: ns-threads
flow: {reynolds: 150}
fluid: {model: navier-stokes, grid: {n_theta: 48, n_r: 24, r_outer: 10}}
structure: {dof: [x, y], mass: 1.571, stiffness: 2.48}
time: {end: 100.0}
output: {fields_every: 0, checkpoint_every: 0}
"""
two_threads = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                 reason="numba's thread pool has one thread here")  # fmt: skip


def _simulation(threads: int | None) -> Simulation:
    return Simulation(with_overrides(load_text(NS), **{"fluid.threads": threads}))


def _steps(sim: Simulation, n: int) -> Simulation:
    sim.run(end=(sim.step_index + n) * sim.dt)  # n more steps, sampled as a run is
    return sim


def _outcome(sim: Simulation) -> dict[str, np.ndarray]:
    out = {f"timeseries/{k}": np.asarray(v) for k, v in sim.timeseries().items()}
    out.update({f"fluid/{k}": v for k, v in sim.fluid.state().items()})
    out["q"] = sim.state.body
    return out


def _assert_identical(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    different = [k for k in a if not np.array_equal(a[k], b[k], equal_nan=True)]
    assert not different, f"differ between thread counts: {different}"


@two_threads
def test_two_dof_run_is_bit_identical_on_one_and_two_threads():
    one, two = (_outcome(_steps(_simulation(t), 60)) for t in (1, 2))
    assert len(one["timeseries/t"]) > 10 and np.abs(one["timeseries/y"]).max() > 0
    _assert_identical(one, two)


@two_threads
def test_each_parallel_kernel_equals_its_serial_compile():
    """prange is range in a serial compile of the same source: the step's parallel kernels
    must give its bits exactly, on 1 and 2 threads (no thread-dependent reduction or
    rounding); the fused passes must equal the reference kernels they fuse."""
    parallel = {name: getattr(module, name) for name, module in KERNELS.items()}
    serial = {name: f if name in REFERENCES else serial_compile(name, KERNELS[name])
              for name, f in parallel.items()}  # fmt: skip
    reference = kernel_outputs(serial, 1)
    assert np.array_equal(reference["hr fused"], reference["hr True"])  # one pass = two
    assert np.array_equal(reference["ht fused"], reference["ht True"])
    # the step's fused passes = the kernels they fuse
    assert np.array_equal(reference["rhs fused ur"], reference["rhs_ur"])
    assert np.array_equal(reference["rhs fused ut"], reference["rhs_ut"])
    assert np.array_equal(reference["ur, p fused"], reference["ur"])
    assert np.array_equal(reference["ut, p fused"], reference["ut"])
    assert np.array_equal(reference["p fused"], reference["p + phi"])
    # the step's Poisson right-hand side: divided inside the pass = divided after it
    assert np.array_equal(reference["div / dt"], reference["div"] / 0.003)
    before = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            _assert_identical(reference, kernel_outputs(parallel, threads))
    finally:
        numba.set_num_threads(before)


def test_thread_setting_is_restored_after_a_step():
    model = NavierStokes(150.0, n_theta=32, n_r=16, r_outer=10.0, threads=2)
    dt = model.stable_dt()
    model.set_time_step(dt)
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        model.advance(0.0, dt, BodyMotion(vy=0.1))
        model.stable_dt()
        model.correct(BodyMotion(vy=0.2))
        assert numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(before)
    with kernel_threads(min(2, numba.config.NUMBA_NUM_THREADS)) as _:
        assert numba.get_num_threads() == min(2, numba.config.NUMBA_NUM_THREADS)
    assert numba.get_num_threads() == before


def test_threads_default_and_validation(monkeypatch):
    """Unset: one thread below the crossover grid size, else the cores available to the
    process (its affinity), within numba's pool."""
    from vivsim.fluid.navier_stokes import threads

    cores = min(available_cores(), numba.config.NUMBA_NUM_THREADS)
    assert NavierStokes(150.0, n_theta=32, n_r=16, r_outer=10.0).threads == 1
    assert threads.default_threads(threads.THREADS_MIN_CELLS - 1) == 1
    assert threads.default_threads(threads.THREADS_MIN_CELLS) == available_cores()
    assert threads.default_threads(None) == available_cores()
    monkeypatch.setattr(threads, "THREADS_MIN_CELLS", 0)  # every grid above the crossover
    assert NavierStokes(150.0, n_theta=32, n_r=16, r_outer=10.0).threads == cores
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="threads must be an integer >= 1"):
            NavierStokes(150.0, n_theta=32, n_r=16, r_outer=10.0, threads=bad)


def test_zero_threads_is_one_clear_line(runner):
    with pytest.raises(ScenarioError) as err:
        load_text(NS.replace("r_outer: 10}", "r_outer: 10}, threads: 0"))
    message = str(err.value)
    assert "\n" not in message and "fluid.threads" in message and "0" in message
    result = runner.invoke(app, ["validate", "demo", "--set", "fluid.threads=0"])
    assert result.exit_code == 2 and "fluid.threads" in result.output
    assert len(result.output.strip().splitlines()) == 1
    assert runner.invoke(app, ["run", "demo", "--threads", "0"]).exit_code == 2


def test_threads_are_not_in_the_hash_or_the_checkpoint_identity():
    """A result or checkpoint of one thread count serves another (the numbers are equal)."""
    base = load_text(NS)
    assert with_overrides(base, **{"fluid.threads": 2}).content_hash == base.content_hash
    assert "threads" not in NavierStokes(150.0, n_theta=32, n_r=16, r_outer=10.0).settings()


@two_threads
def test_checkpoint_of_two_threads_resumes_on_one_exactly():
    straight = _steps(_simulation(1), 30)
    first = _steps(_simulation(2), 15)
    resumed = _simulation(1)
    resumed.restore(first.checkpoint_arrays())
    _assert_identical(_outcome(straight), _outcome(_steps(resumed, 15)))


def test_threads_per_worker_never_oversubscribes():
    assert threads_per_worker(1, 2) == 2
    assert threads_per_worker(2, 2) == 1
    assert threads_per_worker(3, 2) == 1  # more workers than cores: one thread each
    assert threads_per_worker(3, 16) == 5
    for workers in range(1, 20):
        for cores in range(1, 33):
            t = threads_per_worker(workers, cores)
            assert t >= 1 and (workers * t <= cores or t == 1)


def test_pool_sets_unset_threads_and_warns_once_for_explicit_oversubscription():
    ns, explicit = load_text(NS), with_overrides(load_text(NS), **{"fluid.threads": 2})
    wake = load_text(WAKE_FREE)
    points = with_pool_threads([ns, explicit, wake], workers=2, cores=4)
    assert [p.scenario.fluid.threads for p in points] == [2, 2, None]
    assert points[0].content_hash == ns.content_hash  # reuse of finished points still works
    assert with_pool_threads([ns], workers=1, cores=4)[0].scenario.fluid.threads is None
    with pytest.warns(UserWarning, match="oversubscribe") as record:
        with_pool_threads([explicit, explicit], workers=3, cores=4)
    assert len(record) == 1


def test_run_threads_option_is_the_fluid_threads_override(runner, tmp_path):
    out = tmp_path / "w.h5"
    text = tmp_path / "w.yaml"
    text.write_text(WAKE_FREE.replace("end: 40.0", "end: 2.0"))
    result = runner.invoke(app, ["run", str(text), "--out", str(out), "--threads", "1", "-q"])
    assert result.exit_code == 0, result.output
    stored = load_text(Result(out).scenario_text)
    assert stored.scenario.fluid.threads == 1


@pytest.mark.parametrize("n_r", [24, 2 * poisson.ROW_BLOCK + 6])
def test_kernel_fft_solves_equal_numpys_on_any_thread_count(n_r):
    """The direct solvers' FFTs run inside numba kernels (rocket-fft), split in row blocks
    (fourier_tridiagonal_solve) or one solve per thread (solve_two): each must give the
    bits of numpy.fft around the mode sweeps, on 1 and 2 threads; a one-thread solve runs
    its rows in blocks of ROW_BLOCK (n_r = 24: one block; 70: two whole and a part)."""
    rng = np.random.default_rng(3)
    g = PolarGrid(48, n_r, 10.0, None)
    lo, mid, hi, eth = poisson.poisson_coefficients(g)
    inv, cp = poisson.thomas_factors(lo, mid, hi, eth, poisson.theta_eigenvalues(48), True)
    inv2, cp2 = poisson.thomas_factors(lo, mid - 3.0, hi, eth, poisson.theta_eigenvalues(48),
                                       False)  # fmt: skip
    rhs, rhs2 = rng.standard_normal((n_r, 48)), rng.standard_normal((n_r, 48))

    def by_numpy(b, inv, cp, pin):
        modes = np.fft.rfft(b, axis=1)
        poisson.thomas_solve(modes, lo, inv, cp, pin, 1)
        return np.fft.irfft(modes, n=48, axis=1)

    before = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            out = poisson.fourier_tridiagonal_solve(rhs, lo, inv, cp, True, threads,
                                                    np.empty_like(rhs))  # fmt: skip
            assert np.array_equal(out, by_numpy(rhs, inv, cp, True))
            first, second = np.empty_like(rhs), np.empty_like(rhs)
            spectra = poisson.spectrum_space(rhs), poisson.spectrum_space(rhs)
            poisson.solve_two((rhs2, lo, inv2, cp2, spectra[0]), (rhs, lo, inv2, cp2, spectra[1]),
                              first, second)  # fmt: skip
            assert np.array_equal(first, by_numpy(rhs2, inv2, cp2, False))
            assert np.array_equal(second, by_numpy(rhs, inv2, cp2, False))
    finally:
        numba.set_num_threads(before)

"""What the benchmark and validation scripts share (imported, not run).

- timing: `timed`, `best_of` (a call's best time per call), `interleaved` (several
  measurements taking turns over rounds, so that the host's slow spells hit each alike)
  and `best_median`; every clock is time.perf_counter;
- memory: `peak_rss_mb` (this process's or its waited-for children's high-water mark,
  resource.getrusage) and `proc_peak_rss_mb` (a live process's, /proc/PID/status);
- child processes: `run_child` (a timeout, the output captured, optionally pinned to cores
  with taskset and limited to a thread count), `child_json` (its last line as JSON) and
  `run_children_at_once`;
- the machine: `host` / `host_markdown` (CPU model, cores, library versions), `git_commit`;
- output: `output_file` / `output_dir` (the committed results under results/ by default;
  with --quick a temporary directory, and no path under results/ but results/quick/),
  `write_atomic`;
- the figures' history: `figure` (a benchmark records a headline figure; run_all.py
  collects them through the VIVSIM_BENCH_FIGURES file) and `append_history`
  (results/benchmarks/history.csv: date, commit, host CPU, figure, value, unit);
- OpenFOAM: `openfoam_available`, `run_openfoam_case` (a copy of a case, endTime set,
  meshed, then pimpleFoam serial or on MPI ranks, pinned to cores).

Scripts in benchmarks/ import it as `harness` (their folder is on sys.path when run);
those in validation/ put benchmarks/ on sys.path first.
"""

from __future__ import annotations

import csv
import datetime
import json
import math
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the committed results (`make bench`, the studies); --quick never writes below it but
#: into results/quick/
RESULTS = ROOT / "results"
#: where `make bench` appends its headline figures
HISTORY = RESULTS / "benchmarks" / "history.csv"
HISTORY_FIELDS = ("date", "commit", "host_cpu", "figure", "value", "unit")
#: a file of JSON lines, one per figure; set by run_all.py for the benchmarks it runs
FIGURES_ENV = "VIVSIM_BENCH_FIGURES"
#: the coarsest grid a scenario may ask for (vivsim.fluid.navier_stokes.parameters
#: SCENARIO_MIN_GRID): what --quick runs on
QUICK_GRID = {"n_theta": 32, "n_r": 16, "r_outer": 5.0}
if str(ROOT) not in sys.path:  # the checkout's vivsim, installed or not
    sys.path.insert(0, str(ROOT))
QUICK_HELP = ("a few seconds: tiny grid, very short times, 1 repeat (the numbers mean "
              "nothing); output into --out or a temporary directory")


# ---------------------------------------------------------------------------- timing


def timed(call: Callable, *args, **kwargs) -> tuple[float, object]:
    """(wall seconds, result) of one call."""
    start = time.perf_counter()
    result = call(*args, **kwargs)
    return time.perf_counter() - start, result


def best_of(call: Callable[[], object], number: int, repeats: int = 5) -> float:
    """The best seconds per call over `repeats` blocks of `number` calls (after one
    untimed call), as timeit takes a minimum: the least-disturbed cost."""
    call()
    best = math.inf
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        for _ in range(number):
            call()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def interleaved(calls: dict[str, Callable[[], float | None]], rounds: int) -> dict[str, list]:
    """{name: one value per round}: every round makes each call in turn. A call returning
    a number gives that as its measurement (e.g. ms per step of a block); one returning
    None is timed (seconds). Taking turns spreads the host's drift over all the calls."""
    out: dict[str, list] = {name: [] for name in calls}
    for _ in range(max(1, rounds)):
        for name, call in calls.items():
            seconds, value = timed(call)
            out[name].append(seconds if value is None else value)
    return out


def best_median(values: Sequence[float]) -> tuple[float, float]:
    """(best = smallest, median) of a measurement's rounds."""
    return min(values), float(statistics.median(values))


def shortened(loaded, end: float, grid: bool = True):
    """A scenario cut to `end` simulated seconds for --quick: its controller's and
    uncertainty's switch-on times scaled with it, on QUICK_GRID where it is Navier-Stokes
    and `grid`, no field or checkpoint output."""
    from vivsim.scenario import with_overrides

    s = loaded.scenario
    scale = end / s.time.end
    keys = {"time.end": end, "output.fields_every": 0.0, "output.checkpoint_every": 0.0}
    if s.controller is not None:
        keys["controller.start"] = s.controller.start * scale
    if s.uncertainty is not None:
        keys["uncertainty.start"] = s.uncertainty.start * scale
    if grid and s.fluid.model == "navier-stokes":
        keys["fluid.grid"] = QUICK_GRID
    return with_overrides(loaded, keys)


# ---------------------------------------------------------------------------- memory


def peak_rss_mb(who: str = "self") -> float:
    """Peak resident set size in MB (10^6 bytes) of this process ('self') or of the
    largest of its children waited for so far ('children'), from getrusage (KiB on
    Linux, bytes on macOS)."""
    usage = resource.getrusage(resource.RUSAGE_SELF if who == "self" else
                               resource.RUSAGE_CHILDREN).ru_maxrss  # fmt: skip
    return usage / 1e6 if sys.platform == "darwin" else usage * 1024 / 1e6


def proc_peak_rss_mb(pid: int | str = "self") -> float:
    """A live process's peak RSS in MB from /proc/PID/status (VmHWM); nan where absent."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024 / 1e6
    except OSError:
        pass
    return math.nan


# ---------------------------------------------------------------------------- children


@dataclass
class ChildResult:
    cmd: list[str]
    returncode: int
    stdout: str
    stderr: str
    wall_s: float
    timed_out: bool = False

    @property
    def ok(self) -> bool:
        return self.returncode == 0 and not self.timed_out

    def last_json(self):
        """The last line of stdout, parsed as JSON."""
        return json.loads(self.stdout.strip().splitlines()[-1])

    def failure(self) -> str:
        what = "timed out" if self.timed_out else f"exit {self.returncode}"
        return f"({what}: {' '.join(self.cmd)}) {self.stderr.strip()[-2000:]}"


def pinned(cmd: Sequence[str], cores: Sequence[int] | None) -> list[str]:
    """`cmd` under `taskset -c CORES` (where taskset exists and cores are given)."""
    if not cores or shutil.which("taskset") is None:
        return list(cmd)
    return ["taskset", "-c", ",".join(map(str, cores)), *cmd]


def child_env(threads: int | None = None, **extra: str) -> dict[str, str]:
    """os.environ, unbuffered, with numba/OpenMP limited to `threads` where given."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", **extra)
    if threads is not None:
        env.update(NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads))
    return env


def run_child(cmd: Sequence[str], timeout: float | None = None, *, cores=None,
              threads: int | None = None, env: dict | None = None, cwd: Path = ROOT,
              check: bool = False, log: bool = False) -> ChildResult:
    """Run `cmd` (pinned to `cores`, on `threads` threads where given), capture its output.

    A timeout is a result (timed_out), not an exception; `check` raises RuntimeError on
    either failure; `log` says on stderr when it starts and ends (long runs)."""
    cmd = pinned([str(c) for c in cmd], cores)
    env = child_env(threads) if env is None else env
    name = " ".join(Path(c).name if i < 2 else c for i, c in enumerate(cmd[1:], 1))
    if log:
        print(f"[{time.strftime('%H:%M:%S')}] {name} ...", file=sys.stderr, flush=True)
    start = time.perf_counter()
    try:
        res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                             timeout=timeout)  # fmt: skip
        out = ChildResult(cmd, res.returncode, res.stdout, res.stderr,
                          time.perf_counter() - start)  # fmt: skip
    except subprocess.TimeoutExpired as exc:
        text = [s.decode(errors="replace") if isinstance(s, bytes) else (s or "")
                for s in (exc.stdout, exc.stderr)]  # fmt: skip
        out = ChildResult(cmd, -9, text[0], text[1], time.perf_counter() - start, True)
    if log:
        state = "timed out" if out.timed_out else f"exit {out.returncode}"
        print(f"[{time.strftime('%H:%M:%S')}] {name}: done in {out.wall_s:.0f} s ({state})",
              file=sys.stderr, flush=True)  # fmt: skip
    if check and not out.ok:
        raise RuntimeError(out.failure())
    return out


def child_json(cmd: Sequence[str], timeout: float | None = None, **kwargs):
    """The last stdout line of a child that must succeed, as JSON."""
    return run_child(cmd, timeout, check=True, **kwargs).last_json()


def run_children_at_once(cmds: Sequence[Sequence[str]], *, cores=None,
                         threads: int | None = None) -> list[ChildResult]:
    """Start every command, then wait for all (processes sharing the machine)."""
    env = child_env(threads)
    start = time.perf_counter()
    procs = [subprocess.Popen(pinned([str(c) for c in cmd], cores), cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for cmd in cmds]  # fmt: skip
    out = []
    for cmd, proc in zip(cmds, procs):
        stdout, stderr = proc.communicate()
        out.append(ChildResult(list(map(str, cmd)), proc.returncode, stdout, stderr,
                               time.perf_counter() - start))  # fmt: skip
    return out


# ---------------------------------------------------------------------------- the machine


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo), else what platform says."""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def host() -> dict:
    """The machine and the numerical libraries' versions."""
    import numba
    import numpy
    import scipy

    return {"cpu": cpu_model(), "cores": os.cpu_count(), "available_cores": available_cores(),
            "python": platform.python_version(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__,
            "system": f"{platform.system()} {platform.release()}"}  # fmt: skip


def host_markdown(date: str | None = None) -> str:
    h = host()
    date = date or datetime.datetime.now().isoformat(timespec="seconds")
    return (f"- date: {date}; commit {git_commit()}\n"
            f"- CPU: {h['cpu']}, {h['cores']} cores ({h['available_cores']} available); "
            f"Python {h['python']}, numpy {h['numpy']}, scipy {h['scipy']}, "
            f"numba {h['numba']}; {h['system']}\n")  # fmt: skip


def git_commit() -> str:
    """The checkout's short commit hash ('unknown' outside a git checkout)."""
    try:
        res = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                             capture_output=True, timeout=10)  # fmt: skip
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    return res.stdout.strip() if res.returncode == 0 and res.stdout.strip() else "unknown"


# ---------------------------------------------------------------------------- output


def _under_results(path: Path) -> bool:
    """Whether `path` is among the committed results (results/, but not results/quick/,
    the scratch folder of the quick runs)."""
    resolved = Path(path).resolve()
    return (resolved.is_relative_to(RESULTS.resolve())
            and not resolved.is_relative_to((RESULTS / "quick").resolve()))


def _refuse_results(path: Path, quick: bool) -> None:
    if quick and _under_results(path):
        raise SystemExit(f"--quick writes no file under {RESULTS}: {path} (give another "
                         "--out, or none for a temporary directory)")


def output_dir(given: Path | None, default: Path, quick: bool, name: str = "vivsim") -> Path:
    """The directory a script writes into: `given`; else, with --quick, a new temporary
    directory (kept: its path is printed); else `default`. --quick into results/ (but
    results/quick/) is refused, so that a quick run never overwrites the committed results."""
    if given is not None:
        _refuse_results(given, quick)
        path = Path(given)
    elif quick:
        path = Path(tempfile.mkdtemp(prefix=f"{name}-quick-"))
    else:
        path = default
    path.mkdir(parents=True, exist_ok=True)
    return path


def output_file(given: Path | None, default: Path, quick: bool) -> Path:
    """A script's output file: `given`; else `default`, moved into a temporary directory
    with --quick (see output_dir); its folder is made."""
    if given is not None:
        _refuse_results(given, quick)
        folder = output_dir(Path(given).parent, Path(given).parent, quick)
        return folder / Path(given).name
    return output_dir(None, default.parent, quick, default.stem.lower()) / default.name


def write_atomic(path: Path, text: str) -> None:
    """path <- text, atomically (a temporary name, then renamed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def shown(path: Path) -> str:
    """A path relative to the repository where it is inside it (for printed commands)."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


# ---------------------------------------------------------------------------- figures


def figure(name: str, value: float, unit: str) -> None:
    """Record one headline figure for run_all.py's history (nothing where it is not set)."""
    path = os.environ.get(FIGURES_ENV)
    if not path:
        return
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps({"figure": name, "value": float(value), "unit": unit}) + "\n")


def read_figures(path: Path) -> list[dict]:
    if not Path(path).exists():
        return []
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def append_history(path: Path, figures: Sequence[dict], date: str | None = None,
                   commit: str | None = None, cpu: str | None = None) -> int:
    """Append one row per figure (date, commit, host CPU, figure, value, unit) to the CSV
    at `path` (its header written first where it is new); returns the rows written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    date = date or datetime.datetime.now().isoformat(timespec="seconds")
    commit, cpu = commit or git_commit(), cpu or cpu_model()
    new = not path.exists() or path.stat().st_size == 0
    with open(path, "a", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        if new:
            w.writerow(HISTORY_FIELDS)
        for fig in figures:
            value = fig["value"]
            w.writerow([date, commit, cpu, fig["figure"],
                        f"{value:.6g}" if math.isfinite(value) else "nan", fig["unit"]])
    return len(figures)


# ---------------------------------------------------------------------------- OpenFOAM


def openfoam_available(case: Path) -> bool:
    """Whether pimpleFoam is on PATH once the case's ofenv.sh is sourced."""
    if not (Path(case) / "ofenv.sh").exists():
        return False
    probe = subprocess.run(["bash", "-c", ". ./ofenv.sh; command -v pimpleFoam"],
                           cwd=case, capture_output=True, text=True)  # fmt: skip
    return probe.returncode == 0 and bool(probe.stdout.strip())


def run_openfoam_case(case: Path, end: float, cores: Sequence[int] | None = None) -> dict:
    """Copy `case`, set its endTime, mesh it, then time pimpleFoam alone (meshing and
    decomposition excluded): serial, or on one MPI rank per core where several cores are
    given, pinned to them. Returns mesh_s, wall_s, wall_per_sim_s."""
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / Path(case).name
        shutil.copytree(case, work)
        ctrl = work / "system" / "controlDict"
        ctrl.write_text(re.sub(r"endTime\s+[0-9.]+;", f"endTime         {end:g};",
                               ctrl.read_text()))  # fmt: skip

        def sh(cmd: str) -> float:
            seconds, _ = timed(subprocess.run, ["bash", "-c", f". ./ofenv.sh; {cmd}"],
                               cwd=work, check=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.STDOUT)  # fmt: skip
            return seconds

        mesh = sh("blockMesh && rm -rf 0 && cp -r 0.orig 0 && setFields")
        cores = list(cores or [])
        pin = f"taskset -c {','.join(map(str, cores))} " if cores else ""
        if len(cores) <= 1:
            wall = sh(f"{pin}pimpleFoam > log.pimpleFoam 2>&1")
        else:
            sh(f"foamDictionary -entry numberOfSubdomains -set {len(cores)} "
               "system/decomposeParDict && decomposePar -force")
            wall = sh(f"{pin}mpirun --allow-run-as-root -np {len(cores)} "
                      "pimpleFoam -parallel > log.pimpleFoam 2>&1")
    return {"mesh_s": mesh, "wall_s": wall, "wall_per_sim_s": wall / end}

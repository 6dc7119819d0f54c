"""Repeated fresh runs of the README's FMU sweep (issue 29: it hung in 7 of 10 runs).

    python benchmarks/dask_repeats.py [--runs 10] [--fmu dist/RailVib.fmu] [--workers 2]
                                      [--threads 1] [--timeout 300]

Builds RailVib.fmu with ``build_fmu.py`` into a temporary folder (unless ``--fmu`` names one),
then runs ``railvib sweep --scenario site_w --speed-kmh 100 160 --distance 10 30 --scatter 0.5
--fmu FMU`` ``--runs`` times, each in a fresh process of its own process group, killed after
``--timeout`` seconds; on a local cluster of ``--workers`` processes, or (``--threads`` above 1)
through ``--scheduler`` on a new cluster of one worker with that many threads for each run
(tests/dask_faults.py ``none``: each run meets a fresh worker). Prints per run the exit code,
the wall-clock time, whether the CSV holds the four cases, whether a process of the run's group
was left after it exited, and a failed case's message; then the count of runs that finished
(every run's stderr is kept in the temporary folder). No assertion: tests/test_dask_runs.py has
the checks (``--dask-repeats N`` there runs its README sweep N times).
"""

from __future__ import annotations

import argparse
import csv
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SWEEP = ["sweep", "--scenario", "site_w", "--speed-kmh", "100", "160", "--distance", "10", "30",
         "--scatter", "0.5", "--no-progress"]  # fmt: skip
CODE = "import sys; from railvib.shells.cli import main; sys.exit(main(sys.argv[1:]))"


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--fmu", type=Path, help="an FMU built already (default: build one)")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    parser.add_argument("--threads", type=int, default=1, help="threads of one worker (> 1: a "
                        "cluster of one worker through --scheduler)")  # fmt: skip
    parser.add_argument("--timeout", type=float, default=300.0, help="a hang, s")
    return parser.parse_args()


def _group_left(group: int) -> int:
    """The processes of process group ``group`` still in /proc."""
    count = 0
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            count += int(stat[stat.rindex(")") + 2 :].split()[2]) == group
    return count


def _one_run(command: list[str], output: Path, timeout: float) -> dict:
    started = time.perf_counter()
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )  # fmt: skip
    try:
        _, stderr = process.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        _, stderr = process.communicate()
        hung = True
    seconds = time.perf_counter() - started
    left = _group_left(process.pid)
    cases = set()
    if output.is_file():
        cases = {row["case"] for row in csv.DictReader(output.open())}
    return {
        "code": "hung" if hung else process.returncode,
        "seconds": seconds,
        "complete": cases == {"0", "1", "2", "3"},
        "left": left,
        "error": next((line for line in stderr.splitlines() if "failed: " in line), ""),
        "stderr": stderr,
    }


def _engine(args: argparse.Namespace):
    """(a cluster process or None, the sweep's options for where it runs)."""
    if args.threads == 1:
        return None, ["--workers", str(args.workers)]
    cluster = subprocess.Popen(
        [sys.executable, str(ROOT / "tests" / "dask_faults.py"), "none", "--threads",
         str(args.threads)], stdout=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    return cluster, ["--scheduler", cluster.stdout.readline().strip()]


def main() -> None:
    args = _arguments()
    folder = Path(tempfile.mkdtemp(prefix="railvib-dask-repeats-"))
    fmu = args.fmu
    if fmu is None:
        fmu = folder / "RailVib.fmu"
        subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--dest", str(fmu)],
                       cwd=ROOT, check=True, capture_output=True)  # fmt: skip
    finished = 0
    label = f"{args.workers} local workers"
    if args.threads > 1:
        label = f"1 worker of {args.threads} threads"
    print(f"README FMU sweep, {label}, {args.runs} fresh runs:")
    for number in range(1, args.runs + 1):
        output = folder / f"sweep-{number}.csv"
        cluster, engine = _engine(args)
        command = [sys.executable, "-c", CODE, *SWEEP, *engine, "--fmu", str(fmu),
                   "--output", str(output)]  # fmt: skip
        try:
            run = _one_run(command, output, args.timeout)
        finally:
            if cluster is not None:
                os.killpg(cluster.pid, signal.SIGKILL)
                cluster.wait()
        finished += run["code"] == 0 and run["complete"]
        (folder / f"stderr-{number}.txt").write_text(run["stderr"])
        print(f"  run {number:2d}: exit {run['code']}, {run['seconds']:6.1f} s, "
              f"{'all 4 cases' if run['complete'] else 'cases missing'}, "
              f"{run['left']} process(es) of its group left  {run['error'][:300]}")  # fmt: skip
    print(f"finished with every case: {finished} of {args.runs} (stderr of each in {folder})")


if __name__ == "__main__":
    main()

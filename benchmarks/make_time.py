"""Time a make target from a fresh clone and project it to the 58 GFLOP/s reference machine.

    python benchmarks/make_time.py                     # make benchmark; clones HEAD, borrows this .venv
    python benchmarks/make_time.py --target run        # make run (target 10 min)
    python benchmarks/make_time.py --target test --own-venv   # make test, its .venv built in the clone (target 6 min)
    python benchmarks/make_time.py --keep              # leave the clone (its outputs/) behind

Targets (issues 21 and 31), on a 2-core machine whose single-core sgemm is 58 GFLOP/s:
make benchmark <= 20 min, make run <= 10 min, make test <= 6 min with its .venv. The projection
scales the measured time by this machine's sgemm / 58 (most of the work is matrix products on one
thread per job); it prints the machine's figure beside it, and each step's own line
(`make run: <step> took N s`) where the target prints them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REFERENCE_GFLOPS, sgemm_gflops  # noqa: E402

TARGETS_S = {"benchmark": 20 * 60, "run": 10 * 60, "test": 6 * 60}
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="benchmark", help="the make target (benchmark, run, test, ...)")
    parser.add_argument("--own-venv", action="store_true", help="build the clone's .venv as a fresh clone does "
                        "(timed), instead of borrowing this one's")
    parser.add_argument("--keep", action="store_true", help="keep the clone")
    args = parser.parse_args()
    before = sgemm_gflops()
    clone = Path(tempfile.mkdtemp(prefix="kinegen-make-"))
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    command = ["make", args.target]
    env = {**os.environ, "KINEGEN_ROOT": str(clone)}
    if not args.own_venv:
        (clone / ".venv").symlink_to(ROOT / ".venv")  # the set-up is not what is timed
        # the clone's own code first; `-o` keeps make from reinstalling into the borrowed .venv
        env["PYTHONPATH"] = str(clone / "src")
        command = ["make", "-o", ".venv/.kinegen-installed", args.target]
    began = time.perf_counter()
    run = subprocess.run(command, cwd=clone, env=env, capture_output=True, text=True)
    took = time.perf_counter() - began
    after = sgemm_gflops()
    steps = [line for line in run.stdout.splitlines() if line.startswith("make run:")]
    tail = [line for line in run.stdout.splitlines() if " passed" in line or " failed" in line][-1:]
    gflops = (before + after) / 2
    projected = took * gflops / REFERENCE_GFLOPS
    target = TARGETS_S.get(args.target)
    verdict = "" if target is None else f" (target {target} s: {'met' if projected <= target else 'MISSED'})"
    print(f"machine: {os.cpu_count()} cores, single-core sgemm {before:.0f} / {after:.0f} GFLOP/s (before / after)")
    log = run.stdout + run.stderr
    print(*steps, *tail, sep="\n")
    print(f"log: {len(log.encode()) / 1000:.0f} kB, {len(log.splitlines())} lines, the longest "
          f"{max((len(line) for line in log.splitlines()), default=0)} characters, {log.count(chr(13))} carriage returns")
    print(f"make {args.target}: {took:.0f} s here; projected to {REFERENCE_GFLOPS:.0f} GFLOP/s: {projected:.0f} s"
          f"{verdict}; exit status {run.returncode}")
    if run.returncode:
        print(run.stderr[-3000:], file=sys.stderr)
    if args.keep:
        (clone / "make.log").write_text(log)
    if not args.keep:
        subprocess.run(["rm", "-rf", str(clone)], check=False)
    else:
        print(f"clone kept: {clone}")
    sys.exit(run.returncode)


if __name__ == "__main__":
    main()

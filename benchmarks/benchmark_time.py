"""Time `make benchmark` from a fresh clone and project it to the 58 GFLOP/s reference machine.

    python benchmarks/benchmark_time.py            # clones HEAD to a temporary folder, borrows this .venv
    python benchmarks/benchmark_time.py --keep     # leave the clone (its outputs/benchmark/) behind

Target (issue 21): <= 20 min on a 2-core machine whose single-core sgemm is 58 GFLOP/s. The
projection scales the measured time by this machine's sgemm / 58 (most of the work is matrix
products on one thread per job); it prints the machine's figure beside it.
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

TARGET_S = 20 * 60
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", action="store_true", help="keep the clone")
    args = parser.parse_args()
    before = sgemm_gflops()
    clone = Path(tempfile.mkdtemp(prefix="kinegen-bench-"))
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    venv = clone / ".venv"
    venv.symlink_to(ROOT / ".venv")  # the set-up is not what is timed
    # the clone's own code first; `-o` keeps make from reinstalling into the borrowed .venv
    env = {**os.environ, "KINEGEN_ROOT": str(clone), "PYTHONPATH": str(clone / "src")}
    began = time.perf_counter()
    run = subprocess.run(["make", "-o", ".venv/.kinegen-installed", "benchmark"], cwd=clone, env=env,
                         capture_output=True, text=True)
    took = time.perf_counter() - began
    after = sgemm_gflops()
    steps = [line for line in run.stdout.splitlines() if line.startswith("make run:")]
    gflops = (before + after) / 2
    projected = took * gflops / REFERENCE_GFLOPS
    print(f"machine: {os.cpu_count()} cores, single-core sgemm {before:.0f} / {after:.0f} GFLOP/s (before / after)")
    print(*steps, sep="\n")
    print(f"make benchmark: {took:.0f} s here; projected to {REFERENCE_GFLOPS:.0f} GFLOP/s: {projected:.0f} s "
          f"(target {TARGET_S} s: {'met' if projected <= TARGET_S else 'MISSED'}); exit status {run.returncode}")
    if run.returncode:
        print(run.stderr[-3000:], file=sys.stderr)
    if not args.keep:
        subprocess.run(["rm", "-rf", str(clone)], check=False)
    else:
        print(f"clone kept: {clone}")
    sys.exit(run.returncode)


if __name__ == "__main__":
    main()

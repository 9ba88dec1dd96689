"""Both tables of issue 7 in one run: nearest facet per query, then real time per scenario.

Run: ``python benchmarks/run_benchmarks.py [--quick]``

1. ``bench_nearest_facet.py``: method x facet count -> median microseconds per query (the
   thesis's B.1.1 loop and B.2.1 through cvxpy, numpy, Drake's HPolyhedron.Projection and
   SceneGraph signed distance, coal's BVH when installed, ours independent and along a 1 kHz
   trajectory), and each method's ratio to ours.
2. ``bench_scenarios.py``: simulated seconds per wall-clock second for every scenario in
   ``diagrams/``, with the thesis's B.1.1 selector beside ours on the sphere scenarios.

``--quick`` stops at 12 000 facets and simulates 1 s per scenario (a few minutes instead of
about a quarter of an hour). Each script runs in its own process, so one table's warm caches
do not flatter the other.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, 1 s per scenario")
    args = parser.parse_args()
    nearest = [sys.executable, str(HERE / "bench_nearest_facet.py")]
    scenarios = [sys.executable, str(HERE / "bench_scenarios.py")]
    if args.quick:
        nearest += ["--sizes", "6", "1200", "12000"]
        scenarios += ["--duration", "1"]
    for title, command in (
        ("Table 1: nearest facet and distance to the surface", nearest),
        ("Table 2: closed loop, simulated seconds per wall-clock second", scenarios),
    ):
        print(f"\n=== {title} ===", flush=True)
        status = subprocess.call(command)
        if status != 0:
            print(f"{Path(command[1]).name} failed with exit status {status}", file=sys.stderr)
            return status
    return 0


if __name__ == "__main__":
    sys.exit(main())

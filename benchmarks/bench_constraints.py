"""The constrained torque solve (issue 22): the QP's solve time and the loop's real time.

Run: ``python benchmarks/bench_constraints.py [--duration 20]``

Runs ``panda_cube_damped_normal`` (7 joints, tool axis, constraints on, 10 ms) and times
every call of `ConstrainedAccelerations.Solve` that ran the QP (the law broke a limit), as
wall clock around the whole call (bounds, matrices, the QP) and around the QP solver's call
alone (`ConstrainedAccelerations._Qp`, quadprog; two when the recovery QP runs); then
the loop's real-time factor, and that of the same resolved run with ``constraints: null``
over the time it lasts (it stops at a joint limit) for the cost per step.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os
import time

import numpy as np

import polystab_drake as ps
from polystab_drake.systems import constrained_torque


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    calls, qp_times, law_times = [], [], []
    solve = constrained_torque.ConstrainedAccelerations.Solve
    qp = constrained_torque.ConstrainedAccelerations._Qp
    step_qp = []

    def TimedQp(*a, **k):
        start = time.perf_counter()
        result = qp(*a, **k)
        step_qp.append(time.perf_counter() - start)
        return result

    def Timed(self, *a, **k):
        step_qp.clear()
        start = time.perf_counter()
        solution = solve(self, *a, **k)
        elapsed = time.perf_counter() - start
        if solution.solved:
            calls.append(elapsed)
            qp_times.append(sum(step_qp))
        else:
            law_times.append(elapsed)
        return solution

    constrained_torque.ConstrainedAccelerations.Solve = Timed
    constrained_torque.ConstrainedAccelerations._Qp = staticmethod(TimedQp)
    scenario = ps.LoadScenario(filename="panda_cube_damped_normal")
    log = ps.simulate(scenario, duration=args.duration)
    constrained_torque.ConstrainedAccelerations.Solve = solve
    constrained_torque.ConstrainedAccelerations._Qp = staticmethod(qp)
    print(f"load average {os.getloadavg()[0]:.2f}")
    us = 1e6 * np.array(calls)
    qp_us = 1e6 * np.array(qp_times)
    print(
        f"QP solves {len(calls)} of {len(calls) + len(law_times)} steps: whole call median "
        f"{np.median(us):.0f} us, 99th percentile {np.percentile(us, 99):.0f} us; the QP solver "
        f"alone median {np.median(qp_us):.0f} us, 99th {np.percentile(qp_us, 99):.0f}"
        f" us; the check when the law keeps every limit median "
        f"{1e6 * np.median(law_times):.0f} us"
    )
    print(
        f"loop: {log.time[-1]:.1f} s in {log.wall_time:.1f} s ({log.realtime_rate:.2f}x real time)"
    )
    free = dc.replace(log.resolved_scenario, constraints=None)
    try:
        free_log = ps.simulate(free, duration=args.duration)
        print(f"without constraints: {free_log.realtime_rate:.2f}x real time")
    except ps.SimulationError as error:
        print(f"without constraints: {str(error)[:160]}")


if __name__ == "__main__":
    main()

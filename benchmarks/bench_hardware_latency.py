"""The controller's share of the status-to-command latency (docs/hardware.md): the
controller against the simulated driver in one process over memq, the latency measured on
the wall clock from handling each status to sending its command (the driver's own step is
not in it). Prints the median, the 99th percentile and the load average.

    python benchmarks/bench_hardware_latency.py [SCENARIO] [DURATION]
"""

import dataclasses as dc
import os
import sys
import time

from polystab_drake.factory import ResolveScenario
from polystab_drake.hardware.loopback import RunLoopback
from polystab_drake.scenarios import LoadScenario, PandaLcm


def main(name: str = "panda_cube_path", duration: float = 3.0) -> None:
    scenario = ResolveScenario(LoadScenario(filename=name))
    # A lenient watchdog: the driver's simulation shares the process and the wall clock.
    scenario = dc.replace(
        scenario, duration=duration, driver=PandaLcm(lcm_url="memq://", watchdog_periods=1e4)
    )
    run = RunLoopback(scenario, clock=time.perf_counter).run
    print(
        f"{name}, {duration:g} s: controller latency {run.LatencySummary()}; "
        f"load average {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main(*(sys.argv[1:2] or ["panda_cube_path"]), *map(float, sys.argv[2:3]))

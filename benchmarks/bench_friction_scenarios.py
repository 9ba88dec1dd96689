"""Simulated seconds per wall second of the friction scenarios, per integrator and LuGre
implementation, and each run's accuracy against a tight reference.

    python benchmarks/bench_friction_scenarios.py [--duration 4]

For each scenario it runs: the scenario's own simulator config; runge_kutta3, implicit_euler
and radau3 with error control (accuracy 1e-4); fixed-step explicit runge_kutta2 at 1e-4 s;
and the scenario's integrator with the Python LeafSystem instead of the symbolic LuGre. The
reference is radau3 at accuracy 1e-8. "max ee diff" is the largest end-effector distance
(at the logged 100 Hz samples) between a run and the reference.
"""

import argparse
import dataclasses as dc
import time

import numpy as np

import polystab_drake as ps
from polystab_drake.scenarios import SimulatorSettings as SimulatorConfig

SCENARIOS = ["diagrams/plane_friction.yaml", "diagrams/plane_friction_robust.yaml"]


def Variants(scenario):
    own = scenario.simulator
    yield "scenario's own", scenario
    for scheme in ["runge_kutta3", "implicit_euler", "radau3"]:
        config = SimulatorConfig(integration_scheme=scheme, accuracy=1e-4, max_step_size=0.01)
        yield f"{scheme} acc 1e-4", dc.replace(scenario, simulator=config)
    fixed = SimulatorConfig(
        integration_scheme="runge_kutta2", max_step_size=1e-4, use_error_control=False
    )
    yield "runge_kutta2 fixed 1e-4 s", dc.replace(scenario, simulator=fixed)
    python = dc.replace(scenario.friction, implementation="python")
    yield f"{own.integration_scheme}, python LuGre", dc.replace(scenario, friction=python)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0)
    args = parser.parse_args()
    for filename in SCENARIOS:
        scenario = ps.LoadScenario(filename=filename)
        reference_config = SimulatorConfig(
            integration_scheme="radau3", accuracy=1e-8, max_step_size=0.01
        )
        reference = ps.simulate(
            dc.replace(scenario, simulator=reference_config), duration=args.duration
        )
        print(
            f"\n{scenario.name} ({args.duration} s); reference radau3 1e-8 ran "
            f"{reference.realtime_rate:.2f} sim s / wall s"
        )
        print(f"{'integrator':34s} {'sim s/wall s':>12s} {'max ee diff (m)':>16s}")
        for label, variant in Variants(scenario):
            start = time.perf_counter()
            try:
                log = ps.simulate(variant, duration=args.duration)
            except Exception as error:  # an unstable fixed step, for example
                elapsed = time.perf_counter() - start
                print(f"{label:34s} {'failed':>12s}  after {elapsed:.1f} s: {str(error)[:60]}")
                continue
            k = min(len(log.time), len(reference.time))
            diff = np.linalg.norm(log.end_effector[:k] - reference.end_effector[:k], axis=1)
            print(f"{label:34s} {log.realtime_rate:12.2f} {diff.max():16.2e}")


if __name__ == "__main__":
    main()

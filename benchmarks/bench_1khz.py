"""The 1 kHz friction loop against its bare floor, interleaved in one session.

Run: ``python benchmarks/bench_1khz.py [--duration 2] [--repeat 3] [--profile]``

- ``ours``: ``cube_path_friction_on_1khz`` through ``simulate`` (the whole diagram: feedback
  linearization, selector, robust transversal and nested path laws, wrist PD, monitor, logs);
- ``floor``: what any controller at 1 kHz needs before it computes anything: the same arm
  plant (with its SceneGraph), the same symbolic LuGre friction and torque limits wired by
  the same `AddJointFriction` / `AddTorqueLimits`, a zero-order hold at 1 ms fed by one tiny
  Python system (gravity compensation, one plant query), and the scenario's integrator
  (runge_kutta3 at accuracy 1e-4).

Each pair runs back to back, so both see the same load; medians of `--repeat` pairs, with
the load average. ``--profile`` prints where our step's time goes (cProfile, one run).
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import time
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ZeroOrderHold

import polystab_drake as ps
from polystab_drake.arm import AddArm
from polystab_drake.robustness import AddJointFriction, AddTorqueLimits

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


class GravityCompensation(LeafSystem):
    """tau = -tau_g(q): the least a Python controller does (one plant query a step)."""

    def __init__(self, plant):
        super().__init__()
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._state = self.DeclareVectorInputPort("arm_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("torque", plant.num_velocities(), self._Calc)

    def _Calc(self, context, output):
        self._plant.SetPositionsAndVelocities(self._context, self._state.Eval(context))
        output.SetFromVector(-self._plant.CalcGravityGeneralizedForces(self._context))


def Floor(scenario, duration: float) -> float:
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    AddArm(plant)
    plant.Finalize()
    controller = builder.AddSystem(GravityCompensation(plant))
    builder.Connect(plant.get_state_output_port(), controller.get_input_port())
    hold = builder.AddSystem(ZeroOrderHold(scenario.control_period, plant.num_actuators()))
    builder.Connect(controller.get_output_port(), hold.get_input_port())
    torque = AddTorqueLimits(builder, plant, scenario, hold.get_output_port(), 0.001)
    builder.Connect(
        AddJointFriction(builder, plant, scenario, torque, 0.001), plant.get_actuation_input_port()
    )
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(scenario.simulator, simulator)
    plant.SetPositions(
        plant.GetMyMutableContextFromRoot(simulator.get_mutable_context()),
        np.asarray(scenario.initial_positions),
    )
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def Ours(scenario, duration: float) -> float:
    return ps.simulate(scenario, duration=duration).realtime_rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    scenario = ps.LoadScenario(
        filename=DIAGRAMS / "cube_path_friction.yaml", scenario_name="cube_path_friction_on_1khz"
    )
    Floor(scenario, 0.05), Ours(scenario, 0.05)  # numba caches, imports
    floors, ours = [], []
    for _ in range(args.repeat):
        floors.append(Floor(scenario, args.duration))
        ours.append(Ours(scenario, args.duration))
        print(f"  floor {floors[-1]:6.2f}x  ours {ours[-1]:6.2f}x  load {os.getloadavg()[0]:.2f}")
    floor, our = statistics.median(floors), statistics.median(ours)
    print(
        f"cube_path_friction_on_1khz, {args.duration} s: ours {our:.2f}x real time "
        f"({1e6 / (1000 * our):.0f} us a step), floor {floor:.2f}x ({1e6 / (1000 * floor):.0f} "
        f"us a step), ours / floor step {floor / our:.2f}; load {os.getloadavg()[0]:.2f}"
    )
    if args.profile:
        profile = cProfile.Profile()
        profile.enable()
        Ours(scenario, args.duration)
        profile.disable()
        pstats.Stats(profile).sort_stats("tottime").print_stats(25)


if __name__ == "__main__":
    main()

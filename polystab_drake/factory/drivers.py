"""The two halves of a run against an LCM driver (docs/hardware.md), from one scenario:

    BuildController:      arm_state (from the driver's status) --> controller part
                          (linearization, selector, laws, hold, limits) --> torque
    BuildSimulatedDriver: LCM command --> SimulatedDriver --> plant --> SimulatedDriver
                          --> LCM status (1 kHz)

The controller part is the simulated diagram's own control loop (`_AddControlLoop`), with
the driver's measured state where the plant's state was; one ``_Add...`` per driver config
builds the simulated driver, as `manipulation/station.py`'s `_ApplyDriverConfigSim`
dispatches on its driver configs.
"""

from __future__ import annotations

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import LogVectorOutput, PassThrough

from polystab_drake import scenarios as schema
from polystab_drake.hardware.messages import IiwaMessages, PandaMessages
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.systems.simulated_driver import SimulatedDriver

from .diagram import (
    SIGNALS,
    BuiltDiagram,
    LogPeriod,
    StabilizationDiagram,
    _AddControlLoop,
    _AddLoggers,
)
from .feedback import AddTrueEndEffector
from .parts import TaskFrameTransform
from .plant import AddArmPlant, ArmPlant, MakeControllerModel
from .resolve import Resolve


def DriverMessages(driver):
    """The message codec of an LCM driver config (`PandaMessages`, `IiwaMessages`)."""
    if isinstance(driver, schema.PandaLcm):
        return PandaMessages
    if isinstance(driver, schema.IiwaLcm):
        return IiwaMessages
    raise ScenarioError(f"driver: !{type(driver).__name__} is not an LCM driver")


def _CheckLcmDriver(scenario: Scenario) -> None:
    if not isinstance(scenario.driver, schema.LcmDriverConfig):
        raise ScenarioError(
            f"scenario {scenario.name!r}: driver: !{type(scenario.driver).__name__} is not an "
            "LCM driver: set driver: !PandaLcm {} or !IiwaLcm {}"
        )


def BuildController(scenario: Scenario) -> StabilizationDiagram:
    """The controller part of `scenario` (an LCM driver's): no plant, an exported input
    ``arm_state`` (q, v: the driver's status) and output ``torque`` (the limited torque the
    controller commands, gravity included), the same loggers as a simulated run.

    ``plant`` of the result is the controller's model (in no diagram)."""
    _CheckLcmDriver(scenario)
    resolution = Resolve(scenario)
    resolved = resolution.resolved_scenario
    model, model_arm = resolution.model or MakeControllerModel(resolved)
    model.SetDefaultPositions(np.asarray(resolved.initial_positions, float))
    arm_plant = ArmPlant(None, None, model_arm, model, model_arm)
    builder = DiagramBuilder()
    n = model.num_positions() + model.num_velocities()
    state = builder.AddNamedSystem("arm_state", PassThrough(n))
    X_WT = TaskFrameTransform(resolved)
    log_period = LogPeriod(resolved)
    signals = _AddControlLoop(
        builder, resolution, arm_plant, X_WT, log_period, driver_state=state.get_output_port()
    )
    _AddLoggers(builder, signals, log_period)
    builder.ExportInput(state.get_input_port(), "arm_state")
    for name in ("torque", "end_effector_state", "facet"):
        builder.ExportOutput(signals[name], name)
    diagram = builder.Build()
    diagram.set_name(f"{resolved.name or 'polytope_stabilization'}_controller")
    return BuiltDiagram(
        diagram,
        resolution,
        model,
        model_arm,
        model,
        X_WT,
        log_period,
        tuple(name for name in SIGNALS if name in signals),
    )


def BuildSimulatedDriver(scenario: Scenario, lcm: DrakeLcm) -> StabilizationDiagram:
    """The simulated arm of `scenario` behind its LCM driver: the plant at the scenario's
    start, a `SimulatedDriver` (``driver``) and Drake's LCM systems on `lcm`. Logs
    ``arm_state``, ``true_end_effector_position`` and ``holding`` every control period."""
    _CheckLcmDriver(scenario)
    resolution = Resolve(scenario)
    resolved = resolution.resolved_scenario
    builder = DiagramBuilder()
    arm_plant = AddArmPlant(builder, resolved, resolution.model)
    builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
    driver = resolved.driver
    if isinstance(driver, schema.PandaLcm):
        holding = _AddPandaSimDriver(builder, driver, resolved, arm_plant, lcm)
    else:
        holding = _AddIiwaSimDriver(builder, driver, resolved, arm_plant, lcm)
    X_WT = TaskFrameTransform(resolved)
    signals = {
        "arm_state": arm_plant.plant.get_state_output_port(),
        "true_end_effector_position": AddTrueEndEffector(
            builder, arm_plant.plant, arm_plant.arm, X_WT
        ),
    }
    period = resolved.control_period
    _AddLoggers(builder, signals, period)
    LogVectorOutput(holding, builder, publish_period=period).set_name("holding_log")
    diagram = builder.Build()
    diagram.set_name(f"{resolved.name or 'polytope_stabilization'}_sim_driver")
    return BuiltDiagram(
        diagram,
        resolution,
        arm_plant.plant,
        arm_plant.arm,
        arm_plant.model,
        X_WT,
        period,
        tuple(signals),
    )


def _AddPandaSimDriver(builder, driver, scenario, arm_plant, lcm):
    """drake-franka-driver in torque mode, simulated."""
    return _AddLcmSimDriver(builder, driver, scenario, arm_plant, lcm, PandaMessages)


def _AddIiwaSimDriver(builder, driver, scenario, arm_plant, lcm):
    """drake-iiwa-driver in torque mode, simulated (the position command is not used: the
    torque is the whole command, as with zero joint stiffness)."""
    return _AddLcmSimDriver(builder, driver, scenario, arm_plant, lcm, IiwaMessages)


def _AddLcmSimDriver(builder, driver, scenario, arm_plant, lcm, messages):
    """The command subscriber, the `SimulatedDriver` and the 1 kHz status publisher; returns
    the driver's ``holding`` output."""
    plant = arm_plant.plant
    subscriber = builder.AddNamedSystem(
        "command_subscriber",
        LcmSubscriberSystem.Make(driver.command_channel, messages.command_type, lcm),
    )
    system = builder.AddNamedSystem(
        "driver",
        SimulatedDriver(
            plant,
            messages,
            driver.status_period,
            driver.watchdog_periods * scenario.control_period,
            driver.hold_kp,
            driver.hold_kd,
            driver.gravity_compensation,
        ),
    )
    builder.Connect(subscriber.get_output_port(), system.get_command_input_port())
    builder.Connect(plant.get_state_output_port(), system.get_arm_state_input_port())
    builder.Connect(system.GetOutputPort("actuation"), plant.get_actuation_input_port())
    publisher = builder.AddNamedSystem(
        "status_publisher",
        LcmPublisherSystem.Make(
            driver.status_channel,
            messages.status_type,
            lcm,
            publish_period=driver.status_period,
        ),
    )
    builder.Connect(system.GetOutputPort("status"), publisher.get_input_port())
    return system.GetOutputPort("holding")

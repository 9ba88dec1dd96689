"""The factory's compute stage: a scenario resolved to plain numbers, without a diagram,
idempotent, printable (``polystab resolve``), and running exactly as the given one; the
given and the resolved scenario named alike on the diagram and on the log."""

import dataclasses as dc
import pickle

import numpy as np
import pytest
from conftest import DIAGRAMS
from pydrake.common.yaml import yaml_dump_typed
from test_arms import needs_arms

import polystab_drake as ps
from polystab_drake import cli, factory
from polystab_drake import scenarios as schema
from polystab_drake.factory import BuildPolytopeStabilization, ResolveScenario

CASES = [
    "plane_point",  # everything given: resolving only fills in the defaults
    "cube_damped",  # initial_end_effector_velocity -> initial_velocities
    "three_joint_plane_point",  # task_frame: !Auto, initial_end_effector_position
    pytest.param("panda_cube_path_normal", marks=needs_arms),  # IK with the tool axis, helper
    pytest.param("ur5_sphere_normal", marks=needs_arms),  # !Auto with the tool axis
]


@pytest.fixture(scope="module")
def resolved():
    """name -> (given, resolved), resolved once per module."""
    cache = {}

    def Resolved(name):
        if name not in cache:
            given = ps.LoadScenario(filename=name)
            cache[name] = (given, ResolveScenario(given))
        return cache[name]

    return Resolved


@pytest.mark.parametrize("name", CASES)
def test_a_resolved_scenario_is_plain_numbers(name, resolved):
    given, scenario = resolved(name)
    assert isinstance(scenario.task_frame, schema.TaskFrame)
    assert scenario.initial_end_effector_position is None
    assert scenario.initial_end_effector_velocity is None
    assert scenario.redundant is not None
    num_joints = len(scenario.initial_positions)
    for values in (scenario.initial_positions, scenario.initial_velocities):
        assert len(values) == num_joints and all(type(x) is float for x in values)
    if isinstance(scenario.tool_orientation, schema.NormalToFacet):
        assert scenario.tool_orientation.tilt_towards is not None
    if given.initial_end_effector_velocity is not None:
        assert np.linalg.norm(scenario.initial_velocities) > 0.1
    if isinstance(given.task_frame, schema.Auto):
        assert scenario.task_frame.rpy_degrees == given.task_frame.rpy_degrees
    # What the user did not ask to be computed is as given.
    computed = (
        "task_frame",
        "initial_positions",
        "initial_end_effector_position",
        "initial_velocities",
        "initial_end_effector_velocity",
        "redundant",
        "tool_orientation",
    )
    kept = {f.name for f in dc.fields(schema.Scenario)} - set(computed)
    assert {key: getattr(scenario, key) for key in kept} == {
        key: getattr(given, key) for key in kept
    }


@pytest.mark.parametrize("name", CASES)
def test_resolving_a_resolved_scenario_gives_itself(name, resolved):
    _, scenario = resolved(name)
    assert ResolveScenario(scenario) == scenario


@pytest.mark.parametrize("name", CASES)
def test_a_resolved_scenario_pickles_and_prints_as_yaml(name, resolved):
    _, scenario = resolved(name)
    assert pickle.loads(pickle.dumps(scenario)) == scenario
    text = yaml_dump_typed(scenario)
    assert "!Auto" not in text and "initial_end_effector" not in text
    assert ps.LoadScenario(data=text) == scenario  # every float printed exactly


def test_resolving_builds_no_diagram(monkeypatch):
    """Resolve reads a controller plant for kinematics; it adds no system anywhere."""

    def Refuse(*args, **kwargs):
        raise AssertionError("the compute stage built a diagram")

    for module in (factory.diagram, factory.plant, factory.controllers, factory.feedback):
        for name in ("DiagramBuilder", "AddMultibodyPlantSceneGraph"):
            if hasattr(module, name):
                monkeypatch.setattr(module, name, Refuse)
    given = ps.LoadScenario(filename="three_joint_plane_point")
    assert isinstance(ResolveScenario(given).task_frame, schema.TaskFrame)
    with pytest.raises(AssertionError, match="built a diagram"):
        BuildPolytopeStabilization(given)


@pytest.mark.parametrize("name", ["cube_damped", "three_joint_plane_point"])
def test_the_resolved_scenario_runs_exactly_as_the_given_one(name, resolved):
    given, scenario = resolved(name)
    built = BuildPolytopeStabilization(given)
    assert built.scenario is given
    assert built.resolved_scenario == scenario
    np.testing.assert_array_equal(built.initial_velocities, scenario.initial_velocities)
    log = ps.simulate(given, duration=0.3)
    again = ps.simulate(scenario, duration=0.3)
    assert log.scenario is given and log.resolved_scenario == scenario
    assert again.scenario is scenario and again.resolved_scenario == scenario
    for field in ("q", "v", "torque", "end_effector", "transversal_state"):
        np.testing.assert_array_equal(getattr(again, field), getattr(log, field))


def test_cli_resolve_prints_the_resolved_scenario(capsys, resolved):
    assert cli.main(["resolve", "cube_damped"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert ps.LoadScenario(data=out) == resolved("cube_damped")[1]


CLI_BAD = [
    (["resolve", "circle_friction"], "--scenario-name"),
    (["resolve", "plane_point", "--scenario-name", "x"], "does not apply"),
    (["resolve", "/no/such/dir/plane_point.yaml"], "does not exist"),
    (["resolve", "far_target"], "tangential.target"),
]


@pytest.mark.parametrize("argv, message", CLI_BAD, ids=[m for _, m in CLI_BAD])
def test_cli_resolve_errors_are_one_line_and_exit_2(argv, message, capsys, tmp_path):
    if argv[1] == "far_target":  # a target 5 m away: infeasible, found by resolving
        bad = tmp_path / "far_target.yaml"
        bad.write_text(
            (DIAGRAMS / "plane_point.yaml").read_text()
            + "\ntangential: !PointTarget {target: [5.0, -0.1, 0.0]}\n"
        )
        argv = ["resolve", str(bad)]
    assert cli.main(argv) == 2
    out, err = capsys.readouterr()
    assert message in err and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


# Shipped scenarios whose fields the resolution never reads are not the defaults (gains,
# friction, simulator, model errors, the observer), and an !Auto arm with none of them.
SHARED_CASES = [
    "circle_friction_robust",  # transversal, simulator, friction
    "cube_damped_push",  # external_force
    "cube_path_lqr",  # transversal
    "sphere_damped_1200",  # simulator
    "three_joint_plane_point",  # !Auto, initial_end_effector_position
    pytest.param("panda_cube_top_payload", marks=needs_arms),  # !Auto, uncertainty, observer
]


@pytest.mark.parametrize("name", SHARED_CASES)
def test_a_shared_resolution_is_the_scenario_s_own(name):
    given = ps.LoadScenario(filename=name)
    own = factory.Resolve(given)
    shared = factory.ResolveShared(given)
    assert shared.scenario is given
    assert yaml_dump_typed(shared.resolved_scenario) == yaml_dump_typed(own.resolved_scenario)
    assert shared.placement_margin == own.placement_margin


@needs_arms
def test_a_sweep_s_runs_share_one_resolution_and_run_as_their_own():
    from polystab_drake.sweeps import LoadSweep

    sweep = LoadSweep(
        data=f"""
scenario: {DIAGRAMS / "panda_cube_top_payload.yaml"}
scenario_name: panda_cube_top_payload_no_observer
duration: 0.2
samples: 2
seed: 5
grid: {{transversal.kp: [9.0, 16.0]}}
uncertainty: {{mass: 0.2, payload_mass: 1.0}}
"""
    )
    first, *others = [factory.ResolveShared(run.scenario) for run in sweep.runs]
    assert len(others) == 3
    assert all(other.model is first.model for other in others)  # placed once
    assert isinstance(first.scenario.task_frame, schema.Auto)
    for run in sweep.runs[::3]:  # kp 9 and 16, different draws
        shared = ps.simulate(run.scenario, share_resolution=True)
        own = ps.simulate(run.scenario)
        assert yaml_dump_typed(shared.resolved_scenario) == yaml_dump_typed(own.resolved_scenario)
        for field in ("q", "v", "torque", "end_effector"):
            np.testing.assert_array_equal(getattr(shared, field), getattr(own, field))

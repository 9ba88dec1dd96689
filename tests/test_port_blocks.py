"""Every port in its system's ``.. pydrake_system::`` block: each LeafSystem the factory
builds declares exactly the ports its class docstring lists, in that order (a port listed
with a condition in parentheses, ``- facet (only with reset_on_facet_switch)``, may be
absent)."""

import dataclasses as dc
import importlib
import inspect
import pkgutil

import pytest
from pydrake.systems.framework import LeafSystem
from test_arms import needs_arms

import polystab_drake as ps
import polystab_drake.systems
from polystab_drake import scenarios as schema
from polystab_drake.factory import BuildPolytopeStabilization
from polystab_drake.scenarios import ScenarioError


def PortBlock(cls) -> dict:
    """The ``.. pydrake_system::`` block of `cls`'s docstring: {"name": str, "input_ports":
    [(port, conditional)], "output_ports": [...]}; {} if there is none."""
    lines = inspect.getdoc(cls).splitlines()
    starts = [k for k, line in enumerate(lines) if line.strip() == ".. pydrake_system::"]
    if not starts:
        return {}
    block: dict = {"input_ports": [], "output_ports": []}
    section = None
    for line in lines[starts[0] + 1 :]:
        text = line.strip()
        if not text:
            if "name" in block:
                break
            continue
        if text.startswith("name:"):
            block["name"] = text.removeprefix("name:").strip()
        elif text in ("input_ports:", "output_ports:"):
            section = text[:-1]
        elif text.startswith("- ") and section is not None:
            port, _, condition = text[2:].partition(" (")
            block[section].append((port.strip(), bool(condition)))
        else:
            raise AssertionError(f"{cls.__name__}: unreadable line in its block: {text!r}")
    return block


def _Variants():
    """Scenarios that together build every system of `polystab_drake.systems` (with the
    arms of example-robot-data, the tool axis too), and the meshcat of the first."""
    load = ps.LoadScenario
    plane = load(filename="plane_point")
    friction = load(filename="plane_friction")
    yield "plane_point", plane
    yield "cube_path", load(filename="cube_path")
    yield "cube_tracking", load(filename="cube_tracking")
    yield "plane_tracking", load(filename="plane_tracking")
    yield "cube_damped_push", load(filename="cube_damped_push")
    yield (
        "cube_path_friction_on",
        load(filename="cube_path_friction", scenario_name="cube_path_friction_on"),
    )
    yield "plane_friction_robust", load(filename="plane_friction_robust")
    integral = load(filename="circle_friction", scenario_name="circle_friction_integral")
    yield "circle_friction_integral", integral
    yield (
        "circle_friction_integral (reset)",
        dc.replace(
            integral, transversal=dc.replace(integral.transversal, reset_on_facet_switch=True)
        ),
    )
    yield (
        "plane_friction (python)",
        dc.replace(friction, friction=dc.replace(friction.friction, implementation="python")),
    )
    yield (
        "plane_point (delay, noise)",
        dc.replace(
            plane, computation_delay=1, uncertainty=schema.Uncertainty(position_noise=1e-4)
        ),
    )
    yield "panda_cube_path_normal", "panda_cube_path_normal"
    yield (
        "plane_point (disturbance observer)",
        dc.replace(plane, disturbance_observer=schema.DisturbanceObserver()),
    )
    yield "panda_cube_damped_normal (constraints)", "panda_cube_damped_normal"
    yield (
        "plane_point (constraints, disturbance observer)",
        ps.LoadScenario(
            filename="plane_point",
            data="redundant: !NullSpace {kp: 16.0, kd: 8.0}\nconstraints: {}\n"
            "disturbance_observer: {bandwidth: 20.0}\n",
        ),
    )
    # The simulated arm behind an LCM driver (polystab sim-driver), on memq.
    yield "plane_point (simulated driver)", dc.replace(plane, driver=schema.PandaLcm())


@pytest.fixture(scope="module")
def built_systems():
    """class -> [(name of the diagram, input port names, output port names)] of every
    polystab_drake LeafSystem in the variants' diagrams (the first drawn in a meshcat)."""
    from polystab_drake.visualization import StartLocalMeshcat

    found: dict[type, list] = {}
    meshcat = StartLocalMeshcat()
    for k, (label, scenario) in enumerate(_Variants()):
        try:
            if isinstance(scenario, str):
                scenario = ps.LoadScenario(filename=scenario)
            if isinstance(scenario.driver, schema.Simulated):
                built = BuildPolytopeStabilization(scenario, meshcat if k == 0 else None)
            else:
                from pydrake.lcm import DrakeLcm

                from polystab_drake.factory.drivers import BuildSimulatedDriver

                built = BuildSimulatedDriver(scenario, DrakeLcm("memq://"))
        except ScenarioError:  # an arm of example-robot-data, not installed
            continue
        for system in built.diagram.GetSystems():
            if not type(system).__module__.startswith("polystab_drake"):
                continue
            inputs = [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]
            outputs = [
                system.get_output_port(i).get_name() for i in range(system.num_output_ports())
            ]
            found.setdefault(type(system), []).append((label, inputs, outputs))
    return found


def test_every_built_system_declares_the_ports_of_its_block(built_systems):
    assert len(built_systems) >= 15
    wrong = []
    for cls, instances in built_systems.items():
        block = PortBlock(cls)
        if block.get("name") != cls.__name__:
            wrong.append(f"{cls.__name__}: no pydrake_system block named {cls.__name__}")
            continue
        for label, *declared in instances:
            for kind, names in zip(("input_ports", "output_ports"), declared, strict=True):
                listed = [port for port, _ in block[kind]]
                required = [port for port, conditional in block[kind] if not conditional]
                if [port for port in listed if port in names] != names or not set(required) <= set(
                    names
                ):
                    wrong.append(f"{cls.__name__} in {label}: {kind} {names}, listed {listed}")
    assert wrong == []


def _LeafSystemClasses() -> set[type]:
    modules = [importlib.import_module("polystab_drake.visualization")]
    for info in pkgutil.iter_modules(polystab_drake.systems.__path__):
        modules.append(importlib.import_module(f"polystab_drake.systems.{info.name}"))
    return {
        cls
        for module in modules
        for _, cls in inspect.getmembers(module, inspect.isclass)
        if issubclass(cls, LeafSystem) and cls.__module__ == module.__name__
    }


@needs_arms
def test_every_system_and_every_listed_port_is_built_somewhere(built_systems):
    """The variants build every LeafSystem of the package, and every port a block lists
    (a conditional one too) exists in one of them: a block lists no port that never is."""
    assert _LeafSystemClasses() - set(built_systems) == set()
    never = []
    for cls, instances in built_systems.items():
        block = PortBlock(cls)
        for kind, index in (("input_ports", 1), ("output_ports", 2)):
            declared = {port for instance in instances for port in instance[index]}
            never += [f"{cls.__name__}.{p}" for p, _ in block[kind] if p not in declared]
    assert never == []

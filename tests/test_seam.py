"""The seam from a scenario to a diagram: the import rule, the diagram as the experiment,
picklable scenarios, and every bad input named at load, at build and on the command line."""

import ast
import dataclasses as dc
import math
import pickle
from pathlib import Path

import numpy as np
import pytest
from conftest import DIAGRAMS
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

import polystab_drake as ps
from polystab_drake import cli, simulation
from polystab_drake.factory import BuildPolytopeStabilization, MakePolytopeStabilizationDiagram
from polystab_drake.scenarios import ScenarioNamesInFile

PACKAGE = Path(ps.__file__).parent


def _Imports(path: Path) -> set[str]:
    """Every module `path` imports (top level and inside functions), relative ones resolved."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    if path.name == "__init__.py":
        module = package
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                name = f"{base}.{node.module}" if node.module else base
            else:
                name = node.module
            found.add(name)
            found.update(f"{name}.{alias.name}" for alias in node.names)
    return {name for name in found if name.startswith("polystab_drake")}


def _Modules() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        name = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        modules[name.removesuffix(".__init__")] = path
    return modules


@pytest.mark.parametrize("folder", ["systems", "geometry"])
def test_systems_and_geometry_never_read_a_scenario(folder):
    forbidden = ("polystab_drake.scenarios", "polystab_drake.factory", "polystab_drake.simulation")
    files = sorted((PACKAGE / folder).rglob("*.py"))
    assert len(files) >= 5
    offenders = {
        str(path.relative_to(PACKAGE)): sorted(
            name for name in _Imports(path) if name.startswith(forbidden)
        )
        for path in files
    }
    assert {path: names for path, names in offenders.items() if names} == {}


def test_no_import_circle():
    graph = _Graph()
    # A package's __init__ re-exporting its own submodules is not a circle.
    for name in graph:
        graph[name] = {other for other in graph[name] if not name.startswith(other + ".")}
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(name, stack):
        state[name] = 1
        for other in sorted(graph[name]):
            if state.get(other) == 1:
                cycle.extend(stack[stack.index(other) :] + [other])
                return True
            if other not in state and visit(other, stack + [other]):
                return True
        state[name] = 2
        return False

    assert not any(visit(name, [name]) for name in sorted(graph) if name not in state), cycle


def _Graph() -> dict[str, set[str]]:
    modules = _Modules()
    return {
        name: {imported for imported in _Imports(path) if imported in modules and imported != name}
        for name, path in modules.items()
    }


def _Reachable(graph: dict[str, set[str]], start: str) -> set[str]:
    """Every module `start` loads, directly or through others (a package's __init__ included)."""
    seen, todo = set(), [start]
    while todo:
        name = todo.pop()
        parts = name.split(".")
        for parent in (".".join(parts[:k]) for k in range(1, len(parts))):
            if parent in graph and parent not in seen:  # importing a.b.c runs a/b/__init__
                seen.add(parent)
                todo.append(parent)
        for other in graph.get(name, ()):
            if other not in seen:
                seen.add(other)
                todo.append(other)
    return seen


SCHEMA_MAY_NOT_LOAD = (
    "polystab_drake.systems",
    "polystab_drake.factory",
    "polystab_drake.simulation",
)


def test_the_schema_loads_no_system():
    """The schema (scenarios/, every module of it) builds no system: nothing it loads,
    directly or through another module, is in systems/, the factory or the simulation. What
    it shares with the systems (the LuGre parameters, the ridge scores) lives below both, in
    polystab_drake/parameters.py: the one arrow allowed into a module the systems also use
    that is not geometry/ or paths.py."""
    graph = _Graph()
    schema = sorted(
        name for name in graph if name.split(".")[:2] == ["polystab_drake", "scenarios"]
    )
    assert len(schema) >= 5, schema  # the package and its modules
    loaded = {name: sorted(_Reachable(graph, name)) for name in schema}
    offenders = {
        name: [other for other in others if other.startswith(SCHEMA_MAY_NOT_LOAD)]
        for name, others in loaded.items()
    }
    assert {name: others for name, others in offenders.items() if others} == {}
    assert "polystab_drake.parameters" in loaded["polystab_drake.scenarios"]
    assert "polystab_drake.geometry" in loaded["polystab_drake.scenarios"]


def test_the_shared_parameters_are_the_lowest_module():
    """parameters.py sits below the schema and the systems: it imports no module of ours and
    nothing of Drake, so both may import it without importing each other."""
    path = PACKAGE / "parameters.py"
    imported = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
    assert not {name for name in imported if name.startswith(("polystab_drake", "pydrake"))}
    assert _Imports(PACKAGE / "systems" / "friction.py") >= {"polystab_drake.parameters"}


def _AllScenarios():
    for path in sorted(DIAGRAMS.glob("*.yaml")):
        for name in ScenarioNamesInFile(path):
            yield path, name


@pytest.mark.parametrize(
    "path, name", list(_AllScenarios()), ids=lambda x: getattr(x, "stem", None) or str(x)
)
def test_every_shipped_scenario_pickles(path, name):
    scenario = ps.LoadScenario(filename=path, scenario_name=name)
    restored = pickle.loads(pickle.dumps(scenario))
    # The content, field by field (naming the one that did not survive), and its types
    # (the repr tells 9 from 9.0).
    for field in dc.fields(scenario):
        assert getattr(restored, field.name) == getattr(scenario, field.name), field.name
    assert repr(restored) == repr(scenario)
    # Equality compares the values: a restored copy that differs in one number is not equal.
    assert dc.replace(restored, duration=restored.duration + 1.0) != scenario


def _Compare(built, context_for_simulator, scenario):
    simulator = Simulator(built.diagram, context_for_simulator)
    ApplySimulatorConfig(built.simulator_config, simulator)
    simulator.AdvanceTo(1.0)
    plant_context = built.plant.GetMyContextFromRoot(simulator.get_context())
    q = built.plant.GetPositions(plant_context)
    log = ps.simulate(scenario, duration=1.0)
    return q, log


def test_plain_simulator_of_the_diagram_is_the_experiment():
    scenario = ps.LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
    diagram = MakePolytopeStabilizationDiagram(scenario)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(ps.factory.MakeSimulatorConfig(scenario.simulator), simulator)
    simulator.AdvanceTo(1.0)
    q = diagram.GetOutputPort("arm_state").Eval(simulator.get_context())[:4]
    log = ps.simulate(scenario, duration=1.0)
    assert log.time[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(q, log.q[-1], rtol=0, atol=1e-9)
    assert np.max(np.abs(q - scenario.initial_positions)) > 1e-3  # it moved


def test_a_moving_start_needs_only_set_initial_state():
    """cube_damped starts with an end-effector speed of 0.5 m/s. Drake has no default joint
    velocities, so the default context holds the positions and `SetInitialState` (or
    `CreateInitialContext`) adds the velocities; then a plain Simulator is `simulate`."""
    scenario = ps.LoadScenario(filename=DIAGRAMS / "cube_damped.yaml")
    built = BuildPolytopeStabilization(scenario)
    default = built.diagram.CreateDefaultContext()
    plant_context = built.plant.GetMyContextFromRoot(default)
    np.testing.assert_array_equal(
        built.plant.GetPositions(plant_context), scenario.initial_positions
    )
    context = built.CreateInitialContext()
    ydot = built.diagram.GetOutputPort("end_effector_state").Eval(context)[3:]
    np.testing.assert_allclose(ydot, scenario.initial_end_effector_velocity, atol=1e-12)
    simulator = Simulator(built.diagram, context)
    ApplySimulatorConfig(built.simulator_config, simulator)
    simulator.AdvanceTo(1.0)
    q = built.plant.GetPositions(built.plant.GetMyContextFromRoot(simulator.get_context()))
    log = ps.simulate(scenario, duration=1.0)
    np.testing.assert_allclose(q, log.q[-1], rtol=0, atol=1e-9)


def test_every_named_signal_is_logged():
    path_log = ps.simulate(ps.LoadScenario(filename=DIAGRAMS / "plane_circle.yaml"), duration=0.3)
    assert path_log.path_state.shape == (len(path_log.time), 4)
    assert path_log.path is not None
    # The logged path state is the path's coordinates of the logged end-effector.
    facet = path_log.polytope
    assert facet.num_facets == 6
    tracking = ps.simulate(ps.LoadScenario(filename=DIAGRAMS / "cube_tracking.yaml"), duration=0.3)
    assert tracking.tracking_reference.shape == (len(tracking.time), 6)
    np.testing.assert_allclose(
        tracking.tracking_reference[:, :3], tracking.reference.Positions(tracking.time), atol=1e-12
    )
    assert tracking.signals["switch_count"][-1, 0] == tracking.switch_count
    friction = ps.simulate(
        ps.LoadScenario(filename=DIAGRAMS / "plane_friction.yaml"), duration=0.2
    )
    assert friction.friction_torque.shape == friction.torque.shape
    assert "commanded_torque" in friction.signals


# --- bad input, as a new user makes it ------------------------------------------------------
BAD = [
    ("transversal: !PD {kp: -9.0}", "transversal.kp"),
    ("transversal: !PD {kp: .nan}", "transversal.kp"),
    ("redundant: {joints: [7]}", "redundant.joints"),
    (
        "polytope: !Vertices {points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, .nan]]}",
        r"polytope.points\[3\]",
    ),
    ("duration: .inf", "duration"),
    ("tangential: !DampedMotion {damping: -0.1}", "tangential.damping"),
    ("initial_positions: [0.0, 0.6, -1.2]", "initial_positions"),
    (
        "polytope: !Halfspaces {normals: [[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0]], "
        "offsets: [0, 0, 0, -1]}",
        "polytope",
    ),
    ("selection: {distance_method: fastest}", "selection.distance_method"),
    ("simulator: {integration_scheme: rk4}", "simulator.integration_scheme"),
    ("control_period: -0.01", "control_period"),
    ("transversal: !PID {kp: 9, kd: 6, ki: 60}", "transversal.ki"),
]


@pytest.mark.parametrize("data, key", BAD, ids=[key for _, key in BAD])
def test_load_names_the_key(data, key):
    with pytest.raises(ps.ScenarioError, match=key) as raised:
        ps.LoadScenario(filename=DIAGRAMS / "plane_point.yaml", data=data)
    assert "plane_point.yaml" in str(raised.value)


def test_a_short_initial_positions_blames_initial_positions_only():
    with pytest.raises(ps.ScenarioError) as raised:
        ps.LoadScenario(
            filename=DIAGRAMS / "plane_point.yaml", data="initial_positions: [0, 1, 2]"
        )
    assert "initial_positions" in str(raised.value)
    assert "initial_velocities" not in str(raised.value)


def test_a_scenario_changed_in_code_is_checked_at_build():
    scenario = ps.LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
    with pytest.raises(ps.ScenarioError, match="control_period"):
        BuildPolytopeStabilization(dc.replace(scenario, control_period=-1.0))
    with pytest.raises(ps.ScenarioError, match="duration"):
        ps.simulate(scenario, duration=math.inf)


def test_every_user_error_is_a_value_error():
    for error in (ps.ScenarioError, ps.PolytopeError, ps.SimulationError):
        assert issubclass(error, ValueError)


def test_a_wrong_directory_is_an_error_not_the_shipped_file():
    with pytest.raises(ps.ScenarioError, match="/no/such/dir/plane_point.yaml"):
        ps.LoadScenario(filename="/no/such/dir/plane_point.yaml")
    # A bare name is the shipped scenario; so is its package path.
    bare = ps.LoadScenario(filename="plane_point")
    package = ps.LoadScenario(filename="package://polystab_drake/diagrams/plane_point.yaml")
    assert bare == package
    assert bare.name == "plane_point"


def test_a_template_is_not_runnable():
    with pytest.raises(ps.ScenarioError, match="template.*runnable: circle_friction_uncomp"):
        ps.LoadScenario(
            filename=DIAGRAMS / "circle_friction.yaml", scenario_name="circle_friction_base"
        )
    assert "circle_friction_base" not in ScenarioNamesInFile(DIAGRAMS / "circle_friction.yaml")


CLI_BAD = [
    (["run", str(DIAGRAMS / "plane_point.yaml"), "--duration", "inf"], "--duration"),
    (["run", "/no/such/dir/plane_point.yaml"], "does not exist"),
    (["run", "plane_point", "--html", "/proc/polystab/run.html"], "--html"),
    (["run", "plane_point", "--plot", "out/figure.xyz"], "figure format"),
    (["run", "circle_friction"], "--scenario-name"),
]


@pytest.mark.parametrize("argv, message", CLI_BAD, ids=[m for _, m in CLI_BAD])
def test_cli_user_errors_are_one_line_and_exit_2(argv, message, capsys, monkeypatch):
    simulated = []
    monkeypatch.setattr(simulation, "simulate", lambda *a, **k: simulated.append(1))
    status = _RunCli(argv)
    out, err = capsys.readouterr()
    assert status == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and out == ""
    assert simulated == []


def test_cli_bad_value_in_a_scenario_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        (DIAGRAMS / "plane_point.yaml").read_text() + "\ntangential: !DampedMotion {damping: -1}\n"
    )
    assert cli.main(["run", str(bad), "--no-progress"]) == 2
    out, err = capsys.readouterr()
    assert "tangential.damping" in err and str(bad) in err and out == ""


def test_cli_version_and_summary_say_never(capsys):
    assert _RunCli(["--version"]) == 0
    assert capsys.readouterr().out.startswith("polystab ")
    assert cli._When(math.inf) == "never (not within the run)"


def _RunCli(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as exit_:  # argparse's own errors
        return exit_.code


def test_ctrl_c_keeps_what_was_simulated(monkeypatch, tmp_path, capsys):
    """A KeyboardInterrupt inside the run returns the log so far and still writes the
    recording and the plot; the CLI exits 130."""

    class InterruptedSimulator(simulation.Simulator):
        def AdvanceTo(self, t):
            if t > 0.3:
                raise KeyboardInterrupt
            return super().AdvanceTo(t)

    monkeypatch.setattr(simulation, "Simulator", InterruptedSimulator)
    html, plot = tmp_path / "run.html", tmp_path / "run.png"
    status = cli.main(
        ["run", "plane_point", "--html", str(html), "--plot", str(plot), "--no-progress"]
    )
    out, err = capsys.readouterr()
    assert status == 130
    assert "[interrupted]" in out and "interrupted at t = 0.200 s" in err  # the last step reached
    assert html.stat().st_size > 100_000 and plot.stat().st_size > 10_000


def test_ctrl_c_while_drawing_the_plot_is_one_line(monkeypatch, tmp_path, capsys):
    """A KeyboardInterrupt after the run, while the figure is drawn: the recording stays,
    the half-written figure is removed, one line on stderr, exit 130 (no traceback)."""
    import polystab_drake.plotting as plotting

    def InterruptedPlot(log, path=None):
        Path(path).write_bytes(b"half a png")
        raise KeyboardInterrupt

    monkeypatch.setattr(plotting, "PlotRun", InterruptedPlot)
    html, plot = tmp_path / "run.html", tmp_path / "run.png"
    status = cli.main(
        [
            "run",
            "plane_point",
            "--duration",
            "0.2",
            "--html",
            str(html),
            "--plot",
            str(plot),
            "--no-progress",
        ]
    )
    out, err = capsys.readouterr()
    assert status == 130
    assert err.strip().splitlines() == [
        f"polystab: interrupted while writing {plot} (not written)"
    ]
    assert html.stat().st_size > 100_000 and not plot.exists()

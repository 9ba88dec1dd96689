"""Scenario files, the command line, Meshcat recordings, and named errors for bad input."""

import ast
import base64
import dataclasses as dc
import re
from pathlib import Path

import numpy as np
import pytest

import polystab_drake as ps
from polystab_drake.cli import main as polystab_main
from polystab_drake.scenarios import (
    PointTarget,
    ScenarioNamesInFile,
    ShippedScenarioNames,
    TemplateNamesInFile,
)


def RecordingBytes(html: str) -> bytes:
    """The scene and animation commands a static Meshcat page embeds (base64 msgpack)."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return b"".join(base64.b64decode(blob) for blob in blobs)


@pytest.fixture(scope="module")
def plane_point(diagrams_dir):
    return ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml")


def test_every_scenario_file_loads(diagrams_dir):
    files = sorted(diagrams_dir.glob("*.yaml"))
    assert files, "no scenario files"
    for path in files:
        for key in ScenarioNamesInFile(path):
            scenario = ps.LoadScenario(filename=path, scenario_name=key)
            expected = path.stem if key is None else key
            assert scenario.name == expected, f"{path.name}: name should match {expected}"


def test_misspelled_key_is_named(plane_point):
    with pytest.raises(ps.ScenarioError, match="initial_positons"):
        ps.LoadScenario(data="initial_positons: [0, 0, 0, 0]")
    with pytest.raises(ps.ScenarioError, match="lowr"):
        ps.LoadScenario(data="polytope: !Box {lowr: [0, 0, 0]}")


def test_bad_values_are_named():
    with pytest.raises(ps.ScenarioError, match="duration"):
        ps.LoadScenario(data="duration: -1")
    with pytest.raises(ps.ScenarioError, match="initial_velocities"):
        ps.LoadScenario(data="initial_velocities: [0, 0]")
    with pytest.raises(ps.ScenarioError, match="does not exist"):
        ps.LoadScenario(filename="no_such_scenario.yaml")
    with pytest.raises(ps.ScenarioError, match="rest_at_way_points: needs tangential.way_points"):
        ps.LoadScenario(data="tangential: !Tracking {rest_at_way_points: true}")


def test_data_overrides_file(diagrams_dir):
    scenario = ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml", data="duration: 2.5")
    assert scenario.duration == 2.5
    assert scenario.name == "plane_point"


def test_singular_initial_pose_names_the_singular_value(plane_point):
    stretched = dc.replace(plane_point, initial_positions=[0.0, 0.0, 0.0, 0.0])  # straight up
    with pytest.raises(ps.ScenarioError, match=r"smallest singular value \d\.\d\de[+-]\d\d"):
        ps.simulate(stretched, duration=0.1)


def test_polytope_out_of_reach_is_named(plane_point):
    far = ps.LoadScenario(
        data="polytope: !Box {lower: [5, 5, 5], upper: [6, 6, 6]}\nselection: {fixed_facet: 0}"
    )
    with pytest.raises(ps.ScenarioError, match="outside the arm's reach"):
        ps.simulate(far, duration=0.1)


def test_unreachable_target_is_named(plane_point):
    far_target = dc.replace(plane_point, tangential=PointTarget(target=[3.0, -0.1, 0.0]))
    with pytest.raises(ps.ScenarioError, match="tangential.target"):
        ps.simulate(far_target, duration=0.1)


def test_diverging_run_stops_with_when_and_why(plane_point):
    # A violent start drives the arm through a singular configuration.
    violent = dc.replace(plane_point, initial_velocities=[0.0, 15.0, -15.0, 0.0])
    with pytest.raises(ps.SimulationError, match=r"t = \d+\.\d+ s") as error:
        ps.simulate(violent, duration=2.0)
    assert re.search(r"singular|diverged|non-finite", str(error.value))


def test_cli_writes_an_offline_recording_and_a_plot(diagrams_dir, tmp_path, capsys):
    html = tmp_path / "plane.html"
    png = tmp_path / "plane.png"
    code = polystab_main(
        [
            "run",
            str(diagrams_dir / "plane_point.yaml"),
            "--duration",
            "1.0",
            "--html",
            str(html),
            "--plot",
            str(png),
            "--no-progress",
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "final distance" in out and "reached 1 mm" in out
    text = html.read_text()
    assert len(text) > 1_000_000  # meshcat's JavaScript is inlined
    # Opens with no network: no script or stylesheet is fetched from elsewhere.
    assert not re.search(r"<script[^>]+src=\"https?://", text)
    assert not re.search(r"<link[^>]+href=\"https?://", text)
    scene = RecordingBytes(text)
    assert b"/polystab/task_frame/polytope/faces" in scene  # the polytope is in the scene
    assert b"/drake/visualizer/polystab_arm" in scene  # so is the arm
    assert b"animation" in scene and b"/polystab/task_frame/trail" in scene  # and it animates
    assert png.stat().st_size > 10_000


def test_cli_reports_bad_input_without_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("duraton: 1\n")
    assert polystab_main(["run", str(bad), "--no-progress"]) == 2
    assert "duraton" in capsys.readouterr().err


def test_live_meshcat_draws_the_scene(plane_point):
    from polystab_drake.visualization import StartLocalMeshcat

    meshcat = StartLocalMeshcat()
    log = ps.simulate(plane_point, duration=0.3, meshcat=meshcat)
    assert meshcat.HasPath("/polystab/task_frame/polytope/faces")
    assert meshcat.HasPath("/polystab/task_frame/trail/0")
    assert meshcat.HasPath(f"/polystab/task_frame/selected_facet/{log.facet[-1]}")
    assert np.all(np.isfinite(log.q))


# --- the schema documents itself -------------------------------------------------------------
SCHEMA_FILES = [
    *sorted((Path(ps.__file__).parent / "scenarios").glob("*.py")),
    Path(ps.__file__).parent / "parameters.py",
]
NUMBER_TYPES = {"float", "list[float]", "list[list[float]]", "float | None", "list[float] | None"}
# A unit in parentheses: "(m)", "(1/s^2, > 0)", "(N m s/rad)", "(degrees)", "(kg)",
# "(dimensionless)".
UNIT = re.compile(
    r"\([^()]*?(?<![A-Za-z'])(m|s|rad|N|kg|degrees|dimensionless|SI units)(?![A-Za-z])"
)


def SchemaFields(files):
    """(class, field, annotation, default, docstring or None) of every dataclass field in
    `files`, read from the source (attribute docstrings are not kept at run time)."""
    for path in files:
        for node in ast.parse(path.read_text()).body:
            if not isinstance(node, ast.ClassDef) or not any(
                "dataclass" in ast.unparse(decorator) for decorator in node.decorator_list
            ):
                continue
            for k, statement in enumerate(node.body):
                if not isinstance(statement, ast.AnnAssign):
                    continue
                following = node.body[k + 1] if k + 1 < len(node.body) else None
                doc = None
                if isinstance(following, ast.Expr) and isinstance(following.value, ast.Constant):
                    doc = following.value.value if isinstance(following.value.value, str) else None
                default = ast.unparse(statement.value) if statement.value else ""
                annotation = ast.unparse(statement.annotation)
                yield node.name, statement.target.id, annotation, default, doc


def FieldProblems(files) -> list[str]:
    """What a field's docstring fails to say: anything, its unit (numbers), what a special
    default (None, 0, inf) means."""
    problems = []
    for owner, field, annotation, default, doc in SchemaFields(files):
        key = f"{owner}.{field}"
        if not doc:
            problems.append(f"{key}: no docstring")
            continue
        if annotation in NUMBER_TYPES and not UNIT.search(doc):
            problems.append(f"{key}: no unit in parentheses (or '(dimensionless)')")
        if default == "None" and "None" not in doc:
            problems.append(f"{key}: does not say what None means")
        if default == "math.inf" and "inf" not in doc:
            problems.append(f"{key}: does not say what inf means")
        if default in ("0", "0.0") and "0" not in doc:
            problems.append(f"{key}: does not say what 0 means")
    return problems


def test_every_schema_field_is_documented():
    fields = list(SchemaFields(SCHEMA_FILES))
    assert len(fields) > 100 and len({owner for owner, *_ in fields}) >= 30  # all were read
    assert FieldProblems(SCHEMA_FILES) == []


def test_an_undocumented_field_is_found(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(
        "import dataclasses as dc\nimport math\n\n\n@dc.dataclass\nclass Bad:\n"
        "    gain: float = 1.0\n"
        '    offset: float = 0.0\n    """An offset (m)."""\n'
        '    limit: float = math.inf\n    """A limit (m)."""\n'
        '    period: float | None = None\n    """A period (s)."""\n'
        '    weight: float = 2.0\n    """A weight, the thesis\'s."""\n'
    )
    assert FieldProblems([bad]) == [
        "Bad.gain: no docstring",
        "Bad.offset: does not say what 0 means",
        "Bad.limit: does not say what inf means",
        "Bad.period: does not say what None means",
        "Bad.weight: no unit in parentheses (or '(dimensionless)')",
    ]


# --- names: every shipped scenario by its bare name, the cube_path family in one file --------
def test_every_shipped_scenario_loads_by_its_unique_bare_name(diagrams_dir):
    names = ShippedScenarioNames()
    in_files = [
        (path, key)
        for path in sorted(diagrams_dir.glob("*.yaml"))
        for key in ScenarioNamesInFile(path)
    ]
    assert len(names) == len(in_files) >= 27  # no name is in two files
    for name, (path, key) in names.items():
        by_name = ps.LoadScenario(filename=name)
        assert by_name == ps.LoadScenario(filename=path, scenario_name=key)
        assert by_name.name == name


def test_the_cube_path_family_is_one_file_of_variants(diagrams_dir):
    path = diagrams_dir / "cube_path.yaml"
    assert ScenarioNamesInFile(path) == [
        "cube_path",
        "cube_path_aggressive",
        "cube_path_lqr",
        "cube_path_slow_corners",
    ]
    assert TemplateNamesInFile(path) == ["cube_path_base"]
    base = ps.LoadScenario(filename=path)  # no name given: the one named as the file
    assert base == ps.LoadScenario(filename="cube_path")
    changes = {
        "cube_path_aggressive": {"transversal"},
        "cube_path_lqr": {"transversal"},
        "cube_path_slow_corners": {"tangential", "selection"},
    }
    for name, changed in changes.items():
        variant = ps.LoadScenario(filename=name)
        differs = {
            field.name
            for field in dc.fields(ps.Scenario)
            if getattr(variant, field.name) != getattr(base, field.name)
        }
        assert differs == {"name", "description"} | changed, name
    slow = ps.LoadScenario(filename="cube_path_slow_corners")
    assert (slow.selection.epsilon, slow.selection.dwell_time) == (0.003, 0.15)
    assert (slow.tangential.ridge_slowdown, slow.tangential.speed) == (0.03, 0.05)
    assert slow.tangential.path == base.tangential.path
    # The three files it replaced are gone; their paths say how to run them now.
    with pytest.raises(ps.ScenarioError, match="runs by its bare name: cube_path_lqr"):
        ps.LoadScenario(filename=diagrams_dir / "cube_path_lqr.yaml")


SCENARIO_NAME_ERRORS = [
    (dict(filename="circle_friction"), "holds several scenarios: pick one with scenario_name"),
    (dict(filename="plane_point", scenario_name="plane"), "holds one scenario"),
    (dict(filename="cube_path_lqr", scenario_name="cube_path"), "names the scenario"),
    (dict(filename="cube_path", scenario_name="cube_path_base"), "is a template"),
    (dict(filename="cube_path", scenario_name="cube_path_pid"), "no scenario 'cube_path_pid'"),
    (dict(filename="cube_path_pid"), "nor is it a shipped scenario: bowl_damped, circle_fr"),
]


@pytest.mark.parametrize("arguments, message", SCENARIO_NAME_ERRORS, ids=lambda x: str(x)[:40])
def test_a_wrong_scenario_name_is_named(arguments, message):
    with pytest.raises(ps.ScenarioError, match=re.escape(message)):
        ps.LoadScenario(**arguments)
    assert ps.LoadScenario(filename="plane_point", scenario_name="plane_point").name == (
        "plane_point"
    )


def test_each_option_list_is_defined_once():
    """The option strings the schema checks are the ones the code that takes them defines."""
    from polystab_drake import parameters, paths
    from polystab_drake import scenarios as schema
    from polystab_drake.geometry import polytope
    from polystab_drake.systems import selector

    assert schema.DISTANCE_METHODS is polytope.METHODS is selector.DISTANCE_METHODS
    assert schema.RIDGE_SCORES is parameters.RIDGE_SCORES is selector.RIDGE_SCORES
    assert schema.LEVEL_SETS is paths.LEVEL_SETS
    with pytest.raises(ps.ScenarioError, match="selection.ridge_score: must be one of"):
        ps.LoadScenario(filename="plane_point", data="selection: {ridge_score: best}")
    with pytest.raises(ps.ScenarioError, match="level_set: must be one of distance, squared"):
        ps.LoadScenario(
            filename="plane_circle",
            data="tangential: !PathFollowing {path: !Circle {level_set: cubed}}",
        )

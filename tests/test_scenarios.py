"""Scenario files, the command line, Meshcat recordings, and named errors for bad input."""

import base64
import dataclasses as dc
import re

import numpy as np
import pytest

import polystab_drake as ps
from polystab_drake.cli import main as polystab_main
from polystab_drake.scenarios import PointTarget, ScenarioNamesInFile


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

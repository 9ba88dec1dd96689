"""Every notebook in notebooks/ runs top to bottom (shortened, headless, from a folder that is
not notebooks/), is committed without outputs, and every scenario file has one."""

import re

import nbformat
import pytest
from conftest import DIAGRAMS, NOTEBOOKS
from nbclient import NotebookClient

from polystab_drake.arm_model import ExampleRobotDataRoot

NOTEBOOK_PATHS = sorted(NOTEBOOKS.glob("*.ipynb"))


def test_every_scenario_file_has_a_notebook():
    missing = [
        p.stem for p in DIAGRAMS.glob("*.yaml") if not (NOTEBOOKS / f"{p.stem}.ipynb").exists()
    ]
    assert not missing, f"README promises a notebook per scenario file; none for {missing}"


# A duration written in a notebook (a number after `duration=` or as the shortening
# variable's default) repeats, and drifts from, the scenario file's.
WRITTEN_DURATION = re.compile(r"duration\s*=\s*[0-9.]|POLYSTAB_NOTEBOOK_DURATION\"\s*,\s*[0-9.]")


def test_notebooks_take_durations_from_the_scenario_files():
    written = {
        path.name: line
        for path in NOTEBOOK_PATHS
        for cell in nbformat.read(path, as_version=4).cells
        if cell.cell_type == "code"
        for line in cell.source.splitlines()
        if WRITTEN_DURATION.search(line)
    }
    assert written == {}
    assert WRITTEN_DURATION.search(
        'duration = float(os.environ.get("POLYSTAB_NOTEBOOK_DURATION", 40.0))'
    )


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=[p.stem for p in NOTEBOOK_PATHS])
def test_notebook_runs(path, monkeypatch, tmp_path):
    notebook = nbformat.read(path, as_version=4)
    if (
        notebook.metadata.get("polystab", {}).get("requires") == "arms"
        and not ExampleRobotDataRoot()
    ):
        pytest.skip("needs the [arms] extra (example-robot-data)")
    for cell in notebook.cells:
        if cell.cell_type == "code":
            assert not cell.outputs, f"{path.name} is committed with outputs: strip them"
    monkeypatch.setenv("POLYSTAB_NOTEBOOK_DURATION", "0.5")
    monkeypatch.setenv("POLYSTAB_HEADLESS", "1")  # no live Meshcat; the recording only
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        # Started elsewhere than notebooks/: the scenarios are found by their bare names.
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
    errors = [
        output
        for cell in notebook.cells
        for output in cell.get("outputs", [])
        if output.get("output_type") == "error"
    ]
    assert not errors
    printed = "".join(
        output.get("text", "")
        for cell in notebook.cells
        for output in cell.get("outputs", [])
        if output.get("output_type") == "stream"
    )
    assert "Meshcat listening" not in printed, "a headless run advertised a Meshcat URL"

"""Every notebook in notebooks/ runs top to bottom (shortened) and is committed without outputs."""

import nbformat
import pytest
from conftest import NOTEBOOKS
from nbclient import NotebookClient

from polystab_drake.arm_model import ExampleRobotDataRoot

NOTEBOOK_PATHS = sorted(NOTEBOOKS.glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOK_PATHS, ids=[p.stem for p in NOTEBOOK_PATHS])
def test_notebook_runs(path, monkeypatch):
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
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
    errors = [
        output
        for cell in notebook.cells
        for output in cell.get("outputs", [])
        if output.get("output_type") == "error"
    ]
    assert not errors

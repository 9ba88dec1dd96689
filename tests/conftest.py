"""Shared paths: the repository, its scenario files (`DIAGRAMS`) and notebooks (`NOTEBOOKS`),
and the `diagrams_dir` fixture. Nothing Drake is built here: each test module builds its own."""

from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
DIAGRAMS = REPOSITORY / "diagrams"
NOTEBOOKS = REPOSITORY / "notebooks"


@pytest.fixture(scope="session")
def diagrams_dir() -> Path:
    return DIAGRAMS

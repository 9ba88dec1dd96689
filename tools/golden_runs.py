"""Refactoring guard: simulate every shipped scenario for a short time and save, or compare
against, the logged arrays.

    python tools/golden_runs.py save out/golden.npz      # before a change
    python tools/golden_runs.py compare out/golden.npz   # after: max |difference| per scenario

A change that should not move any number (a refactor) must compare to 1e-12.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

FIELDS = ("time", "q", "v", "end_effector", "facet", "torque", "transversal_state")
SKIP = {"sphere_damped_100000"}  # the same controller as the 12000-facet run, 10 s to build


def Runs(duration: float):
    from polystab_drake.scenarios import LoadScenario, ScenarioNamesInFile
    from polystab_drake.simulation import simulate

    diagrams = Path(__file__).resolve().parents[1] / "diagrams"
    for path in sorted(diagrams.glob("*.yaml")):
        if path.stem in SKIP:
            continue
        for name in ScenarioNamesInFile(path):
            key = path.stem if name is None else f"{path.stem}:{name}"
            scenario = LoadScenario(filename=path, scenario_name=name)
            log = simulate(scenario, duration=min(duration, scenario.duration))
            yield key, {field: np.asarray(getattr(log, field), dtype=float) for field in FIELDS}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("mode", choices=["save", "compare"])
    parser.add_argument("file")
    parser.add_argument("--duration", type=float, default=1.0)
    args = parser.parse_args()
    if args.mode == "save":
        arrays = {}
        for key, fields in Runs(args.duration):
            print(key, flush=True)
            arrays.update({f"{key}/{field}": value for field, value in fields.items()})
        Path(args.file).parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(args.file, **arrays)
        return 0
    golden = np.load(args.file)
    worst = 0.0
    for key, fields in Runs(args.duration):
        if f"{key}/time" not in golden:
            print(f"{key:40s} new (not in {args.file})", flush=True)
            continue
        diffs = {}
        for field, value in fields.items():
            reference = golden[f"{key}/{field}"]
            diffs[field] = (
                np.inf
                if reference.shape != value.shape
                else float(np.max(np.abs(reference - value)))
            )
        largest = max(diffs.values())
        worst = max(worst, largest)
        print(f"{key:40s} max |diff| {largest:.3e}  ({max(diffs, key=diffs.get)})", flush=True)
    print(f"worst {worst:.3e}")
    return 0 if worst <= 1e-12 else 1


if __name__ == "__main__":
    sys.exit(main())

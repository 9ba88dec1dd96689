"""Refactoring guard: simulate every shipped scenario for a short time and save, or compare
against, the logged arrays.

    python tools/golden_runs.py save out/golden.npz      # before a change
    python tools/golden_runs.py compare out/golden.npz   # after: max |difference| per scenario

A change that should not move any number (a refactor) must compare to 1e-12. Runs are keyed
by the scenario's name (files saved with ``<file stem>:<scenario name>`` keys compare too); a
scenario in the file but not run is an error.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

FIELDS = ("time", "q", "v", "end_effector", "facet", "torque", "transversal_state")
SKIP = {"sphere_damped_100000"}  # the same controller as the 12000-facet run, 10 s to build


def Runs(duration: float):
    """(scenario name, logged arrays) of every shipped scenario, keyed by the scenario's name
    (unique across the files, so a scenario that moves between files keeps its key)."""
    from polystab_drake.scenarios import LoadScenario, ScenarioNamesInFile
    from polystab_drake.simulation import simulate

    diagrams = Path(__file__).resolve().parents[1] / "diagrams"
    seen = {}
    for path in sorted(diagrams.glob("*.yaml")):
        for name in ScenarioNamesInFile(path):
            scenario = LoadScenario(filename=path, scenario_name=name)
            if scenario.name in SKIP:
                continue
            if scenario.name in seen:
                other = seen[scenario.name]
                raise SystemExit(f"{path}: scenario name {scenario.name} is also in {other}")
            seen[scenario.name] = path
            log = simulate(scenario, duration=min(duration, scenario.duration))
            fields = {field: np.asarray(getattr(log, field), dtype=float) for field in FIELDS}
            yield scenario.name, fields


def GoldenKeys(golden) -> dict[str, str]:
    """{scenario name: the key prefix it was saved under}: files saved before the keys were
    scenario names used ``<file stem>:<scenario name>`` for a file holding several."""
    prefixes = {name.rsplit("/", 1)[0] for name in golden.files}
    return {prefix.rsplit(":", 1)[-1]: prefix for prefix in prefixes}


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
    saved = GoldenKeys(golden)
    worst = 0.0
    compared = set()
    for key, fields in Runs(args.duration):
        if key not in saved:
            print(f"{key:40s} new (not in {args.file})", flush=True)
            continue
        compared.add(key)
        diffs = {}
        for field, value in fields.items():
            reference = golden[f"{saved[key]}/{field}"]
            diffs[field] = (
                np.inf
                if reference.shape != value.shape
                else float(np.max(np.abs(reference - value)))
            )
        largest = max(diffs.values())
        worst = max(worst, largest)
        print(f"{key:40s} max |diff| {largest:.3e}  ({max(diffs, key=diffs.get)})", flush=True)
    missing = sorted(set(saved) - compared)
    for key in missing:
        print(f"{key:40s} missing (in {args.file}, not run)", flush=True)
    print(f"worst {worst:.3e} over {len(compared)} scenarios")
    return 0 if worst <= 1e-12 and not missing else 1


if __name__ == "__main__":
    sys.exit(main())

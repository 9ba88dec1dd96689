"""A run drawn again from its log: the arm at every logged sample, with the part (and, from a
`SimulationLog`, the trail), as a self-contained Meshcat recording. Nothing is simulated, so
the replay cannot change the run (a live visualizer's publish events would change an
error-controlled integrator's steps). Used by ``polystab sweep --run N --html`` and
``polystab replay`` (an LCM log of ``polystab hardware``)."""

from __future__ import annotations


def RecordPositions(scenario, times, positions, html_path, log=None) -> int:
    """A self-contained recording of the arm at `positions` (K, N) at `times` (K,), with the
    part, drawn as the factory draws a run (nothing is simulated: a replay); with a
    `SimulationLog` `log`, its trail too. `scenario` is the one that ran (its resolved form
    saves placing an ``!Auto`` arm again). Returns the number of frames (K)."""
    import dataclasses as dc

    from pydrake.geometry import MeshcatVisualizer

    from polystab_drake import scenarios as schema
    from polystab_drake.factory import BuildPolytopeStabilization
    from polystab_drake.visualization import DrawTrail, SaveRecording, StartLocalMeshcat

    meshcat = StartLocalMeshcat()
    # The simulated diagram draws the arm and the part; its plant is set to each sample and
    # only its Meshcat visualizers publish (the controller is not evaluated: at a default
    # context it may stand at a singular pose).
    built = BuildPolytopeStabilization(dc.replace(scenario, driver=schema.Simulated()), meshcat)
    context = built.diagram.CreateDefaultContext()
    plant_context = built.plant.GetMyMutableContextFromRoot(context)
    visualizers = [
        (system, system.GetMyContextFromRoot(context))
        for system in built.diagram.GetSystems()
        if isinstance(system, MeshcatVisualizer)
    ]
    meshcat.StartRecording(set_visualizations_while_recording=True)
    for time, q in zip(times, positions, strict=True):
        context.SetTime(float(time))
        built.plant.SetPositions(plant_context, q)
        for system, system_context in visualizers:
            system.ForcedPublish(system_context)
    if log is not None and len(log.time):
        DrawTrail(meshcat, log, built.X_WT, recording=True)
    SaveRecording(meshcat, html_path)
    return len(times)

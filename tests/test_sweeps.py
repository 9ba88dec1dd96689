"""Sweeps on Dask: loading and checking, a table independent of the number of workers, runs
that fail as rows, restarts that skip finished rows, the figure and the command line; every
shipped scenario swept and Monte-Carlo'd, the true end-effector logged, the unguarded script.

Dask clusters here are LocalClusters: the module's one-worker cluster (`one_worker`, started
once for the sweeps that only need a worker) and those `RunSweep` starts and stops itself (the
two-worker table, the command line, the unguarded script).
"""

import subprocess
import sys

import matplotlib
import numpy as np
import pandas as pd
import pytest
from conftest import DIAGRAMS

from polystab_drake import cli
from polystab_drake.scenarios import LoadScenario, ScenarioError, ScenarioNamesInFile
from polystab_drake.sweeps import (
    SWEEP_METRICS,
    UNGUARDED_SCRIPT,
    ArmLinkCount,
    LoadSweep,
    PlotSweep,
    RunSweep,
    SweepRuns,
)

matplotlib.use("Agg")

SMALL = f"""
scenario: {DIAGRAMS / "plane_point.yaml"}
duration: 0.3
grid:
  transversal.kp: [9.0, 16.0]
samples: 2
seed: 3
uncertainty: {{mass: 0.1, com: 0.002}}
"""

# plane_point's tangential PD 1 / 2 cannot hold a 20 % heavier arm: the point runs away
# and the wrist diverges at ~1.5 s; a tangential PD 9 / 6 holds it.
DIVERGING = f"""
scenario: {DIAGRAMS / "plane_point.yaml"}
duration: 2.0
grid:
  tangential.kp: [1.0, 9.0]
  tangential.kd: [6.0]
seed: 1
uncertainty: {{mass: [0.2, 0.2]}}
"""


def test_load_builds_and_checks_every_run():
    sweep = LoadSweep(data=SMALL)
    assert len(sweep.runs) == 4
    assert [run.grid["transversal.kp"] for run in sweep.runs] == [9.0, 9.0, 16.0, 16.0]
    assert sweep.runs[2].scenario.transversal.kp == 16.0
    # The draw depends on (seed, sample) only: every grid point meets the same arms.
    assert sweep.runs[0].drawn == sweep.runs[2].drawn
    assert sweep.runs[0].drawn != sweep.runs[1].drawn
    assert all(abs(m) <= 0.1 for m in sweep.runs[1].scenario.uncertainty.mass)
    assert len(sweep.runs[1].scenario.uncertainty.com) == 4


@pytest.mark.parametrize(
    "change, message",
    [
        (("transversal.kp: [9.0, 16.0]", "transversal.kq: [9.0]"), r"grid\.transversal\.kq"),
        (("transversal.kp: [9.0, 16.0]", "transversal.kp: [9.0, -1.0]"), r"transversal\.kp"),
        (("mass: 0.1", "mass: 1.5"), r"uncertainty\.mass"),
        (("mass: 0.1", "friction: 0.1"), r"no friction"),
        (("samples: 2", "samples: 0"), "samples"),
        (("seed: 3", "seed: 3\nsurprise: 1"), "surprise"),
    ],
)
def test_bad_sweeps_are_named_before_running(change, message):
    with pytest.raises(ScenarioError, match=message):
        LoadSweep(data=SMALL.replace(*change))


def test_scenario_is_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "studies").mkdir()
    path = tmp_path / "studies" / "sweep.yaml"
    path.write_text(SMALL.replace(str(DIAGRAMS / "plane_point.yaml"), "../plane_point.yaml"))
    with pytest.raises(ScenarioError, match="does not exist"):
        LoadSweep(filename=path)
    (tmp_path / "plane_point.yaml").write_text((DIAGRAMS / "plane_point.yaml").read_text())
    assert len(LoadSweep(filename=path).runs) == 4


def test_shipped_sweeps_load():
    for path in sorted((DIAGRAMS / "sweeps").glob("*.yaml")):
        sweep = LoadSweep(filename=path)
        assert sweep.runs, path.name


@pytest.fixture(scope="module")
def one_worker():
    """The address of a LocalCluster of one worker process, one thread, as `RunSweep` starts
    for ``workers=1``, shared by the module's sweeps that pass it as their scheduler."""
    from polystab_drake.sweeps.running import _StartLocalCluster

    cluster = _StartLocalCluster(1)
    yield cluster.scheduler_address
    cluster.close()


def test_one_and_two_workers_give_the_same_table(tmp_path, one_worker):
    sweep = LoadSweep(data=SMALL)
    one = RunSweep(sweep, scheduler=one_worker, progress=False)
    two = RunSweep(sweep, workers=2, output=tmp_path / "two.parquet", progress=False)
    here = RunSweep(sweep, workers=0, progress=False)  # in this process, no Dask
    assert (one["error"] == "").all(), one["error"].tolist()
    assert len(one) == 4
    pd.testing.assert_frame_equal(one.drop(columns="wall_time"), two.drop(columns="wall_time"))
    pd.testing.assert_frame_equal(one.drop(columns="wall_time"), here.drop(columns="wall_time"))
    written = pd.read_parquet(tmp_path / "two.parquet")
    pd.testing.assert_frame_equal(written.drop(columns="wall_time"), two.drop(columns="wall_time"))
    for column in ("run", "transversal.kp", "sample", "mass[0]", "com[3].z", *SWEEP_METRICS):
        assert column in one.columns
    assert np.isfinite(one["final_distance"]).all()


def test_diverging_runs_are_rows_with_their_error_and_restarts_skip_done_rows(
    tmp_path, one_worker
):
    sweep = LoadSweep(data=DIVERGING)
    output = tmp_path / "diverging.parquet"
    table = RunSweep(sweep, scheduler=one_worker, output=output, progress=False)
    assert len(table) == 2
    soft, stiff = table.iloc[0], table.iloc[1]
    assert soft["error"].startswith("SimulationError: scenario 'plane_point' stopped at t")
    assert np.isnan(soft["final_distance"])
    assert stiff["error"] == "" and np.isfinite(stiff["final_distance"])
    # A restart with the same output runs nothing again: the rows (and their wall times)
    # are the ones already written.
    again = RunSweep(sweep, output=output, progress=False)
    pd.testing.assert_frame_equal(table, again)
    # A partial table is completed: only the missing row is run.
    table.iloc[:1].to_parquet(output, index=False)
    completed = RunSweep(sweep, scheduler=one_worker, output=output, progress=False)
    assert completed.loc[0, "wall_time"] == table.loc[0, "wall_time"]
    pd.testing.assert_frame_equal(
        completed.drop(columns="wall_time"), table.drop(columns="wall_time")
    )


def _FakeTable():
    rng = np.random.default_rng(0)
    rows = []
    for variant in ("nominal", "robust"):
        for kp in (9.0, 16.0):
            for sample in range(5):
                rows.append(
                    {
                        "run": len(rows),
                        "run_key": str(len(rows)),
                        "variant": variant,
                        "transversal.kp": kp,
                        "sample": sample,
                        **{name: rng.uniform() for name in SWEEP_METRICS},
                        "error": "",
                        "wall_time": 1.0,
                    }
                )
    return pd.DataFrame(rows)


def test_plot_sweep(tmp_path):
    table = _FakeTable()
    PlotSweep(table, path=tmp_path / "sweep.png")  # the default figure
    assert (tmp_path / "sweep.png").stat().st_size > 0
    # Each metric against kp, and its CDF (Monte Carlo), nominal and robust in each.
    figure = PlotSweep(table, y=["steady_distance", "peak_torque"])
    axes = figure.axes
    assert len(axes) == 2 * 2
    assert {line.get_label() for line in axes[1].get_lines()} == {"nominal", "robust"}
    single = PlotSweep(table, x="transversal.kp", y="peak_torque")
    assert len(single.axes) == 2


def test_cli_sweep_errors_are_one_line(tmp_path, capsys):
    assert cli.main(["sweep", str(tmp_path / "none.yaml")]) == cli.EXIT_USAGE
    assert "does not exist" in capsys.readouterr().err
    path = tmp_path / "bad.yaml"
    path.write_text(SMALL.replace("transversal.kp: [9.0, 16.0]", "transversal.kp: [-1.0]"))
    assert cli.main(["sweep", str(path)]) == cli.EXIT_USAGE
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "transversal.kp" in error
    good = tmp_path / "good.yaml"
    good.write_text(SMALL)
    assert cli.main(["sweep", str(good), "--out", str(tmp_path / "t.csv")]) == cli.EXIT_USAGE
    assert cli.main(["sweep", str(good), "--plot", str(tmp_path / "f.nope")]) == cli.EXIT_USAGE
    with pytest.raises(SystemExit):
        cli.main(["sweep", str(good), "--workers", "-1"])
    garbage = tmp_path / "garbage.parquet"
    garbage.write_text("not parquet")
    assert cli.main(["sweep", str(good), "--out", str(garbage)]) == cli.EXIT_USAGE
    assert "not a readable parquet table" in capsys.readouterr().err


def test_cli_sweep_runs(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(SMALL.replace("samples: 2", "samples: 1"))
    out, plot = tmp_path / "t.parquet", tmp_path / "f.png"
    code = cli.main(
        ["sweep", str(good), "--workers", "1", "--out", str(out), "--plot", str(plot)]
        + ["--no-progress"]
    )
    assert code == 0
    assert "runs            2" in capsys.readouterr().out
    assert len(pd.read_parquet(out)) == 2 and plot.stat().st_size > 0


def test_one_run_again_with_its_recording(tmp_path, capsys):
    """`polystab sweep FILE --run N [--html F]`: run N as the sweep ran it (the table's row,
    bit for bit), its recording replayed from its log; for a run that stopped, the log and
    the recording go up to the failure (also from `simulate` itself)."""
    from polystab_drake.simulation import SimulationError, simulate
    from polystab_drake.sweeps.running import RunSweepRow

    sweep = LoadSweep(data=DIVERGING)
    table = RunSweep(sweep, workers=0, progress=False)
    path = tmp_path / "diverging.yaml"
    path.write_text(DIVERGING)
    for n in (0, 1):
        html = tmp_path / f"run{n}.html"
        assert cli.main(["sweep", str(path), "--run", str(n), "--html", str(html)]) == 0
        printed = dict(
            (line.split(None, 1) + [""])[:2] for line in capsys.readouterr().out.splitlines()
        )
        row = table.iloc[n]
        for column in ("final_distance", "steady_distance", "switches", "peak_torque"):
            assert float(printed[column]) == row[column] or (
                np.isnan(row[column]) and printed[column] == "nan"
            )
        assert printed["error"] == row["error"]
        assert printed["recording"] == str(html) and html.stat().st_size > 100_000
    assert table.iloc[0]["error"].startswith("SimulationError")  # the soft PD's run stops
    logs = []
    RunSweepRow(SweepRuns(sweep)[0], logs)
    stopped = float(table.iloc[0]["error"].split("stopped at t = ")[1].split(" s")[0])
    assert abs(logs[0].time[-1] - stopped) <= 0.011  # the log up to the failure
    with pytest.raises(SimulationError) as raised:
        simulate(SweepRuns(sweep)[0].scenario, duration=2.0, html_path=tmp_path / "live.html")
    assert raised.value.log is not None and len(raised.value.log.time) > 100
    assert (tmp_path / "live.html").stat().st_size > 100_000
    assert cli.main(["sweep", str(path), "--run", "2"]) == cli.EXIT_USAGE
    assert "--run 2: the sweep has runs 0 to 1" in capsys.readouterr().err
    assert cli.main(["sweep", str(path), "--html", str(tmp_path / "x.html")]) == cli.EXIT_USAGE
    assert "--html needs --run N" in capsys.readouterr().err


def test_sweep_runs_repeat():
    sweep = LoadSweep(data=SMALL)
    assert [run.key for run in SweepRuns(sweep)] == [run.key for run in sweep.runs]


def test_surface_losses_and_time_to_stay_below():
    from polystab_drake.metrics import SurfaceLosses, TimeToStayBelow

    distance = np.array([0.05, 0.02, 0.005, 0.004, 0.02, 0.003, 0.002, 0.03, 0.001])
    assert SurfaceLosses(distance, 0.01) == 2  # two rises above epsilon after reaching it
    assert SurfaceLosses(np.full(4, 0.05), 0.01) == 0  # never reached: nothing lost
    time = np.arange(len(distance)) * 0.1
    assert TimeToStayBelow(time, distance, 0.01) == pytest.approx(0.8)
    assert TimeToStayBelow(time, distance, 1e-4) == np.inf


def test_the_steady_distance_away_from_switches_leaves_a_corner_out(diagrams_dir):
    """cube_path's first 6 s end 0.6 s after a corner switch: the mean over the last second
    counts the corner's transient, the steady distance away from switches the 0.4 s after
    it; plane_point has no switch, and the two are the same number."""
    from polystab_drake.metrics import RunMetrics, TrueDistances
    from polystab_drake.simulation import simulate

    log = simulate(LoadScenario(filename=diagrams_dir / "cube_path.yaml"), duration=6.0)
    last = log.switch_times[-1]
    assert 5.0 <= last < 5.5  # in the last second, and more than 0.5 s before its end
    metrics = RunMetrics(log)
    late = log.time >= log.time[-1] - 1.0
    away = late & ~((log.time >= last) & (log.time < last + 0.5))
    distance = TrueDistances(log)
    assert metrics["steady_distance_away"] == pytest.approx(np.mean(distance[away]), rel=1e-12)
    assert metrics["steady_distance_away"] < 0.6 * metrics["steady_distance"]
    # The path lies on the surface: a point is at least as far from it as from the surface.
    path = metrics["path_distance_after_settling"]
    assert metrics["max_distance_after_settling"] - 1e-12 <= path < 0.005
    plane = simulate(LoadScenario(filename=diagrams_dir / "plane_point.yaml"), duration=2.0)
    plain = RunMetrics(plane)
    assert plane.switch_times.size == 0
    assert plain["steady_distance_away"] == plain["steady_distance"]
    assert np.isnan(plain["path_distance_after_settling"])  # no path


# --- every shipped scenario, any arm ------------------------------------------------------------
def _ShippedScenarios():
    for path in sorted(DIAGRAMS.glob("*.yaml")):
        for name in ScenarioNamesInFile(path):
            marks = ()
            if path.stem == "sphere_damped_100000":
                marks = pytest.mark.skip(
                    reason="sphere_damped_12000 with 100000 facets: its part takes ~10 s to build"
                )
            yield pytest.param(path, name, id=name or path.stem, marks=marks)


@pytest.mark.parametrize("path, name", list(_ShippedScenarios()))
def test_every_shipped_scenario_sweeps_and_monte_carlos(path, name):
    """Two draws of masses, centres of mass, friction (where modelled), measurement noise
    and delay, 0.2 s each, run here: every row without error, its metrics finite. The noise
    makes the distances the true end-effector's (the factory's signal), on every arm and
    every task frame (`!Auto` ones too)."""
    base = LoadScenario(filename=path, scenario_name=name)
    friction = ", friction: 0.1" if base.friction is not None else ""
    sweep = LoadSweep(
        data=f"""
scenario: {path}
{f"scenario_name: {name}" if name else ""}
duration: 0.2
samples: 2
seed: 4
uncertainty: {{mass: 0.05, com: 0.001, position_noise: 1.0e-5, delay: 0.01{friction}}}
"""
    )
    table = RunSweep(sweep, workers=0, progress=False)
    assert len(table) == 2
    assert (table["error"] == "").all(), table["error"].tolist()
    links = ArmLinkCount(base)
    assert [c for c in table.columns if c.startswith("mass[")] == [
        f"mass[{k}]" for k in range(links)
    ]
    for metric in ("final_distance", "steady_distance", "peak_torque", "switches"):
        assert np.isfinite(table[metric]).all(), (metric, table[metric].tolist())


@pytest.mark.parametrize(
    "name, links", [("panda_cube_path", 7), ("ur5_sphere_damped_12000", 6), ("plane_point", 4)]
)
def test_links_are_counted_on_the_arm(name, links):
    """Scenarios that start from `initial_end_effector_position` (no joint positions to
    count) draw one mass per link of their arm."""
    sweep = LoadSweep(
        data=f"scenario: {DIAGRAMS / f'{name}.yaml'}\nsamples: 2\nuncertainty: {{mass: 0.1}}\n"
    )
    assert [len(run.scenario.uncertainty.mass) for run in sweep.runs] == [links, links]
    assert len(sweep.link_counts) == 1  # the arm parsed once


def test_grid_values_are_read_by_their_fields_type():
    sweep = LoadSweep(
        data=f"""
scenario: {DIAGRAMS / "plane_point.yaml"}
grid:
  transversal.kp: [9, 1.0e6]
  tangential.target: [[0.075, -1.0e-1, -0.15]]
"""
    )
    # YAML 1.1 reads 1.0e6 as a string and 9 as an int: both are floats of transversal.kp.
    assert sweep.grid["transversal.kp"] == [9.0, 1.0e6]
    kps = [run.scenario.transversal.kp for run in sweep.runs]
    assert kps == [9.0, 1.0e6] and all(type(kp) is float for kp in kps)
    assert sweep.runs[0].scenario.tangential.target == [0.075, -0.1, -0.15]


@pytest.mark.parametrize(
    "grid, message",
    [
        ("transversal.kp: [9.0, fast]", r"grid\.transversal\.kp: 'fast' is not of type float"),
        ("transversal.kp: [true]", r"grid\.transversal\.kp: True is not of type float"),
        ("selection.fixed_facet: [1.5]", r"grid\.selection\.fixed_facet: 1\.5 is not of type int"),
        ("torque_limits: [true, 1]", r"grid\.torque_limits: 1 is not of type bool"),
        ("tangential.target: [0.1]", r"grid\.tangential\.target: 0\.1 is not of type list"),
    ],
)
def test_grid_values_of_the_wrong_type_are_named(grid, message):
    with pytest.raises(ScenarioError, match=message):
        LoadSweep(data=f"scenario: {DIAGRAMS / 'plane_point.yaml'}\ngrid:\n  {grid}\n")


def test_true_end_effector_is_logged_when_the_controller_measures():
    """With measurement noise the log's end-effector is what the controller saw; the factory
    logs the plant's own (its kinematics at the logged joint positions, in the placed task
    frame of `!Auto`), and the metrics read it."""
    import dataclasses as dc

    from polystab_drake.factory import MakeControllerModel, TaskFrameTransform
    from polystab_drake.metrics import TrueDistances
    from polystab_drake.scenarios import Uncertainty
    from polystab_drake.simulation import simulate

    plane_point = LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
    assert "true_end_effector_position" not in simulate(plane_point, duration=0.05).signals
    scenario = LoadScenario(filename=DIAGRAMS / "three_joint_plane_point.yaml")
    noisy = dc.replace(scenario, uncertainty=Uncertainty(position_noise=1e-3, noise_seed=2))
    log = simulate(noisy, duration=0.2)
    true = log.signals["true_end_effector_position"]
    plant, arm = MakeControllerModel(log.resolved_scenario)
    X_TW = TaskFrameTransform(log.resolved_scenario).inverse()
    context = plant.CreateDefaultContext()
    for q, y in zip(log.q, true, strict=True):
        plant.SetPositions(context, q)
        p_WE = plant.CalcPointsPositions(
            context,
            arm.end_effector_frame,
            arm.end_effector_offset.reshape(3, 1),
            plant.world_frame(),
        )[:, 0]
        np.testing.assert_allclose(X_TW.multiply(p_WE), y, atol=1e-12)
    gap = np.linalg.norm(true - log.end_effector, axis=1)
    assert 1e-5 < gap.max() < 1e-2  # the measured point is off by the noise, not more
    np.testing.assert_array_equal(TrueDistances(log), log.polytope.distance_to_surface(true))


_SCRIPT = f"""
from polystab_drake.sweeps import LoadSweep, RunSweep

sweep = LoadSweep(data="scenario: {DIAGRAMS / "plane_point.yaml"}\\nduration: 0.05\\n")
{{call}}
"""


def test_an_unguarded_script_is_told_to_guard_the_call(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(
        _SCRIPT.format(call="print(len(RunSweep(sweep, workers=1, progress=False)), 'rows')")
    )
    run = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 1, run.stderr
    assert run.stderr.strip().splitlines()[-1] == f"RuntimeError: {UNGUARDED_SCRIPT}"
    assert "Nanny failed" not in run.stderr and "bootstrapping" not in run.stderr

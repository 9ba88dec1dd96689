"""Sweeps on Dask: loading and checking, a table independent of the number of workers, runs
that fail as rows, restarts that skip finished rows, the figure and the command line.

Every Dask cluster here is a LocalCluster started and shut down by `RunSweep` itself.
"""

import matplotlib
import numpy as np
import pandas as pd
import pytest
from conftest import DIAGRAMS

from polystab_drake import cli
from polystab_drake.scenarios import ScenarioError
from polystab_drake.sweeps import SWEEP_METRICS, LoadSweep, PlotSweep, RunSweep, SweepRuns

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


def test_one_and_two_workers_give_the_same_table(tmp_path):
    sweep = LoadSweep(data=SMALL)
    one = RunSweep(sweep, workers=1, progress=False)
    two = RunSweep(sweep, workers=2, output=tmp_path / "two.parquet", progress=False)
    assert (one["error"] == "").all(), one["error"].tolist()
    assert len(one) == 4
    pd.testing.assert_frame_equal(one.drop(columns="wall_time"), two.drop(columns="wall_time"))
    written = pd.read_parquet(tmp_path / "two.parquet")
    pd.testing.assert_frame_equal(written.drop(columns="wall_time"), two.drop(columns="wall_time"))
    for column in ("run", "transversal.kp", "sample", "mass[0]", "com[3].z", *SWEEP_METRICS):
        assert column in one.columns
    assert np.isfinite(one["final_distance"]).all()


def test_diverging_runs_are_rows_with_their_error_and_restarts_skip_done_rows(tmp_path):
    sweep = LoadSweep(data=DIVERGING)
    output = tmp_path / "diverging.parquet"
    table = RunSweep(sweep, workers=1, output=output, progress=False)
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
    completed = RunSweep(sweep, workers=1, output=output, progress=False)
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
        cli.main(["sweep", str(good), "--workers", "0"])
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

"""`polystab report`: the page, its claims table and its links, on a small subset of runs."""

import re

import pytest
from chromium import CHROMIUM, MISSING, Screenshot

from polystab_drake import claims
from polystab_drake.cli import main as polystab_main
from polystab_drake.report import ShippedScenarios

SUBSET = ["plane_point", "plane_tracking"]


def test_every_shipped_scenario_belongs_to_an_experiment():
    covered = {name for experiment in claims.EXPERIMENTS for name in experiment.scenarios}
    shipped = {run.name for run in ShippedScenarios()}
    assert shipped - covered == set()
    assert covered - shipped == set()


def test_quick_durations_name_shipped_scenarios():
    assert set(claims.QUICK_DURATIONS) <= {run.name for run in ShippedScenarios()}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    status = polystab_main(["report", "--quick", "--out", str(out), "--only", ",".join(SUBSET)])
    assert status == 0
    return out


def test_report_page_claims_and_links(report):
    page = (report / "index.html").read_text()
    # One row per claim: the subset's measured and judged, the others "not run".
    rows = re.findall(r"<tr><td>([a-z0-9_]+)</td>.*?<td class=\"([a-z-]+)\">", page, re.S)
    verdicts = {}
    for name, verdict in rows:
        verdicts.setdefault(name, []).append(verdict)
    # What the claims predict for these runs (their criteria, docs/design.md): plane_point's
    # approach, closed form and target, and plane_tracking's decay, all reproduced.
    assert verdicts.pop("plane_point") == ["reproduced"] * 3
    assert verdicts.pop("plane_tracking") == ["reproduced"]
    # Every other experiment: one "not run" row.
    others = {experiment.key for experiment in claims.EXPERIMENTS} - set(SUBSET)
    assert verdicts == {key: ["not-run"] for key in others}
    for name in SUBSET:
        assert (report / "recordings" / f"{name}.html").stat().st_size > 100_000
        assert (report / "figures" / f"{name}.png").stat().st_size > 10_000
        assert f'href="recordings/{name}.html"' in page
        assert f'src="figures/{name}.png"' in page
    # Nothing from the network.
    assert not re.search(r"(src|href)=\"(https?:)?//", page)


@pytest.mark.skipif(CHROMIUM is None, reason=MISSING)
def test_report_renders_offline(report, tmp_path):
    shot = Screenshot(report / "index.html", tmp_path / "report.png", size=(1200, 1600))
    assert shot.std() > 0.05, "the report rendered blank"


def test_report_in_this_process_judges_as_the_workers_do(report, tmp_path, capsys):
    # The fixture ran the subset in worker processes (the default, one per core); here the
    # same subset in this process: the same claims, measured to the same digits.
    out = tmp_path / "one"
    only = ",".join(SUBSET)
    assert (
        polystab_main(["report", "--quick", "--out", str(out), "--only", only, "--workers", "1"])
        == 0
    )
    page, again = (report / "index.html").read_text(), (out / "index.html").read_text()
    rows = re.compile(r"<tr><td>(plane_[a-z]+)</td>(.*?)</tr>", re.S)

    def Claims(text):  # the claim rows (a verdict cell), not the speed rows (wall times)
        return [row for row in rows.findall(text) if '<td class="' in row[1]]

    assert Claims(again) == Claims(page)
    assert sum('class="reproduced"' in row for _, row in Claims(page)) == 4  # 3 + 1


def test_report_workers_must_be_positive(tmp_path, capsys):
    assert polystab_main(["report", "--out", str(tmp_path), "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["polystab: error: --workers: must be an integer >= 1, got 0"]

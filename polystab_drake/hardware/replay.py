"""``polystab replay LOG --html out.html``: an LCM log of ``polystab hardware`` drawn in
Meshcat. The log's first event is the resolved scenario that ran; the arm is drawn at every
control period's status (the measured joint positions), with the part, as a self-contained
recording."""

from __future__ import annotations

from pathlib import Path

from polystab_drake.hardware.controller import SCENARIO_CHANNEL
from polystab_drake.hardware.lcm_log import ReadLcmLog


def ReplayLcmLog(log_path: str | Path, html_path: str | Path) -> int:
    """Writes the recording of `log_path` to `html_path`; returns the number of statuses
    drawn.

    Raises:
        ValueError: not an LCM log of polystab hardware (no scenario first), or no status.
    """
    from polystab_drake import scenarios as schema
    from polystab_drake.factory.drivers import DriverMessages
    from polystab_drake.replay import RecordPositions

    events = ReadLcmLog(log_path)
    if not events or events[0].channel != SCENARIO_CHANNEL:
        raise ValueError(f"{log_path}: not a log of polystab hardware (no scenario first)")
    scenario = schema.LoadScenario(data=events[0].data.decode())
    driver = scenario.driver
    messages = DriverMessages(driver)
    statuses = [
        messages.ReadStatus(messages.status_type.decode(event.data))
        for event in events[1:]
        if event.channel == driver.status_channel
    ]
    if not statuses:
        raise ValueError(f"{log_path}: no status on {driver.status_channel}")
    t0, period, last = statuses[0].utime, scenario.control_period, -float("inf")
    times, positions = [], []
    for status in statuses:
        t = (status.utime - t0) * 1e-6
        if t < last + period - 1e-9:
            continue
        last = t
        times.append(t)
        positions.append(status.positions)
    return RecordPositions(scenario, times, positions, html_path)

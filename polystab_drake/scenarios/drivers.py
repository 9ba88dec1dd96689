"""Who moves the arm: the simulated plant in the same diagram (``!Simulated``, the default),
or a real arm's LCM driver (``!PandaLcm``: drake-franka-driver in torque mode; ``!IiwaLcm``:
drake-iiwa-driver), as `manipulation/station.py`'s driver configs say how a station talks to
its arm. The controller part of the diagram is the same for all three; with an LCM driver it
reads the measured state from the driver's status messages and writes torque commands
(docs/hardware.md)."""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
from typing import Union

LOCAL_LCM_URL = "udpm://239.255.76.68:7667?ttl=0"
"""The default LCM URL: LCM's own multicast group with ttl=0, so no packet leaves the host."""


@dc.dataclass
class Simulated:
    """The arm is the MultibodyPlant in the same diagram (every run but a hardware one)."""


@dc.dataclass
class _LcmDriver:
    """The fields both LCM drivers share (the watchdog and the command's safety limits)."""

    lcm_url: str = LOCAL_LCM_URL
    """The LCM URL (``udpm://...?ttl=0`` on one machine, ``memq://`` within one process);
    ``polystab hardware --lcm URL`` overrides it."""
    status_period: float = 0.001
    """The driver's status period (s, > 0): 1 kHz for both arms."""
    watchdog_periods: float = 3.0
    """The controller stops (its safe command, then a non-zero exit) when the newest status
    is older than this many control periods (dimensionless, > 0)."""
    startup_timeout: float = 5.0
    """How long the controller waits for the first status before giving up (s, > 0)."""
    start_tolerance: float = 0.05
    """The largest joint error (rad, > 0) between the first status and the scenario's
    initial positions: farther, the controller refuses to start (move the arm there first)."""
    torque_rate_limit: float = 1000.0
    """The largest change of a joint's commanded torque (N m/s, > 0; inf: none): the
    Panda's own limit is 1000 N m/s."""
    gravity_compensation: bool = True
    """The driver adds the arm's gravity torque itself (both arms do in torque mode), so the
    command is the controller's torque minus the model's gravity torque at the measured
    state."""
    hold_kp: float = 900.0
    """The simulated driver's hold when commands stop, a computed-torque joint PD: its
    stiffness (1/s^2, > 0)."""
    hold_kd: float = 60.0
    """The simulated driver's hold: its damping (1/s, > 0); the defaults, 30 rad/s critically
    damped, stop a tool moving at 5 cm/s within 0.6 mm."""


@dc.dataclass
class PandaLcm(_LcmDriver):
    """A Franka Panda through drake-franka-driver in torque mode (`lcmt_panda_status` in,
    `lcmt_panda_command` out)."""

    status_channel: str = "PANDA_STATUS"
    """The driver's status channel."""
    command_channel: str = "PANDA_COMMAND"
    """The driver's command channel."""


@dc.dataclass
class IiwaLcm(_LcmDriver):
    """A KUKA iiwa through drake-iiwa-driver in torque mode (`lcmt_iiwa_status` in,
    `lcmt_iiwa_command` out: the measured positions as the position command, and the
    torque)."""

    status_channel: str = "IIWA_STATUS"
    """The driver's status channel."""
    command_channel: str = "IIWA_COMMAND"
    """The driver's command channel."""


DriverConfig = Union[Simulated, PandaLcm, IiwaLcm]  # noqa: UP007
"""``!Simulated {}``, ``!PandaLcm {...}`` or ``!IiwaLcm {...}``."""

LcmDriverConfig = (PandaLcm, IiwaLcm)
"""The driver configs that talk LCM (for isinstance)."""

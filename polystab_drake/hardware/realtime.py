"""Real-time scheduling for the hardware loop (``--realtime-priority``, ``--cpu``): a cell's
controller PC runs its control process under SCHED_FIFO on a core of its own, so nothing
else on the machine delays a command (docs/hardware.md, "Measured")."""

from __future__ import annotations

import os

PRIORITY_RANGE = (1, 99)
"""SCHED_FIFO priorities Linux accepts."""


def SetRealtime(priority: int | None = None, cpu: int | None = None) -> str:
    """Puts this process under SCHED_FIFO at `priority` and/or pins it to core `cpu`; returns
    what was set, in words ("" when neither is asked for).

    Raises:
        ValueError: a priority outside 1-99, a core this machine does not have, or a
            scheduler change the process is not permitted (one line saying what to do).
    """
    done = []
    if cpu is not None:
        available = list(range(os.cpu_count() or 1))  # not this process's set: inherited
        if cpu not in available:
            raise ValueError(f"--cpu {cpu}: this machine's cores are {available}")
        os.sched_setaffinity(0, {cpu})
        done.append(f"core {cpu}")
    if priority is not None:
        low, high = PRIORITY_RANGE
        if not low <= priority <= high:
            raise ValueError(f"--realtime-priority {priority}: must be in {low}-{high}")
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        except PermissionError:
            raise ValueError(
                f"--realtime-priority {priority}: not permitted (run as root, or give the "
                "Python binary CAP_SYS_NICE, or raise rtprio in /etc/security/limits.conf)"
            ) from None
        done.append(f"SCHED_FIFO priority {priority}")
    return ", ".join(done)

"""LCM log files in LCM's own event-log format (what ``lcm-logger`` writes and
``lcm-logplayer`` reads), written and read without the ``lcm`` package: each event is the
sync word 0xEDA1DA01, the event number, the wall time (us), the channel's and the data's
lengths (all big-endian), the channel name and the message bytes."""

from __future__ import annotations

import dataclasses as dc
import struct
import time
from pathlib import Path

SYNC_WORD = 0xEDA1DA01
_HEADER = struct.Struct(">IqqII")


@dc.dataclass
class LogEvent:
    """One message: its number in the log, the wall time it was seen or sent (us), the
    channel and the encoded message."""

    number: int
    utime: int
    channel: str
    data: bytes


class LcmLogWriter:
    """Appends every message to `path` as it is seen (flushed per event, so a killed process
    leaves a readable log)."""

    def __init__(self, path: str | Path):
        self._file = open(path, "wb")  # noqa: SIM115 (closed by Close)
        self._count = 0

    def Write(self, channel: str, data: bytes, utime: int | None = None) -> None:
        if utime is None:
            utime = int(time.time() * 1e6)
        name = channel.encode()
        self._file.write(_HEADER.pack(SYNC_WORD, self._count, utime, len(name), len(data)))
        self._file.write(name)
        self._file.write(data)
        self._file.flush()
        self._count += 1

    def Close(self) -> None:
        self._file.close()


def ReadLcmLog(path: str | Path) -> list[LogEvent]:
    """Every event of an LCM log file; a truncated last event (a killed writer) is dropped.

    Raises:
        ValueError: `path` is not an LCM log (no sync word where an event starts)."""
    data = Path(path).read_bytes()
    events, offset = [], 0
    while offset + _HEADER.size <= len(data):
        sync, number, utime, channel_size, data_size = _HEADER.unpack_from(data, offset)
        if sync != SYNC_WORD:
            raise ValueError(f"{path}: not an LCM log (no sync word at byte {offset})")
        start = offset + _HEADER.size
        end = start + channel_size + data_size
        if end > len(data):
            break
        channel = data[start : start + channel_size].decode()
        events.append(LogEvent(number, utime, channel, data[start + channel_size : end]))
        offset = end
    return events

"""Reading LCM log files (the lcm-logger format) without trusting them.

Every reader of the project (check-log, report, replay, golden, run-report, the runner) reads logs
through :func:`scan`, never through ``lcm.EventLog``: the stock reader skips garbage silently, ends
quietly at a cut last event and raises ``UnicodeDecodeError`` on a channel name that is not UTF-8.
Here each of those is a named *defect* of the scan, and the events before and after it are kept.

File format (lcm/eventlog.c), big-endian: per event the sync word 0xEDA1DA01, int64 event number,
int64 timestamp [us], int32 channel length, int32 data length, the channel name, the data.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

from ..config.errors import DamperctlError

SYNC = b"\xed\xa1\xda\x01"
HEADER = struct.Struct(">4sqqii")
MAX_CHANNEL = 1000            # lcm/eventlog.c rejects longer channel names (and empty ones)
MAX_FILE = 2 * 1024 ** 3      # [bytes] a larger file is not a run of this project

# what lcm-gen's Python decode raises on bytes that are not the type (short buffers, wrong
# fingerprint, absurd array lengths)
DECODE_ERRORS = (ValueError, struct.error, UnicodeDecodeError, OverflowError, MemoryError, IndexError,
                 TypeError)


class LogError(DamperctlError):
    """A file that cannot be read as an LCM log at all."""


@dataclass
class Event:
    eventnum: int
    timestamp: int
    channel: str
    data: bytes
    offset: int


@dataclass
class Scan:
    path: Path
    size: int
    events: list = field(default_factory=list)
    defects: list = field(default_factory=list)   # named problems of the file itself
    cut: bool = False                               # the last event is incomplete
    trailing: int = 0                               # bytes of garbage after the last event

    @property
    def ok(self):
        return not self.defects


def scan(path) -> Scan:
    """All events of the log at path and the defects of the file. Raises LogError (a named error)
    when the file cannot be read or holds no event header at all."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE:
            raise LogError(f"{path}: {size} bytes: too large for a log of this project (> {MAX_FILE})")
        buf = path.read_bytes()
    except IsADirectoryError:
        raise LogError(f"{path}: is a directory, not an LCM log") from None
    except OSError as e:
        raise LogError(f"{path}: cannot read: {e.strerror or e}") from None
    s = Scan(path, len(buf))
    if not buf:
        s.defects.append("empty file: no events")
        return s
    n, pos = len(buf), 0
    while pos < n:
        if buf[pos:pos + 4] != SYNC:
            nxt = buf.find(SYNC, pos + 1)
            if nxt < 0:
                s.trailing = n - pos
                s.defects.append(f"{n - pos} bytes of garbage at offset {pos} after the last event"
                                 if s.events else f"no LCM event at offset {pos}")
                break
            s.defects.append(f"{nxt - pos} bytes of garbage at offset {pos} (skipped to the next event)")
            pos = nxt
            continue
        if n - pos < HEADER.size:
            s.cut = True
            s.defects.append(f"last event cut: header at offset {pos} has {n - pos} of {HEADER.size} bytes")
            break
        _, eventnum, ts, clen, dlen = HEADER.unpack_from(buf, pos)
        if not 0 < clen < MAX_CHANNEL or dlen < 0:
            s.defects.append(f"event header at offset {pos}: invalid lengths (channel {clen}, data {dlen} bytes)")
            nxt = buf.find(SYNC, pos + 1)
            if nxt < 0:
                s.trailing = n - pos
                break
            pos = nxt
            continue
        start = pos + HEADER.size
        end = start + clen + dlen
        if end > n and buf.find(SYNC, pos + 1) >= 0:
            s.defects.append(f"event {eventnum} at offset {pos}: its lengths (channel {clen}, data {dlen} bytes) "
                             "run past the end of the file, but events follow: corrupt header")
            pos = buf.find(SYNC, pos + 1)
            continue
        if end > n:
            s.cut = True
            s.defects.append(f"last event cut: event {eventnum} at offset {pos} needs {end - pos} bytes, "
                             f"the file has {n - pos}")
            break
        raw = buf[start:start + clen]
        try:
            channel = raw.decode("utf-8")
        except UnicodeDecodeError:
            channel = raw.decode("utf-8", "backslashreplace")
            s.defects.append(f"event {eventnum} at offset {pos}: channel name is not UTF-8 ({channel!r})")
        if not channel.isprintable():
            s.defects.append(f"event {eventnum} at offset {pos}: channel name has unprintable characters "
                             f"({channel!r})")
            channel = channel.encode("unicode_escape").decode("ascii")
        s.events.append(Event(eventnum, ts, channel, buf[start + clen:end], pos))
        pos = end
    if not s.events and buf:
        raise LogError(f"{path}: not an LCM log ({n} bytes, no event found: "
                       f"{'; '.join(s.defects[:2]) or 'no sync word'})")
    return s


def decode(t, data):
    """lcm-gen type t decoded from data, None when the bytes are not a t."""
    try:
        return t.decode(data)
    except DECODE_ERRORS:
        return None

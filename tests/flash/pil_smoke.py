#!/usr/bin/env python3
"""ctest fw_target_pil_smoke: the PIL image (Cortex-M4F code on QEMU mps2-an386) driven directly over
each of its frame links (Ethernet packets, SLIP over UART), no LCM: start-up heartbeat, FW_CONFIG,
one command per sample with the right SampleCounter, and the end-to-end checks on the target (a
corrupted checksum and a stale counter rejected and counted in FW_CAN_DIAG / RxMalformed); then,
in another run over Ethernet, the real-time mode (SysTick-driven fixed-rate step): commands at
the ticks, and the stale trip to FAILSAFE when the samples stop.
usage: pil_smoke.py IMAGE"""

import math
import select
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "can"))
from damperctl_can.codec import ID_ACT0, ID_STATUS, CommandAssembler, Codec, StatusAssembler, name_id  # noqa: E402
from damperctl_can.transport import QemuEth, QemuUart  # noqa: E402

LINKS = {"eth": QemuEth, "uart": QemuUart}


class Link:
    """The image's frame link with the frames it sent so far, decoded into commands and statuses."""

    def __init__(self, image, link):
        self.q = LINKS[link](image)
        self.c = Codec()
        self.cmds, self.stats = CommandAssembler(), StatusAssembler()
        self.got_cmds, self.got_status = [], []

    def poll(self, wait=0.0005):
        select.select([self.q.fileno()], [], [], wait)  # no busy loop: QEMU needs the CPU
        for fid, data in self.q.recv_all():
            name, sig = self.c.decode(fid, data)
            if ID_ACT0 <= fid < ID_ACT0 + 4:
                cmd = self.cmds.add(fid - ID_ACT0, sig)
                if cmd:
                    self.got_cmds.append(cmd)
            elif fid in ID_STATUS:
                st = self.stats.add(name, sig)
                if st:
                    self.got_status.append(st)

    def pump(self, until, timeout=10.0):
        t0 = time.monotonic()
        while not until():
            if time.monotonic() - t0 > timeout:
                raise SystemExit(f"FAIL: timeout; last status {self.got_status[-1:] or None}")
            self.poll()


def lockstep(image, name):
    link = Link(image, name)
    q, c, pump, got_cmds, got_status = link.q, link.c, link.pump, link.got_cmds, link.got_status

    try:
        pump(lambda: got_status)
        assert got_status[0]["State"] == 0 and got_status[0]["ControllerId"] == 0, got_status[0]
        q.send(*c.config_frame("quarter_hinf", "lockstep", 0))
        pump(lambda: got_status[-1]["ControllerId"] == name_id("quarter_hinf"))
        n = 300
        for k in range(n):
            y = [0.5 * math.sin(0.05 * k), 0.002 * math.cos(0.03 * k)]
            q.send_many(c.sample_frames(k & 15, y))
            pump(lambda: len(got_cmds) == k + 1)
            cmd = got_cmds[-1]
            assert cmd["sample_counter"] == k & 15 and cmd["mode"] == 0 and cmd["n_u"] == 1, cmd
            assert math.isfinite(cmd["force"][0])
        # end-to-end rejects on the target: corrupted checksum, then a stale (repeated) frame
        fid, data = c.sample_frames(n & 15, [0.1, 0.0])[0]
        bad = bytearray(data)
        bad[5] ^= 0x04
        q.send(fid, bytes(bad))
        q.send(fid, data)
        q.send(fid, data)
        q.send(*c.status_request_frame())
        pump(lambda: got_status[-1]["RxCounterErrors"] >= 1)
        st = got_status[-1]
        assert st["RxChecksumErrors"] == 1 and st["RxCounterErrors"] == 1 and st["RxMalformed"] == 2, st
        assert st["State"] == 1 and st["Steps"] == n, st
        print(f"PASS: {n} samples answered by the Cortex-M4F image; checksum and stale-counter rejects counted: {st}")
    finally:
        q.close()


def realtime(image, name):
    """Samples every ~3 ms of wall time (QEMU's virtual clock follows it while the CPU sleeps):
    each is answered at a SysTick tick; 5 periods without one trip FAULT_STALE (a FAILSAFE command)."""
    link = Link(image, name)
    q, c, poll, got_cmds, got_status = link.q, link.c, link.poll, link.got_cmds, link.got_status

    try:
        t0 = time.monotonic()
        while not got_status:
            poll()
            assert time.monotonic() - t0 < 10, "no start-up status"
        q.send(*c.config_frame("quarter_hinf", "realtime", 0))
        while not (got_status and got_status[-1]["Mode"] == 1):
            poll()
            assert time.monotonic() - t0 < 10, "realtime configuration not taken"
        n = 100
        for k in range(n):
            q.send_many(c.sample_frames(k & 15, [0.2, 0.001]))
            t1 = time.monotonic()
            while time.monotonic() - t1 < 0.003:
                poll()
        t1 = time.monotonic()
        while not any(x["mode"] == 2 for x in got_cmds) and time.monotonic() - t1 < 2.0:
            poll()
        ctrl = [x for x in got_cmds if x["mode"] == 0]
        # the newest sample of a period is stepped; one that another supersedes is not (under host
        # load several samples can land in one 1 ms tick), so only a share is answered for sure
        assert len(ctrl) >= 0.2 * n, f"{len(ctrl)} control commands for {n} samples"
        assert all(x["n_u"] == 1 for x in ctrl)
        assert got_cmds[-1]["mode"] == 2, "no FAILSAFE command after the samples stopped"
        print(f"PASS: real time: {len(ctrl)} control commands for {n} samples, then FAILSAFE (stale)")
    finally:
        q.close()


def main(image):
    for name in LINKS:
        print(f"-- link {name}")
        lockstep(image, name)
    # real time on the packet link only: over the UART a sample is ~36 byte events of the
    # emulator, which on a loaded host (load 20) spread past the 5-period stale limit, so the
    # firmware rightly trips FAILSAFE and the check would measure the host, not the image
    print("-- link eth, real time")
    realtime(image, "eth")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

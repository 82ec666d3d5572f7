"""CAN <-> LCM bridge: the firmware on a CAN bus (or a UDP tunnel of its frames, or the PIL image's
UART under QEMU) looks to the simulator exactly like the SIL firmware on LCM.

  SENSORS (sensor_sample_t)   -> SENSOR_Y0..Y{n_y-1}, Counter = seq mod 16
  ACT_CMD_0..                 -> COMMANDS (actuator_command_t), sample_seq from SampleCounter
  FW_STATUS..FW_CAN_DIAG      -> CONTROLLER_STATUS (controller_status_t)

Keyed run (--auth-key-file, docs/INTERFACES.md "Authenticated run"): the bridge is the firmware's
LCM end, so it holds the run's key: SENSORS whose tag does not verify are dropped and counted
(rx_forged of the statuses it publishes), COMMANDS and CONTROLLER_STATUS are tagged. On a UDP
tunnel or a CAN bus the frames are tagged too ("CAN frame tags"): every sample gets its
SENSOR_TAG (the firmware drops and counts one that does not verify: RxForged), every command
comes with its ACT_TAG and is published only when that verifies (else dropped and counted,
forged_commands); the statuses' rx_forged is the sum of the three. --spawn passes the key file
on to the firmware; --qemu gives it to the PIL image on its semihosting command line.

Start-up: FW_CONFIG (controller, mode, status period) is sent until a status shows it taken; only
then does the bridge publish CONTROLLER_STATUS, so the simulator (which waits for a status) starts
against a configured firmware. SIGTERM/SIGINT: STATUS_REQUEST, the answer is published, exit 0.

usage: python -m damperctl_can.bridge --lcm-url URL --controller NAME [--mode lockstep|realtime]
         [--status-every N] [--auth-key-file F] (--udp LOCAL:REMOTE | --python-can IFACE:CHANNEL | --qemu IMAGE)
exit: 0 ok, 2 bad command line, 3 firmware not configured in time / transport gone, 4 LCM unavailable
"""

from __future__ import annotations

import argparse
import json
import os
import select
import signal
import sys
import time

from .codec import (
    DOMAIN_COMMAND,
    ID_ACT0,
    ID_ACT_TAG,
    ID_STATUS,
    MODES,
    N_ACT,
    CommandAssembler,
    Codec,
    Rejected,
    StatusAssembler,
    frames_tag,
    name_id,
)


def _msgs():
    from damperctl.sil import lcmio  # lcm-gen Python bindings (build/lcmgen/py)

    return lcmio.msgs()


class Bridge:
    def __init__(
        self, lc, transport, controller, mode="lockstep", status_every=1000, log=sys.stderr, auth=None, can_tags=None
    ):
        """can_tags: tag the CAN frames (default: in a keyed run)."""
        from damperctl.sil.auth import Auth

        self.lc, self.t = lc, transport
        self.auth = auth if auth is not None else Auth(None)
        self.can_tags = self.auth.keyed if can_tags is None else bool(can_tags and self.auth.keyed)
        self.m = _msgs()
        self.codec = Codec()
        self.controller, self.mode, self.status_every = controller, mode, status_every
        self.want_id = name_id(controller)
        self.names = {0: "passive", self.want_id: controller}
        self.cmds, self.stats_asm = CommandAssembler(keyed=self.can_tags), StatusAssembler()
        self.samples = {}  # counter -> (seq, utime) of the last 16 samples sent
        self.cmd_seq = self.status_seq = 0
        self.steps_hi, self.steps_last = 0, 0
        self.last_answered = -1
        self.last_command = None  # (key, encoded message) of the last command published
        self.configured = False
        self.last_status = None
        self.counts = {
            "samples": 0,
            "commands": 0,
            "commands_repeated": 0,
            "statuses": 0,
            "rejected": 0,
            "unmatched": 0,
            "forged": 0,
            "forged_commands": 0,
        }
        self.log = log
        self.send_many = getattr(transport, "send_many", None)
        lc.subscribe("SENSORS", self.on_sensors)

    # ---- LCM -> CAN
    def on_sensors(self, channel, data):
        try:
            s = self.m.sensor_sample_t.decode(data)
        except ValueError:
            self.counts["rejected"] += 1
            return
        if not self.auth.verify(data):
            self.counts["forged"] += 1  # nothing of it is used
            return
        if not 1 <= s.n_y <= 8:
            self.counts["rejected"] += 1
            return
        c = s.seq & 0xF
        self.samples[c] = (s.seq, s.utime)
        try:
            if self.can_tags:
                frames = self.codec.tagged_sample_frames(s.seq, s.y[: s.n_y], self.auth)
            else:
                frames = self.codec.sample_frames(c, s.y[: s.n_y])
        except (ValueError, OverflowError) as e:  # nothing the DBC can carry: not forwarded
            print(f"bridge: sample {s.seq} not encodable: {e}", file=self.log)
            self.counts["rejected"] += 1
            return
        if self.send_many:
            self.send_many(frames)
        else:
            for f in frames:
                self.t.send(*f)
        self.counts["samples"] += 1

    # ---- CAN -> LCM
    def on_frame(self, frame_id, data):
        try:
            d = self.codec.decode(frame_id, data)
        except Rejected:
            self.counts["rejected"] += 1
            return
        if d is None:
            return
        name, sig = d
        if ID_ACT0 <= frame_id < ID_ACT0 + N_ACT:
            cmd = self.cmds.add_raw(frame_id - ID_ACT0, sig, frame_id, data)
            if cmd is not None:
                self.publish_command(cmd)
        elif frame_id == ID_ACT_TAG and self.can_tags:
            held = self.cmds.add_tag(sig)
            if held is None:
                self.counts["rejected"] += 1
                return
            cmd, frames, tag = held
            ref = self.samples.get(cmd["sample_counter"])
            if ref is None:
                self.counts["unmatched"] += 1
                return
            if frames_tag(self.auth, DOMAIN_COMMAND, ref[0], frames) != tag:
                self.counts["forged_commands"] += 1  # not published
                return
            self.publish_command(cmd)
        elif frame_id in ID_STATUS:
            st = self.stats_asm.add(name, sig)
            if st is not None:
                self.on_status(st)

    def publish_command(self, cmd):
        ref = self.samples.get(cmd["sample_counter"])
        if ref is None:
            self.counts["unmatched"] += 1
            return
        seq, utime = ref
        key = (seq, cmd["mode"], cmd["n_u"], tuple(cmd["force"]), tuple(cmd["voltage"]))
        if self.last_command is not None and self.last_command[0] == key:
            # the firmware's answer to a repeated sample (lockstep re-send): the same command
            # again, so the same message (same seq), as the SIL firmware does on LCM
            self.lc.publish("COMMANDS", self.last_command[1])
            self.counts["commands_repeated"] += 1
            return
        msg = self.m.actuator_command_t()
        msg.utime, msg.seq, msg.sample_seq = utime, self.cmd_seq, seq
        msg.mode, msg.n_u = cmd["mode"], cmd["n_u"]
        msg.force = (cmd["force"] + [0.0] * 4)[:4]
        msg.voltage = (cmd["voltage"] + [0.0] * 4)[:4]
        self.cmd_seq += 1
        self.last_answered = seq
        data = self.auth.encode(msg)
        self.last_command = (key, data)
        self.lc.publish("COMMANDS", data)
        self.counts["commands"] += 1

    def on_status(self, st):
        self.counts["statuses"] += 1
        self.last_status = st
        if not self.configured:
            if st["ControllerId"] == self.want_id and st["Mode"] == MODES[self.mode]:
                self.configured = True
                print(f"bridge: firmware configured: {self.controller}, {self.mode}", file=self.log, flush=True)
            else:
                return
        self.publish_status(st)

    def publish_status(self, st):
        steps = st["Steps"]
        if steps < self.steps_last:
            self.steps_hi += 1 << 32  # 32-bit counter on the bus
        self.steps_last = steps
        msg = self.m.controller_status_t()
        msg.utime = int(time.time() * 1e6)
        msg.seq = self.status_seq
        self.status_seq += 1
        msg.state = st["State"]
        msg.fault_reason = st["FaultReason"]
        msg.controller = self.names.get(st["ControllerId"], f"0x{st['ControllerId']:08x}")
        msg.steps = self.steps_hi + steps
        msg.last_sample_seq = self.last_answered
        msg.rx_malformed = st["RxMalformed"]
        msg.rx_oversized = 0
        msg.rx_duplicate = st["RxDuplicate"]
        msg.rx_out_of_order = st["RxOutOfOrder"]
        msg.faults = st["Faults"]
        msg.deadline_overruns = st["DeadlineOverruns"]
        msg.step_time_max_ns = min(st["StepTimeMaxUs"] * 1000, 2**31 - 1)
        # forged input on the firmware's way in or out: SENSORS on LCM (here), samples on CAN (the
        # firmware's RxForged), commands on CAN (here)
        msg.rx_forged = min(self.counts["forged"] + st.get("RxForged", 0) + self.counts["forged_commands"], 2**31 - 1)
        self.lc.publish("CONTROLLER_STATUS", self.auth.encode(msg))

    def send_config(self):
        self.t.send(*self.codec.config_frame(self.controller, self.mode, self.status_every))

    def pump(self, timeout):
        """Waits up to timeout for LCM or CAN input and handles all of it."""
        fds = [self.lc.fileno()]
        tfd = self.t.fileno()
        if tfd is not None:
            fds.append(tfd)
        else:
            timeout = min(timeout, 0.0005)
        try:
            ready, _, _ = select.select(fds, [], [], timeout)
        except InterruptedError:
            return
        lfd = self.lc.fileno()
        can_ready = tfd is None or tfd in ready
        while lfd in ready:
            self.lc.handle()  # one datagram (our own publications loop back too)
            ready, _, _ = select.select([lfd], [], [], 0)
        if can_ready:
            for f in self.t.recv_all():
                self.on_frame(*f)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="damperctl-can-bridge", description=__doc__.split("\n\n")[0])
    p.add_argument("--lcm-url", required=True)
    p.add_argument("--controller", required=True, help="design name or passive (sent in FW_CONFIG)")
    p.add_argument("--mode", choices=list(MODES), default="lockstep")
    p.add_argument("--status-every", type=int, default=1000)
    p.add_argument("--ready-timeout", type=float, default=30.0, help="[s] for the firmware to take its configuration")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--udp", metavar="LOCAL:REMOTE", help="UDP tunnel on 127.0.0.1")
    g.add_argument("--python-can", metavar="IFACE:CHANNEL", help="python-can bus, e.g. socketcan:can0")
    g.add_argument("--qemu", metavar="IMAGE", help="PIL: run IMAGE under qemu-system-arm, UART0 on stdio")
    p.add_argument("--semihost-log", help="QEMU semihosting console output file (--qemu)")
    p.add_argument(
        "--qemu-link",
        choices=["eth", "uart"],
        default="eth",
        help="--qemu: the image's frame link: eth (one Ethernet packet per sample, default) or uart (SLIP bytes)",
    )
    p.add_argument(
        "--spawn",
        metavar="CMD",
        help="start this firmware command (e.g. damperctl-fw-can --udp R:L) "
        "and stop it at exit, after the final status; in a keyed run it gets --auth-key-file F too",
    )
    p.add_argument("--stats-json", help="write bridge and CAN counters here at exit")
    p.add_argument(
        "--auth-key-file",
        metavar="F",
        help="the run's secret (16-byte key, 8-byte run id; mode 0600): verify SENSORS, tag what is published",
    )
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    import lcm
    from damperctl.sil.auth import Auth, KeyFileError

    try:
        auth = Auth.from_key_file(a.auth_key_file) if a.auth_key_file else Auth(None)
    except KeyFileError as e:
        print(f"bridge: --auth-key-file {e}", file=sys.stderr)
        return 2
    import shlex
    from .transport import PythonCan, QemuEth, QemuUart, UdpTunnel, spawn_child, stop_child

    try:
        lc = lcm.LCM(a.lcm_url)
    except (RuntimeError, OSError) as e:
        print(f"bridge: LCM unavailable on {a.lcm_url}: {e}", file=sys.stderr)
        return 4
    if a.udp:
        lp, rp = (int(x) for x in a.udp.split(":"))
        t = UdpTunnel(lp, rp)
    elif a.python_can:
        iface, ch = a.python_can.split(":", 1)
        t = PythonCan(iface, ch)
    else:
        # a keyed run: the image reads the key file through semihosting (its command line)
        key_args = ["--auth-key-file", os.path.abspath(a.auth_key_file)] if a.auth_key_file else []
        try:
            link = QemuEth if a.qemu_link == "eth" else QemuUart
            t = link(a.qemu, a.semihost_log, args=key_args)
        except ValueError as e:
            print(f"bridge: --auth-key-file {a.auth_key_file}: {e}", file=sys.stderr)
            return 2
    spawn = shlex.split(a.spawn) if a.spawn else None
    if spawn and a.auth_key_file:
        spawn += ["--auth-key-file", a.auth_key_file]  # the firmware verifies and tags the CAN frames
    child = spawn_child(spawn) if spawn else None
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    b = Bridge(lc, t, a.controller, a.mode, a.status_every, auth=auth)
    rc = 0
    try:
        t0 = time.monotonic()
        next_cfg = t0
        while not b.configured and not stop:
            now = time.monotonic()
            if now >= next_cfg:
                b.send_config()
                next_cfg = now + 0.1
            if now - t0 > a.ready_timeout:
                st = b.last_status
                print(
                    f"bridge: firmware did not take configuration {a.controller}/{a.mode} in {a.ready_timeout} s "
                    f"(last status: {st})",
                    file=sys.stderr,
                )
                return 3
            b.pump(0.02)
        while not stop:
            b.pump(0.5)
        # final status: ask for one and publish it
        b.t.send(*b.codec.status_request_frame())
        n0, t1 = b.counts["statuses"], time.monotonic()
        while b.counts["statuses"] == n0 and time.monotonic() - t1 < 1.0:
            b.pump(0.05)
    except (EOFError, BrokenPipeError) as e:
        print(f"bridge: transport closed: {e}", file=sys.stderr)
        rc = 3
    finally:
        stats = {
            "bridge": b.counts,
            "codec_rx": vars(b.codec.rx),
            "incomplete_commands": b.cmds.incomplete,
            "last_status": b.last_status,
        }
        print("bridge: " + json.dumps(stats), file=sys.stderr, flush=True)
        fw_forged = (b.last_status or {}).get("RxForged", 0)
        if b.counts["forged"] or b.counts["forged_commands"] or fw_forged:
            print(
                f"bridge: forged input dropped: SENSORS (LCM) {b.counts['forged']}, SENSOR_TAG (CAN, firmware) "
                f"{fw_forged}, ACT_TAG (CAN, bridge) {b.counts['forged_commands']}",
                file=sys.stderr,
                flush=True,
            )
        if a.stats_json:
            with open(a.stats_json + ".part", "w") as f:
                json.dump(stats, f)
            os.replace(a.stats_json + ".part", a.stats_json)
        t.close()
        stop_child(child)
    return rc


if __name__ == "__main__":
    sys.exit(main())

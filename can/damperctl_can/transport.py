"""Frame transports of the bridge. Each moves (id, 8 data bytes) frames and has a fileno() for select.

- UdpTunnel: 16-byte struct can_frame datagrams on 127.0.0.1 (where the kernel has no CAN).
- PythonCan: a python-can bus (socketcan on a real interface; virtual for tests), filtered on the
  firmware's transmit IDs.
- QemuUart: the PIL image under qemu-system-arm; the an386's CMSDK UART0 is QEMU's stdio, carrying
  SLIP-framed 16-byte frames (firmware/hal/uart/slip.h).
- QemuEth: the PIL image under qemu-system-arm with its LAN9118 on a QEMU UDP socket netdev: every
  frame of a sample in one Ethernet packet (firmware/hal/eth/eth_can_port.h), two emulator events
  per sample instead of one per byte (the link `make pil` uses).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess

from .codec import WIRE_SIZE, from_wire, to_wire

SLIP_END, SLIP_ESC, SLIP_ESC_END, SLIP_ESC_ESC = 0xC0, 0xDB, 0xDC, 0xDD


def slip_encode(b: bytes) -> bytes:
    return bytes([SLIP_END]) + b.replace(b"\xdb", b"\xdb\xdd").replace(b"\xc0", b"\xdb\xdc") + bytes([SLIP_END])


class SlipDecoder:
    """The firmware's SLIP receiver (firmware/hal/uart/slip.c), byte for byte: a frame is delivered
    at its END only if it is exactly WIRE_SIZE bytes, with no invalid escape (ESC followed by
    anything but ESC_END / ESC_ESC) and no escape left open; anything else is dropped and counted
    once in ``bad`` (an empty frame, END END, is a separator). The buffer holds at most one frame
    (compared with the C decoder: tests/flash/test_slip_differential.py)."""

    def __init__(self):
        self.buf = bytearray()
        self.esc = False
        self.overflow = False  # too long or an invalid escape: drop at the END
        self.bad = 0

    def _put(self, c):
        if len(self.buf) < WIRE_SIZE:
            self.buf.append(c)
        else:
            self.overflow = True

    def feed(self, data: bytes):
        """Complete frames (bytes) found in data."""
        out = []
        for c in data:
            if c == SLIP_END:
                if len(self.buf) == WIRE_SIZE and not self.overflow and not self.esc:
                    out.append(bytes(self.buf))
                elif self.buf or self.overflow or self.esc:
                    self.bad += 1
                self.buf.clear()
                self.esc = False
                self.overflow = False
            elif self.esc:
                self.esc = False
                if c == SLIP_ESC_END:
                    self._put(SLIP_END)
                elif c == SLIP_ESC_ESC:
                    self._put(SLIP_ESC)
                else:
                    self.overflow = True
            elif c == SLIP_ESC:
                self.esc = True
            else:
                self._put(c)
        return out


def spawn_child(cmd, **kw):
    """A firmware process the bridge owns (QEMU, or damperctl-fw-can on the UDP tunnel)."""
    return subprocess.Popen(cmd, preexec_fn=_child_setup, **kw)


def stop_child(proc, timeout=5.0):
    if proc is not None and proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


class UdpTunnel:
    def __init__(self, local_port: int, remote_port: int):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", local_port))  # loopback only
        self.sock.connect(("127.0.0.1", remote_port))
        self.sock.setblocking(False)
        self.dropped = 0

    def fileno(self):
        return self.sock.fileno()

    def send(self, frame_id: int, data: bytes):
        self.sock.send(to_wire(frame_id, data))

    def recv_all(self):
        out = []
        while True:
            try:
                b = self.sock.recv(64)
            except (BlockingIOError, InterruptedError):
                return out
            except ConnectionRefusedError:  # the peer is not (yet) listening: ICMP port unreachable
                continue
            f = from_wire(b)
            if f is None:
                self.dropped += 1
            else:
                out.append(f)

    def close(self):
        self.sock.close()


class PythonCan:
    """A python-can bus; receives only the firmware's transmit IDs (0x100..0x104, 0x300..0x303)."""

    FILTERS = [
        {"can_id": 0x100, "can_mask": 0x7F8, "extended": False},  # ACT_CMD_0..3, ACT_TAG
        {"can_id": 0x300, "can_mask": 0x7FC, "extended": False},
    ]

    def __init__(self, interface: str, channel: str, **kw):
        import can

        self.can = can
        self.bus = can.Bus(interface=interface, channel=channel, can_filters=self.FILTERS, **kw)

    def fileno(self):
        try:
            return self.bus.fileno()
        except (NotImplementedError, AttributeError):
            return None  # polled by the bridge

    def send(self, frame_id: int, data: bytes):
        self.bus.send(self.can.Message(arbitration_id=frame_id, is_extended_id=False, data=data))

    def recv_all(self):
        out = []
        while True:
            m = self.bus.recv(timeout=0)
            if m is None:
                return out
            if not (m.is_extended_id or m.is_remote_frame or m.is_error_frame):
                out.append((m.arbitration_id, bytes(m.data)))

    def close(self):
        self.bus.shutdown()


def qemu_command(image, semihost_log=None, extra=(), args=(), nic=None):
    """qemu-system-arm for the PIL image: mps2-an386 (Cortex-M4F), deterministic virtual clock,
    UART0 on stdio, semihosting console to a file (or discarded); args: the image's semihosting
    command line (SYS_GET_CMDLINE), e.g. --auth-key-file PATH; nic: the board's Ethernet (a -nic
    value; default none)."""
    for a in args:
        if "," in a or " " in a or not a:
            raise ValueError(f"semihosting argument {a!r}: no commas, spaces or empty arguments")
    qemu = shutil.which("qemu-system-arm")
    if qemu is None:
        raise FileNotFoundError("qemu-system-arm not found (Debian: qemu-system-arm; scripts/setup-deps.sh)")
    sh = f"file,id=sh0,path={semihost_log}" if semihost_log else "null,id=sh0"
    return [
        qemu,
        "-M",
        "mps2-an386",
        "-cpu",
        "cortex-m4",
        "-icount",
        "shift=0",
        "-nodefaults",
        "-display",
        "none",
        "-monitor",
        "none",
        "-nic",
        nic or "none",
        "-serial",
        "stdio",
        "-chardev",
        sh,
        "-semihosting-config",
        "enable=on,target=native,chardev=sh0" + "".join(f",arg={a}" for a in ("damperctl", *args)),
        "-kernel",
        str(image),
        *extra,
    ]


def _child_setup():
    """In the QEMU child: its own process group (a SIGTERM to the bridge's group, as the runner
    sends, reaches only the bridge, which then asks the firmware for its final status and stops
    QEMU itself), and SIGTERM when the bridge dies (no orphaned emulator)."""
    import ctypes

    os.setpgid(0, 0)
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class QemuUart:
    def __init__(self, image, semihost_log=None, extra=(), args=()):
        self.cmd = qemu_command(image, semihost_log, extra, args)
        self.proc = spawn_child(
            self.cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0
        )
        os.set_blocking(self.proc.stdout.fileno(), False)
        self.slip = SlipDecoder()
        self.dropped = 0

    def fileno(self):
        return self.proc.stdout.fileno()

    def send(self, frame_id: int, data: bytes):
        self.proc.stdin.write(slip_encode(to_wire(frame_id, data)))

    def send_many(self, frames):
        self.proc.stdin.write(b"".join(slip_encode(to_wire(i, d)) for i, d in frames))

    def recv_all(self):
        out = []
        while True:
            try:
                b = os.read(self.proc.stdout.fileno(), 4096)
            except BlockingIOError:
                return out
            if not b:
                raise EOFError(f"qemu exited ({self.proc.poll()}): {self.proc.stderr.read().decode()[-400:]}")
            for w in self.slip.feed(b):
                f = from_wire(w)
                if f is None:
                    self.dropped += 1
                else:
                    out.append(f)

    def close(self):
        stop_child(self.proc)


ETH_TYPE = 0x88B5  # firmware/hal/eth/eth_can_port.h: EtherType, magic, frames per packet
ETH_MAGIC = 0xD1
ETH_MAX_FRAMES = 64
ETH_HEADER = 16
ETH_MIN_PACKET = 60
HOST_MAC = bytes.fromhex("02000000000e")  # locally administered; the image sends to broadcast


def eth_pack(frames, src=HOST_MAC) -> list:
    """Ethernet packets carrying frames [(id, data)], ETH_MAX_FRAMES per packet, in order."""
    frames = list(frames)
    out = []
    for k in range(0, len(frames), ETH_MAX_FRAMES):
        chunk = frames[k : k + ETH_MAX_FRAMES]
        p = b"\xff" * 6 + src + ETH_TYPE.to_bytes(2, "big") + bytes([ETH_MAGIC, len(chunk)])
        p += b"".join(to_wire(i, d) for i, d in chunk)
        out.append(p.ljust(ETH_MIN_PACKET, b"\0"))
    return out


def eth_unpack(p: bytes):
    """(frames [(id, data)], bad frames) of one packet, or None if it is not a frame packet."""
    if len(p) < ETH_HEADER or p[12:14] != ETH_TYPE.to_bytes(2, "big") or p[14] != ETH_MAGIC:
        return None
    n = p[15]
    if n == 0 or n > ETH_MAX_FRAMES or ETH_HEADER + n * WIRE_SIZE > len(p):
        return None
    frames, bad = [], 0
    for k in range(n):
        f = from_wire(p[ETH_HEADER + k * WIRE_SIZE : ETH_HEADER + (k + 1) * WIRE_SIZE])
        if f is None:
            bad += 1
        else:
            frames.append(f)
    return frames, bad


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class QemuEth:
    """The PIL image with its Ethernet controller on a QEMU socket netdev (UDP on 127.0.0.1): QEMU
    sends the image's packets to our port and takes ours on its own; the image is told to use
    the link on its semihosting command line (--link eth)."""

    def __init__(self, image, semihost_log=None, extra=(), args=()):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))  # loopback only
        host_port = self.sock.getsockname()[1]
        qemu_port = _free_udp_port()
        self.sock.connect(("127.0.0.1", qemu_port))
        self.sock.setblocking(False)
        nic = f"socket,model=lan9118,mac=02:00:00:00:0d:01,udp=127.0.0.1:{host_port},localaddr=127.0.0.1:{qemu_port}"
        self.cmd = qemu_command(image, semihost_log, extra, ("--link", "eth", *args), nic=nic)
        self.proc = spawn_child(self.cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.dropped = 0

    def fileno(self):
        return self.sock.fileno()

    def _send_packets(self, packets):
        for p in packets:
            try:
                self.sock.send(p)
            except ConnectionRefusedError:  # QEMU not listening yet: the bridge re-sends the config
                pass

    def send(self, frame_id: int, data: bytes):
        self._send_packets(eth_pack([(frame_id, data)]))

    def send_many(self, frames):
        self._send_packets(eth_pack(frames))

    def recv_all(self):
        out = []
        while True:
            try:
                p = self.sock.recv(2048)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionRefusedError:
                continue
            got = eth_unpack(p)
            if got is None:
                self.dropped += 1
                continue
            out.extend(got[0])
            self.dropped += got[1]
        if not out and self.proc.poll() is not None:
            raise EOFError(f"qemu exited ({self.proc.returncode}): {self.proc.stderr.read().decode()[-400:]}")
        return out

    def close(self):
        stop_child(self.proc)
        self.sock.close()

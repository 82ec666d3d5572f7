"""The bridge's side of the PIL image's Ethernet frame link (can/damperctl_can/transport.py
eth_pack / eth_unpack) against the packet layout of firmware/hal/eth/eth_can_port.h: EtherType
0x88B5, magic 0xD1, a count, 16-byte wire frames, 60-byte minimum, 64 frames per packet."""

import sys
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "can"))
from damperctl_can.codec import to_wire  # noqa: E402
from damperctl_can.transport import eth_pack, eth_unpack  # noqa: E402

HEADER_H = Path(__file__).resolve().parents[2] / "firmware" / "hal" / "eth" / "eth_can_port.h"

frames_st = st.lists(st.tuples(st.integers(0, 0x7FF), st.binary(min_size=8, max_size=8)), min_size=1, max_size=150)


def _c_define(name):
    for line in HEADER_H.read_text().splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] == "#define" and parts[1] == name:
            return int(parts[2].rstrip("u"), 0)
    raise AssertionError(f"{name} not in {HEADER_H}")


def test_layout_constants_match_the_firmware():
    from damperctl_can import transport as t

    assert _c_define("ETH_CAN_ETHERTYPE") == t.ETH_TYPE
    assert _c_define("ETH_CAN_MAGIC") == t.ETH_MAGIC
    assert _c_define("ETH_CAN_MAX_FRAMES") == t.ETH_MAX_FRAMES
    assert _c_define("ETH_CAN_HEADER") == t.ETH_HEADER
    assert _c_define("ETH_CAN_MIN_PACKET") == t.ETH_MIN_PACKET


@given(frames_st)
def test_frames_survive_packing_in_order_and_packets_respect_the_limits(frames):
    packets = eth_pack(frames)
    assert len(packets) == -(-len(frames) // 64)
    out = []
    for p in packets:
        assert 60 <= len(p) <= 16 + 64 * 16
        assert p[12:14] == b"\x88\xb5" and p[14] == 0xD1
        got, bad = eth_unpack(p)
        assert bad == 0
        out += got
    assert out == frames


def test_one_frame_is_padded_to_the_ethernet_minimum():
    (p,) = eth_pack([(0x123, bytes(range(8)))])
    assert len(p) == 60 and p[15] == 1 and p[16:32] == to_wire(0x123, bytes(range(8))) and p[32:] == bytes(28)


def test_malformed_packets_are_refused():
    (p,) = eth_pack([(0x100, bytes(8)), (0x101, bytes(8))])
    assert eth_unpack(p[:10]) is None  # shorter than a header
    assert eth_unpack(p[:12] + b"\x08\x00" + p[14:]) is None  # IPv4
    assert eth_unpack(p[:14] + b"\xd2" + p[15:]) is None  # another version
    assert eth_unpack(p[:15] + b"\x00" + p[16:]) is None  # no frames
    assert eth_unpack(p[:15] + b"\x05" + p[16:]) is None  # more frames than it holds
    bad = bytearray(p)
    bad[16 + 3] = 0x80  # frame 0 with CAN_EFF_FLAG: dropped, counted, frame 1 kept
    assert eth_unpack(bytes(bad)) == ([(0x101, bytes(8))], 1)

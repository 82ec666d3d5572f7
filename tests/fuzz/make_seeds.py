"""Seed corpora of the libFuzzer harnesses (tests/fuzz), from the project's own data: a golden
log's messages (SENSORS, fw-replay events), the plant files, SLIP-framed and raw CAN frames.
usage: python tests/fuzz/make_seeds.py OUT_DIR   (writes OUT_DIR/<harness>/seed_*)"""
import struct
import sys
from pathlib import Path

import lcm

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "can"))
from damperctl_can.codec import Codec, to_wire  # noqa: E402
from damperctl_can.transport import slip_encode  # noqa: E402


def main(out: Path):
    dirs = {n: out / n for n in ("fuzz_sensor_decode", "fuzz_can_decode", "fuzz_slip", "fuzz_plant_file",
                                 "fuzz_fw_replay")}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)
    golden = sorted((ROOT / "tests/golden").glob("*.lcmlog"))[:2]
    sel = {"SENSORS": 0, "COMMANDS": 1, "RUN_INFO": 2, "CONTROLLER_STATUS": 3}
    for gi, g in enumerate(golden):
        events, sensors = [], []
        for ev in lcm.EventLog(str(g), "r"):
            if ev.channel in sel and len(events) < 200:
                events.append(bytes([sel[ev.channel]]) + struct.pack(">H", len(ev.data)) + ev.data)
            if ev.channel == "SENSORS" and len(sensors) < 20:
                sensors.append(ev.data)
        (dirs["fuzz_fw_replay"] / f"seed_{gi}").write_bytes(b"".join(events))
        (dirs["fuzz_sensor_decode"] / f"seed_{gi}").write_bytes(bytes([gi]) + b"".join(sensors))
    for i, p in enumerate(sorted((ROOT / "sim/plants").glob("*.json"))[:6]):
        (dirs["fuzz_plant_file"] / f"seed_{i}").write_bytes(p.read_bytes())
    codec = Codec()
    for i in range(4):
        frames = codec.sample_frames(i, [0.1 * (k + 1) for k in range(2 + i)])
        wire = b"".join(to_wire(fid, data) for fid, data in frames)
        (dirs["fuzz_can_decode"] / f"seed_{i}").write_bytes(bytes([i]) + wire)
        (dirs["fuzz_slip"] / f"seed_{i}").write_bytes(b"".join(slip_encode(to_wire(f, d)) for f, d in frames))


if __name__ == "__main__":
    main(Path(sys.argv[1]))

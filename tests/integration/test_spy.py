"""lcm-spy under Xvfb lists every project type and decodes the live channels of a running scenario.

lcm-spy has no headless API. tools/spy/SpyProbe.java runs lcm-spy's own main class (lcm.spy.Spy,
what the lcm-spy script starts) in its JVM under Xvfb, and reads back what lcm-spy built: the
types its LCMTypeDatabase found on the CLASSPATH, its channel table (the JTable on screen: channel,
type, messages, undecodable) and the last message it decoded per channel (what its structure viewer
shows), and takes a screenshot (java.awt.Robot). What this proves: with build/lcmgen/damperctl_msgs.jar
on the CLASSPATH, lcm-spy recognises every type of lcmtypes/ by fingerprint and decodes every message
of every project channel of a live run without error; the decoded fields are the run's. What it does
not prove: how the pixels look (the screenshot is kept for a human, not compared).
"""

import json
import os
import shutil
import subprocess
import threading
import time
from pathlib import Path

import lcm
import pytest

from .conftest import unique_port
from damperctl.sil import lcmio
from damperctl.sil.runner import run_one
from damperctl.sil.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
# the lcm wheel's share/java (lcm.jar, jide): beside lcm's package in site-packages, whatever the Python version
JAVA = Path(lcm.__file__).resolve().parents[1] / "share" / "java"
SCENARIO = """
scenario: spy_quarter
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: hump_8s, type: hump, speed_kmh: 70.0, duration_s: 8.0, height_m: 0.01, length_m: 0.10, start_s: 0.5}
cases:
  - {id: hinf, controller: quarter_hinf}
"""
CHANNEL_TYPES = {
    "RUN_INFO": "run_info_t",
    "SENSORS": "sensor_sample_t",
    "COMMANDS": "actuator_command_t",
    "TRUTH": "plant_truth_t",
    "CONTROLLER_STATUS": "controller_status_t",
}


@pytest.fixture(autouse=True)
def _tools():
    """Installed by scripts/setup-deps.sh: a missing tool is a failure, not a skip."""
    assert shutil.which("Xvfb") and shutil.which("java") and shutil.which("javac"), (
        "needs Xvfb and a JDK (Debian: xvfb, openjdk-17-jdk-headless): run scripts/setup-deps.sh"
    )


@pytest.fixture
def xvfb():
    r, w = os.pipe()
    p = subprocess.Popen(
        ["Xvfb", "-displayfd", str(w), "-screen", "0", "1360x850x24", "-nolisten", "tcp"],
        pass_fds=(w,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(w)
    num = b""
    t0 = time.monotonic()
    while not num.endswith(b"\n") and time.monotonic() - t0 < 10:
        chunk = os.read(r, 16)
        if not chunk:
            break
        num += chunk
    os.close(r)
    assert num.strip(), "Xvfb did not start"
    yield f":{num.decode().strip()}"
    p.terminate()
    p.wait(5)


def test_lcm_spy_lists_every_type_and_decodes_the_live_channels(xvfb, tmp_path):
    subprocess.run(["make", "-s", "--no-print-directory", "spy-jar"], cwd=ROOT, check=True, capture_output=True)
    jars = [
        JAVA / "lcm.jar",
        JAVA / "jchart2d-3.2.2.jar",
        JAVA / "xmlgraphics-commons-1.3.1.jar",
        JAVA / "jide-oss-2.9.7.jar",
        ROOT / "build/lcmgen/damperctl_msgs.jar",
        ROOT / "build/lcmgen/damperctl_spy_probe.jar",
    ]
    port = unique_port(5)
    url = lcmio.lcm_url(port)
    shot, report = tmp_path / "lcm-spy.png", tmp_path / "spy.json"
    probe = subprocess.Popen(
        [
            "java",
            "-Djava.net.preferIPv4Stack=true",
            "-Xmx256m",
            "-cp",
            ":".join(map(str, jars)),
            "lcm.spy.SpyProbe",
            "--lcm-url",
            url,
            "--seconds",
            "60",
            "--viewers",
            "--screenshot",
            str(shot),
            "--json",
            str(report),
        ],
        env={**os.environ, "DISPLAY": xvfb},
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        ready = threading.Event()
        lines = []

        def read():
            for line in probe.stdout:
                lines.append(line)
                if line.startswith("SPYPROBE READY"):
                    ready.set()

        threading.Thread(target=read, daemon=True).start()
        assert ready.wait(30), "lcm-spy did not start: " + "".join(lines[-20:])

        (tmp_path / "spy_quarter.yaml").write_text(SCENARIO)
        scn = load_scenario(tmp_path / "spy_quarter.yaml")
        done = {}

        def run():  # lockstep capped at real time, so lcm-spy watches a live 8 s run
            done["log"], done["summary"] = run_one(
                scn, scn.roads[0], scn.cases[0], tmp_path, port, extra_sim_args=("--max-speed", "1")
            )

        t = threading.Thread(target=run)
        t.start()
        time.sleep(4.0)  # mid-run (with margin for a slow start): snapshot while messages flow
        probe.stdin.write("go\n")
        probe.stdin.flush()
        t.join(60)
        assert probe.wait(60) == 0
    finally:
        if probe.poll() is None:
            probe.kill()
            probe.wait()
    assert done.get("summary", {}).get("steps") == 8000

    spy = json.loads(report.read_text())
    project_types = {f"damperctl_msgs.{p.stem}" for p in (ROOT / "lcmtypes").glob("*.lcm")}
    assert project_types <= set(spy["types"]), f"lcm-spy found {sorted(spy['types'])}"
    table = {row[0]: row for row in spy["table"]}  # Channel, Type, Num Msgs, Hz, ..., Undecodable
    for channel, typ in CHANNEL_TYPES.items():
        c = spy["channels"].get(channel)
        assert c is not None, f"lcm-spy saw no {channel}: {sorted(spy['channels'])}"
        assert c["class"] == f"damperctl_msgs.{typ}", channel
        assert c["received"] > 0 and c["undecodable"] == 0, (channel, c["received"], c["undecodable"])
        assert c["last"] is not None, channel
        assert table[channel][1] == typ and table[channel][7] == "0", table[channel]  # what the window shows
    last = {ch: spy["channels"][ch]["last"] for ch in CHANNEL_TYPES}
    plant = json.loads((ROOT / "sim/plants/quarter_car.json").read_text())
    assert last["RUN_INFO"]["scenario"] == "spy_quarter" and last["RUN_INFO"]["controller"] == "quarter_hinf"
    assert last["SENSORS"]["n_y"] == len(plant["sensors"])
    assert last["TRUTH"]["n_x"] == 2 * len(plant["dof"])
    assert last["CONTROLLER_STATUS"]["controller"] == "quarter_hinf"
    assert 0 < last["SENSORS"]["seq"] < 8000  # snapshot taken during the run
    # a command answers a sample just sent; the snapshot reads the channels one after another while
    # the run goes on (1 kHz), so the command may answer a sample newer than the SENSORS it read
    # (CI, load 12: 3763 vs 3762): within 0.1 s of run either way
    assert last["COMMANDS"]["n_u"] == 1 and abs(last["COMMANDS"]["sample_seq"] - last["SENSORS"]["seq"]) <= 100
    png = shot.read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(png[16:20], "big") == 1360
    assert len(png) > 20000  # windows drawn, not a blank screen

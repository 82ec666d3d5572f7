"""damperctl export: a run's LCM log in formats other tools open, with every vector entry named.

The names come from the log itself: RUN_INFO carries the plant file the simulator ran
(``plant_json``), whose lists name the entries of each vector (lcmtypes/README.md):

    SENSORS  y[]                        plant "sensors"
    TRUTH    x[] = [q; q_dot]           plant "dof" (q), then "<dof>_dot"
             z[]                        plant "outputs"
             road[]                     plant "road_inputs"
             force_applied[], power[]   plant "actuators"
    COMMANDS force[], voltage[]         plant "actuators"
    ROAD_PREVIEW height[track][point]   ``height.<track>_<point>``: track ``road`` (one track) or
                                        ``left``, ``right``; point j at start_m + j spacing_m ahead

Only the valid entries (n_y, n_x, n_z, n_r, n_u) are exported. Every message of the log is
exported: one of a channel with no damperctl type (e.g. LCM_SELF_TEST) as ``raw_base64``. Names are made safe for paths
(anything but letters, digits and '_' becomes '_': dof ``body.pitch`` -> ``body_pitch``).

Formats (``--format``):
- ``mcap``: one <log>.mcap, one channel per LCM channel, each with a JSON schema (named nested
  fields, e.g. ``y.body_acc``) and JSON messages; log time = the LCM event timestamp, publish
  time = the message's utime. Foxglove opens and plots it.
- ``csv`` / ``parquet``: one file per channel, <log>.<CHANNEL>.csv|parquet, one column per named
  signal: ``t_s`` (the message's utime in seconds), ``log_time_s`` (event timestamp, seconds),
  the scalar fields, then ``<vector>.<name>`` columns. RUN_INFO keeps its strings (plant_json
  included) in one row.

Units (``plant_units``, ``field_units``; from the RUN_INFO plant file's role tags and dof kinds):
MCAP, ``"unit"`` on each field of the JSON schema and one metadata record ``units.<CHANNEL>``
({field: unit}); Parquet, each column's Arrow field metadata ``unit``. CSV has no place for them.
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

from ..config.errors import DamperctlError
from ..sil import lcmio

FORMATS = ("mcap", "csv", "parquet")
# vector field -> (count field, plant list it is named by)
VECTORS = {
    "SENSORS": {"y": ("n_y", "sensors")},
    "TRUTH": {
        "x": ("n_x", "state"),
        "z": ("n_z", "outputs"),
        "road": ("n_r", "road_inputs"),
        "force_applied": ("n_u", "actuators"),
        "power": ("n_u", "actuators"),
    },
    "COMMANDS": {"force": ("n_u", "actuators"), "voltage": ("n_u", "actuators")},
}


def _types():
    m = lcmio.msgs()
    return {
        "SENSORS": m.sensor_sample_t,
        "COMMANDS": m.actuator_command_t,
        "TRUTH": m.plant_truth_t,
        "CONTROLLER_STATUS": m.controller_status_t,
        "RUN_INFO": m.run_info_t,
        "ROAD_PREVIEW": m.road_preview_t,
    }


# ROAD_PREVIEW (lcmtypes/road_preview_t.lcm): the units of its fields, every height.* in m
PREVIEW_UNITS = {"measured_utime": "us", "speed_mps": "m/s", "start_m": "m", "spacing_m": "m", "noise_rms_m": "m"}


def preview_track_names(n_tracks: int) -> list:
    """The names of a ROAD_PREVIEW frame's tracks: one track ``road``, two ``left``, ``right``."""
    return ["road"] if n_tracks == 1 else ["left", "right"][: max(0, n_tracks)]


def safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", str(name))


def plant_names(plant: dict) -> dict:
    """{plant list: [entry names]} of a plant file (the names of every vector entry)."""
    dof = [safe(d) for d in plant.get("dof", [])]
    return {
        "sensors": [safe(s["name"]) for s in plant.get("sensors", [])],
        "outputs": [safe(o["name"]) for o in plant.get("outputs", [])],
        "state": dof + [f"{d}_dot" for d in dof],
        "road_inputs": [safe(r["name"]) for r in plant.get("road_inputs", [])],
        "actuators": [safe(a["name"]) for a in plant.get("actuators", [])],
    }


# field -> unit of every entry of a vector whose unit is not the plant row's (models.roles)
FIELD_UNITS = {
    ("TRUTH", "force_applied"): "N",
    ("TRUTH", "power"): "W",
    ("COMMANDS", "force"): "N",
    ("COMMANDS", "voltage"): "V",
}
TIME_UNITS = {"t_s": "s", "log_time_s": "s", "utime": "us"}


def plant_units(plant: dict, road_type: str | None = None) -> dict:
    """{plant list: [entry units]} of a plant file, parallel to ``plant_names``: sensors and
    outputs by their role tags (models.roles.unit_of_row), the state from the dof kinds (positions,
    then velocities), road inputs in m (an earthquake's road[0]: the ground acceleration, m/s^2)."""
    from ..models import roles as R

    q = R.dof_units(plant)
    road = "m/s^2" if road_type == "earthquake" else "m"
    return {
        "sensors": [R.unit_of_row(s) for s in plant.get("sensors", [])],
        "outputs": [R.unit_of_row(o) for o in R.tagged_outputs(plant)],
        "state": q + [f"{u}/s" for u in q],
        "road_inputs": [road] * len(plant.get("road_inputs", [])),
        "actuators": ["N"] * len(plant.get("actuators", [])),
    }


def field_units(channel: str, rec: dict, units: dict) -> dict:
    """{field: unit} of a flattened message: '<vector>.<name>' per entry, and the time fields."""
    out = {k: u for k, u in TIME_UNITS.items() if k in rec or k in ("t_s", "log_time_s")}
    if channel == "ROAD_PREVIEW":
        out.update({k: u for k, u in PREVIEW_UNITS.items() if k in rec})
        out.update({f"height.{n}": "m" for n in rec.get("height") or {}})
    for slot, (_, plant_list) in VECTORS.get(channel, {}).items():
        v = rec.get(slot)
        if not isinstance(v, dict):
            continue
        got = units.get(plant_list, [])
        for i, name in enumerate(v):
            u = FIELD_UNITS.get((channel, slot)) or (got[i] if i < len(got) else None)
            if u:
                out[f"{slot}.{name}"] = u
    return out


def _names_for(names: dict, plant_list: str, n: int) -> list:
    got = names.get(plant_list, [])
    return [got[i] if i < len(got) else f"{i}" for i in range(n)]


def flatten(channel: str, msg, names: dict) -> dict:
    """A decoded message as {field: scalar} with vectors as nested {name: value} dicts (only the
    valid entries)."""
    out = {}
    vectors = VECTORS.get(channel, {})
    for slot in msg.__slots__:
        v = getattr(msg, slot)
        if channel == "ROAD_PREVIEW" and slot == "height":
            n_p = max(0, min(int(msg.n_points), len(v[0]) if v else 0))
            out[slot] = {
                f"{trk}_{j:02d}": float(v[i][j])
                for i, trk in enumerate(preview_track_names(int(msg.n_tracks))[: len(v)])
                for j in range(n_p)
            }
        elif slot in vectors:
            count, plant_list = vectors[slot]
            n = int(getattr(msg, count))
            out[slot] = dict(zip(_names_for(names, plant_list, n), (float(x) for x in list(v)[:n])))
        elif isinstance(v, (list, tuple)):
            out[slot] = [float(x) if isinstance(x, float) else x for x in v]
        elif isinstance(v, bytes):
            out[slot] = v.decode("utf-8", "replace")
        else:
            out[slot] = v
    return out


def read_events(path: Path):
    """([(channel, event timestamp [us], flattened message)] in log order, {"names": plant_names,
    "units": plant_units} of the RUN_INFO plant file (empty without one))."""
    types = _types()
    raw = []
    from ..sil import logfile

    scan = logfile.scan(path)  # never lcm.EventLog: see sil/logfile.py
    if scan.defects:
        raise DamperctlError(
            f"{path}: damaged log ({'; '.join(scan.defects[:3])}): not exported (damperctl check-log says more)"
        )
    from .logcheck import check_log

    checked = check_log(path, require_run_info=False, require_truth=False, scan=scan)
    if not checked["ok"]:
        raise DamperctlError(
            f"{path}: the log fails its integrity check ({'; '.join(checked['problems'][:3])}): "
            "not exported (damperctl check-log says more)"
        )
    raw = [(ev.channel, ev.timestamp, ev.data) for ev in scan.events]
    names, units = {}, {}
    decoded = []
    for ch, ts, data in raw:
        if ch not in types:  # a channel of no damperctl type (LCM_SELF_TEST...): its bytes, base64
            decoded.append((ch, ts, {"raw_base64": base64.b64encode(data).decode()}))
            continue
        m = logfile.decode(types[ch], data)
        if m is None:
            raise DamperctlError(
                f"{path}: a {ch} message does not decode as {types[ch].__name__} "
                "(log from another version of lcmtypes/?)"
            ) from None
        if ch == "RUN_INFO" and not names:
            try:
                plant = json.loads(m.plant_json)
                names = plant_names(plant)
                try:
                    road_type = json.loads(m.road_json).get("type")
                except (ValueError, TypeError, AttributeError):
                    road_type = None
                units = plant_units(plant, road_type)
            except (ValueError, TypeError, AttributeError, KeyError, IndexError):
                names, units = {}, {}
        decoded.append((ch, ts, m))
    events = [(ch, ts, m if isinstance(m, dict) else flatten(ch, m, names)) for ch, ts, m in decoded]
    return events, {"names": names, "units": units}


def columns(rec: dict) -> dict:
    """Flat columns of a flattened message: vectors as '<vector>.<name>'."""
    out = {}
    for k, v in rec.items():
        if isinstance(v, dict):
            out.update({f"{k}.{n}": x for n, x in v.items()})
        elif isinstance(v, list):
            out.update({f"{k}.{i}": x for i, x in enumerate(v)})
        else:
            out[k] = v
    return out


def tables(events) -> dict:
    """{channel: (column names, rows)}: t_s, log_time_s, then the message's columns."""
    out = {}
    for ch, ts, rec in events:
        row = {"t_s": rec["utime"] * 1e-6 if "utime" in rec else None, "log_time_s": ts * 1e-6, **columns(rec)}
        cols, rows = out.setdefault(ch, ([], []))
        for c in row:
            if c not in cols:
                cols.append(c)
        rows.append(row)
    return out


def _json_schema(rec: dict, title: str, units: dict | None = None) -> dict:
    """A JSON schema of a flattened message; a field with a unit (``field_units``) carries it as
    ``"unit"`` (an annotation keyword: validators ignore it, readers of the file find it)."""
    units = units or {}

    def prop(v, path):
        if isinstance(v, dict):
            p = {"type": "object", "properties": {k: prop(x, f"{path}.{k}") for k, x in v.items()}}
        elif isinstance(v, list):
            p = {"type": "array", "items": prop(v[0], path) if v else {}}
        elif isinstance(v, bool):
            p = {"type": "boolean"}
        elif isinstance(v, int):
            p = {"type": "integer"}
        elif isinstance(v, float):
            p = {"type": "number"}
        else:
            p = {"type": "string"}
        if path in units:
            p["unit"] = units[path]
        return p

    return {"title": title, "type": "object", "properties": {k: prop(v, k) for k, v in rec.items()}}


def write_mcap(events, path: Path, units: dict | None = None):
    """One channel per LCM channel, a JSON schema each (units in it, ``_json_schema``) and one
    metadata record ``units.<CHANNEL>`` per channel: {field: unit}."""
    from mcap.writer import Writer

    schema_of = {}
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="damperctl export")
        chan_ids = {}
        for ch, ts, rec in events:
            if ch not in chan_ids:
                fu = {k: u for k, u in field_units(ch, rec, units or {}).items() if k.split(".")[0] in rec}
                sid = w.register_schema(
                    name=f"damperctl_msgs.{ch}",
                    encoding="jsonschema",
                    data=json.dumps(_json_schema(rec, ch, fu)).encode(),
                )
                schema_of[ch] = sid
                chan_ids[ch] = w.register_channel(topic=ch, message_encoding="json", schema_id=sid)
                if fu:
                    w.add_metadata(name=f"units.{ch}", data=fu)
            ns = int(ts) * 1000
            pub = int(rec.get("utime", ts)) * 1000
            w.add_message(
                channel_id=chan_ids[ch],
                log_time=ns,
                publish_time=max(pub, 0),
                data=json.dumps(rec, separators=(",", ":")).encode(),
            )
        w.finish()
    return path


def write_csv(events, stem: Path) -> list:
    import csv

    paths = []
    for ch, (cols, rows) in tables(events).items():
        p = stem.parent / f"{stem.name}.{safe(ch)}.csv"  # a channel name is no path
        with open(p, "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(cols)
            for r in rows:
                wr.writerow(["" if r.get(c) is None else repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])
        paths.append(p)
    return paths


def write_parquet(events, stem: Path, units: dict | None = None) -> list:
    """One file per channel; a column with a unit (``field_units``) carries it in its Arrow field
    metadata (``unit``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    first = {}
    for ch, _, rec in events:
        first.setdefault(ch, rec)
    paths = []
    for ch, (cols, rows) in tables(events).items():
        p = stem.parent / f"{stem.name}.{safe(ch)}.parquet"  # a channel name is no path
        t = pa.table({c: [r.get(c) for r in rows] for c in cols})
        fu = field_units(ch, first[ch], units or {})
        t = t.cast(
            pa.schema([f.with_metadata({"unit": fu[f.name]}) if f.name in fu else f for f in t.schema]),
        )
        pq.write_table(t, p)
        paths.append(p)
    return paths


def export(log, fmt: str, out_dir=None) -> tuple[list, dict]:
    """Export one log; returns (files written, {channel: message count})."""
    log = Path(log)
    if fmt not in FORMATS:
        raise DamperctlError(f"--format {fmt!r}: choose one of {', '.join(FORMATS)}")
    if not log.exists():
        raise DamperctlError(f"{log}: no such log")
    out_dir = Path(out_dir) if out_dir else log.parent
    out_dir.mkdir(parents=True, exist_ok=True)
    events, info = read_events(log)
    counts = {}
    for ch, _, _ in events:
        counts[ch] = counts.get(ch, 0) + 1
    stem = out_dir / log.name.removesuffix(".lcmlog")
    if fmt == "mcap":
        files = [write_mcap(events, stem.with_name(stem.name + ".mcap"), info["units"])]
    elif fmt == "csv":
        files = write_csv(events, stem)
    else:
        files = write_parquet(events, stem, info["units"])
    return files, counts

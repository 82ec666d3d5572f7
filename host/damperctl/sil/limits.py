"""Acceptance limits in scenario and design files (``limits:``): their format, checked when read
(reports/acceptance.py documents what they mean and judges runs by them). Here, below the
reports, so the scenario loader (sil/scenario.py) checks a scenario's limits at load."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Limit:
    scenario: str  # scenario name; "*" any
    road: str  # road id
    metric: str
    op: str  # "<=" or "<"
    value: float | str  # number, or "case:<id>"
    cases: tuple = ()  # cases judged (empty: every case but the reference)
    index: int | None = None
    ref: str | None = "passive"
    source: str = ""  # where the figure is stated


def _limit_entry(path, i: int, e, scenario: str) -> Limit:
    """One entry of a file's ``limits:`` list, checked (ConfigError naming file, key and value)."""
    from ..config.errors import ConfigError
    from ..config.files import is_finite_number

    key = f"limits[{i}]"
    if not isinstance(e, dict):
        raise ConfigError(path, key, e, "expected a mapping {road, metric, op, value[, cases, index, ref, source]}")
    allowed = {"road", "metric", "op", "value", "cases", "index", "ref", "source"}
    for k in e:
        if k not in allowed:
            raise ConfigError(path, f"{key}.{k}", e[k], f"unknown key (allowed: {', '.join(sorted(allowed))})")
    for k in ("road", "metric"):
        if not isinstance(e.get(k), str) or not e[k]:
            raise ConfigError(path, f"{key}.{k}", e.get(k), "expected a name")
    if e.get("op") not in ("<=", "<"):
        raise ConfigError(path, f"{key}.op", e.get("op"), "expected '<=' or '<'")
    v = e.get("value")
    if not (is_finite_number(v) and not isinstance(v, bool)) and not (isinstance(v, str) and v.startswith("case:")):
        raise ConfigError(path, f"{key}.value", v, "expected a number or 'case:<id>' (that case's ratio)")
    cases = e.get("cases", [])
    if not (isinstance(cases, list) and all(isinstance(c, str) for c in cases)):
        raise ConfigError(path, f"{key}.cases", cases, "expected a list of case ids ('*': every case)")
    index = e.get("index")
    if index is not None and (isinstance(index, bool) or not isinstance(index, int) or index < 0):
        raise ConfigError(
            path, f"{key}.index", index, "expected an entry number >= 0 (0: front wheel, first seat, floor 1)"
        )
    ref = e.get("ref", "passive")
    if ref is not None and not isinstance(ref, str):
        raise ConfigError(path, f"{key}.ref", ref, "expected a case id, or null for an absolute value (SI)")
    return Limit(
        scenario,
        e["road"],
        e["metric"],
        e["op"],
        float(v) if not isinstance(v, str) else v,
        tuple(cases),
        index,
        ref,
        str(e.get("source", "")),
    )


def _comma_cuts(path, text: str) -> None:
    """ConfigError for a limit written as a flow mapping whose plain value holds a comma:
    ``{..., source: no more travel, than passive}`` is YAML for source "no more travel" and a key
    "than passive" without a value; where that word is a limit key (``ref``, ``index``) the limit
    silently changes meaning (``ref`` null: an absolute limit). A key without a colon in a flow
    mapping of ``limits:`` names the limit, the key whose value was cut and the value as written."""
    import yaml

    try:
        doc = yaml.compose(text, Loader=yaml.SafeLoader)  # load_yaml has checked the file already
    except yaml.YAMLError:
        return
    if not isinstance(doc, yaml.MappingNode):
        return
    seq = next((v for k, v in doc.value if isinstance(k, yaml.ScalarNode) and k.value == "limits"), None)
    if not isinstance(seq, yaml.SequenceNode):
        return
    from ..config.errors import ConfigError

    for i, item in enumerate(seq.value):
        if not (isinstance(item, yaml.MappingNode) and item.flow_style):
            continue
        for j, (k, v) in enumerate(item.value):
            empty = isinstance(v, yaml.ScalarNode) and v.tag.endswith(":null") and v.value == ""
            if not (empty and isinstance(k, yaml.ScalarNode)):
                continue
            rest = text[k.end_mark.index :].lstrip(" \t")
            if rest.startswith(":"):
                continue  # `key: ` with an empty value: the limit's own check names it
            prev = item.value[j - 1] if j else None
            if prev is not None and isinstance(prev[1], yaml.ScalarNode) and prev[1].style is None:
                pk, pv = prev[0].value, prev[1].value
                raise ConfigError(
                    path,
                    f"limits[{i}].{pk}",
                    f"{pv}, {k.value}",
                    f"line {k.start_mark.line + 1}: an unquoted comma inside {{...}} ends the value: YAML read "
                    f"{pk} {pv!r} and a key {k.value!r} without a value; quote the value: "
                    f'{pk}: "{pv}, {k.value}"',
                )
            raise ConfigError(
                path,
                f"limits[{i}].{k.value}",
                None,
                f"line {k.start_mark.line + 1}: a key without a value inside {{...}} (an unquoted comma?)",
            )


def load_limits(path, scenario: str | None = None) -> list[Limit]:
    """The ``limits:`` list of a scenario or design file (empty when it has none). A limit's
    value cut at an unquoted comma is an error naming it (``_comma_cuts``), not another limit."""
    from ..config.files import load_yaml, read_config_bytes
    from pathlib import Path

    path = Path(path)
    raw = load_yaml(path)
    _comma_cuts(path, read_config_bytes(path).decode("utf-8"))
    entries = raw.get("limits") or [] if isinstance(raw, dict) else []
    if not isinstance(entries, list):
        from ..config.errors import ConfigError

        raise ConfigError(path, "limits", entries, "expected a list of limits")
    name = scenario or (raw.get("scenario") if isinstance(raw.get("scenario"), str) else path.stem)
    return [_limit_entry(path, i, e, name) for i, e in enumerate(entries)]

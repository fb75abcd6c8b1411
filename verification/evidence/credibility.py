"""Model credibility for the traceability report: which parameters were fitted, to what, and how well
a fit on one experiment predicts the other (calibration kept apart from validation, issue 11).

- :func:`calibrated_parameters` reads every parameter of the model configurations that declares
  ``calibrated: {against, method}`` (and its ``uncertainty``) in its parameter file.
- The cross-prediction table is computed by ``python tools/calibrate.py --cross --write`` (about a
  minute of simulation, too long for every ``verify run``) into ``calibration_cross.json`` beside this
  module, stamped with the fingerprint of the configuration it was computed on; the report shows it
  with a *stale* flag when the configuration has changed since.
"""
from __future__ import annotations

import json
from pathlib import Path

import yaml

CROSS_FILE = Path(__file__).with_name("calibration_cross.json")


def calibrated_parameters(config: str = "full") -> list[dict]:
    """Rows {key, value, unit, against, method, uncertainty, source} of the fitted parameters."""
    from thsa_verify.model.params import named_config

    path = named_config(config)
    if path is None:
        return []
    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    rows = []
    for group, entries in sorted((raw.get("parameters") or {}).items()):
        for sym, spec in sorted((entries or {}).items()):
            if isinstance(spec, dict) and isinstance(spec.get("calibrated"), dict):
                cal = spec["calibrated"]
                rows.append({"key": f"{group}.{sym}", "value": spec.get("value"), "unit": spec.get("unit"),
                             "against": str(cal.get("against", "")), "method": str(cal.get("method", "")),
                             "uncertainty": spec.get("uncertainty"), "source": str(spec.get("source", "")),
                             "file": path.name})
    return rows


def cross_prediction(config: str = "full") -> dict | None:
    """The stored cross-prediction table, with ``stale`` true when the configuration changed since."""
    if not CROSS_FILE.exists():
        return None
    try:
        data = json.loads(CROSS_FILE.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    from thsa_verify.model.params import load_config

    data["stale"] = data.get("config_fingerprint") != load_config(config).fingerprint()
    return data


def credibility(config: str = "full") -> dict:
    return {"config": config, "calibrated": calibrated_parameters(config), "cross": cross_prediction(config)}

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


def calibrated_case_fields(cases_dir: Path | None = None) -> list[dict]:
    """Rows like :func:`calibrated_parameters` for the case fields a case declares ``calibrated:`` (a value
    chosen to reproduce a table, e.g. the 5.1 load generator's lag fitted to Table 3's t_bf,l)."""
    from thsa_verify.verification.evidence.cases import project_cases_dir

    d = Path(cases_dir) if cases_dir is not None else project_cases_dir()
    rows = []
    for path in sorted(d.glob("*.yaml")):
        try:
            raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError):
            continue  # verify check reports a bad case file; the credibility list does not
        for fld, cal in sorted((raw.get("calibrated") or {}).items()) if isinstance(raw, dict) else ():
            if not isinstance(cal, dict):
                continue
            node = raw
            for part in fld.split("."):
                node = node.get(part) if isinstance(node, dict) else None
            rows.append({"key": f"{raw.get('id', path.stem)}: {fld}", "value": node, "unit": str(cal.get("unit", "")),
                         "against": str(cal.get("against", "")), "method": str(cal.get("method", "")),
                         "uncertainty": cal.get("uncertainty"), "source": "case", "file": path.name})
    return rows


def suspect_reasons(cred: dict) -> list[str]:
    """Why the credibility evidence is not as stored: a cross-prediction table computed on another
    configuration than the one the run uses (its out-of-sample figures are then not this model's)."""
    x = cred.get("cross")
    if x is None:
        return ["credibility: no cross-prediction table (python tools/calibrate.py --cross --write)"]
    if x.get("stale"):
        return [f"credibility: calibration_cross.json is stale: computed on configuration "
                f"{str(x.get('config_fingerprint'))[:12]}, not the current one; re-run python tools/calibrate.py --cross --write"]
    return []


def credibility(config: str = "full") -> dict:
    out = {"config": config, "calibrated": calibrated_parameters(config) + calibrated_case_fields(),
           "cross": cross_prediction(config)}
    out["suspect_reasons"] = suspect_reasons(out)
    out["suspect"] = bool(out["suspect_reasons"])
    return out

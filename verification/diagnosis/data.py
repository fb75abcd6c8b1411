"""Measured test-rig records in the brief's CSV format, read and checked before any diagnosis.

``read_measured(path)`` returns a :class:`Measured` (time base from 0, channels by column name,
``# key: value`` metadata). Every problem (missing column, NaN, non-monotonic or irregular time,
a unit other than the brief's, an absurd value) raises one :class:`InputError` naming the file,
the line and the column.
"""
from __future__ import annotations

import csv
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from thsa_verify.verification.errors import InputError
from thsa_verify.verification.measured import OPTIONAL, REQUIRED

# Physical ranges well outside anything the THSA can produce: a value beyond them is a unit or
# scaling error (kN for N, m/s for mm/s, mA for A), not a measurement.
ABSURD = {
    "speed_cmd_mm_s": 500.0,
    "trim_speed_mm_s": 500.0,
    "load_force_N": 1.0e6,
    "motor_current_A": 500.0,
    "nut_position_mm": 5000.0,
    "motor_speed_rpm": 1.0e5,
    "lvdt_secondary_mm": 100.0,
}
BINARY = ("ratchet_upper_blocked", "ratchet_lower_blocked")
IRREGULAR_TOL = 0.05  # a sample interval more than 5 % off the median is "irregular time"
MIN_SAMPLES = 200


@dataclass
class Measured:
    """One measured record: ``t`` (s, from 0), ``channels`` (column -> array), ``metadata``."""

    path: str
    t: np.ndarray
    channels: dict[str, np.ndarray]
    metadata: dict[str, str] = field(default_factory=dict)
    t_offset_s: float = 0.0

    @property
    def dt(self) -> float:
        return float(np.median(np.diff(self.t)))

    @property
    def duration_s(self) -> float:
        return float(self.t[-1])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def has(self, name: str) -> bool:
        return name in self.channels


def _unit_hint(name: str) -> str:
    known = REQUIRED + OPTIONAL
    stem = name.rsplit("_", 1)[0] if "_" in name else name
    for k in known:
        if k.startswith(stem + "_") and k != name:
            return f" (the brief's column is '{k}': convert to its unit)"
    close = difflib.get_close_matches(name, known, n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def read_measured(path: str | Path) -> Measured:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read measured data: {exc.strerror}", path=str(path)) from None
    lines = text.splitlines()
    meta: dict[str, str] = {}
    k = 0
    while k < len(lines) and (lines[k].startswith("#") or not lines[k].strip()):
        body = lines[k].lstrip("#").strip()
        if ":" in body:
            key, _, val = body.partition(":")
            meta[key.strip()] = val.strip()
        k += 1
    if k >= len(lines):
        raise InputError("no header row (expected the column names after the '#' metadata lines)", path=str(path))
    header_line = k + 1
    header = [h.strip() for h in next(csv.reader([lines[k]]))]
    for name in header:
        if name not in REQUIRED + OPTIONAL:
            hint = _unit_hint(name)
            if hint.startswith(" (the brief's"):
                raise InputError(f"column '{name}' is in a unit the format does not use{hint}",
                                 path=str(path), line=header_line, field=name)
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise InputError("column appears twice", path=str(path), line=header_line, field=dup)
    for name in REQUIRED:
        if name not in header:
            raise InputError(f"required column is missing (required: {', '.join(REQUIRED)})", path=str(path), line=header_line, field=name)
    used = [h for h in header if h in REQUIRED + OPTIONAL]
    idx = {h: header.index(h) for h in used}
    rows: list[list[float]] = []
    for j, raw in enumerate(lines[k + 1:], start=k + 2):
        if not raw.strip():
            continue
        cells = next(csv.reader([raw]))
        if len(cells) != len(header):
            raise InputError(f"expected {len(header)} values, found {len(cells)}", path=str(path), line=j)
        row = []
        for h in used:
            cell = cells[idx[h]].strip()
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"'{cell}' is not a number", path=str(path), line=j, field=h) from None
            if not math.isfinite(v):
                raise InputError(f"'{cell}' is not a finite number (NaN or inf)", path=str(path), line=j, field=h)
            if h in ABSURD and abs(v) > ABSURD[h]:
                raise InputError(f"{v:g} is beyond any physical value for this column (|x| <= {ABSURD[h]:g}): "
                                 f"wrong unit or scaling?", path=str(path), line=j, field=h)
            if h in BINARY and v not in (0.0, 1.0):
                raise InputError(f"{v:g}: a ratchet state is 0 (freewheeling) or 1 (blocked)", path=str(path), line=j, field=h)
            row.append(v)
        rows.append((j, row))
    if len(rows) < MIN_SAMPLES:
        raise InputError(f"only {len(rows)} samples; diagnosis needs at least {MIN_SAMPLES}", path=str(path))
    line_no = np.array([r[0] for r in rows])
    data = np.array([r[1] for r in rows], dtype=float)
    cols = {h: data[:, i] for i, h in enumerate(used)}
    t = cols.pop("time_s")
    dts = np.diff(t)
    bad = np.flatnonzero(dts <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError(f"time {t[i]:g} s does not increase (previous sample {t[i - 1]:g} s)",
                         path=str(path), line=int(line_no[i]), field="time_s")
    med = float(np.median(dts))
    off = np.flatnonzero(np.abs(dts - med) > IRREGULAR_TOL * med)
    if off.size:
        i = int(off[0]) + 1
        raise InputError(f"irregular time: step {dts[i - 1]:g} s where the record samples every {med:g} s "
                         f"(resample to a uniform rate first)", path=str(path), line=int(line_no[i]), field="time_s")
    if med > 0.01:
        raise InputError(f"sampled every {med:g} s: diagnosis needs at least 100 Hz (is time in ms?)",
                         path=str(path), line=int(line_no[1]), field="time_s")
    t0 = float(t[0])
    return Measured(path=str(path), t=t - t0, channels=cols, metadata=meta, t_offset_s=t0)

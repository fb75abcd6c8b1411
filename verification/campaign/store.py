"""The campaign's append-only sample file, so a stopped or crashed campaign loses nothing.

``DIR/campaign.json`` is the manifest (spec fingerprint, design, seed, samples, parameters), written
before the first sample; ``DIR/samples.jsonl`` holds one JSON record per finished sample, with its
index, appended (and fsync'ed) as each batch comes back. A record is written once: a batch whose
worker died never reached the client and is recomputed, and ``--resume`` submits only the indices
the file does not hold. A line torn by a crash mid-write (the last one) is dropped on resume.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Iterable, Mapping

from thsa_verify.verification.errors import InputError

MANIFEST = "campaign.json"
SAMPLES = "samples.jsonl"
SCHEMA = "thsa-campaign/1"


def read_records(path: Path, samples: int | None = None, repair: bool = False) -> dict[int, dict]:
    """Records by index. A torn last line (no newline: a crash while writing) is dropped, and cut
    from the file when ``repair``; any other unreadable line is an error."""
    out: dict[int, dict] = {}
    if not path.exists():
        return out
    data = path.read_bytes()
    complete = data[:data.rfind(b"\n") + 1]
    for n, line in enumerate(complete.split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            idx = rec["index"]
        except (ValueError, KeyError, TypeError):
            raise InputError("corrupted sample record; the file is append-only, do not edit it", path=str(path), line=n) from None
        if not isinstance(idx, int) or idx < 0 or (samples is not None and idx >= samples):
            raise InputError(f"sample index {idx!r} outside the campaign's 0..{(samples or 1) - 1}", path=str(path), line=n)
        out.setdefault(idx, rec)
    if repair and len(complete) < len(data):
        with open(path, "r+b") as fh:
            fh.truncate(len(complete))
    return out


class SampleStore:
    """Manifest + append-only JSON-lines records in one output directory."""

    def __init__(self, out: Path, manifest: Mapping, resume: bool):
        self.out = Path(out)
        self.path = self.out / SAMPLES
        self.manifest_path = self.out / MANIFEST
        self.samples = int(manifest["samples"])
        self.out.mkdir(parents=True, exist_ok=True)
        has_samples = self.path.exists() and self.path.stat().st_size > 0
        if has_samples and not resume:
            raise InputError(f"holds samples of a campaign already; pass --resume to continue it, or choose another --out",
                             path=str(self.path))
        if has_samples:
            old = self._read_manifest()
            for key in ("samples", "seed", "design", "fingerprint"):  # the readable causes first
                if old.get(key) != manifest.get(key):
                    raise InputError(f"--resume: this campaign was started with {key} = {old.get(key)!r}, now {manifest.get(key)!r}; "
                                     "resume with the same spec, --samples and --seed, or choose another --out",
                                     path=str(self.manifest_path))
        else:
            self.manifest_path.write_text(json.dumps(dict(manifest), indent=2, sort_keys=True) + "\n", encoding="utf-8")
        self.done = read_records(self.path, self.samples, repair=True)

    def _read_manifest(self) -> dict:
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise InputError("--resume: the campaign manifest is missing or unreadable", path=str(self.manifest_path)) from None

    def append(self, records: Iterable[Mapping]) -> int:
        """Append the records not yet stored; returns how many were written."""
        lines = []
        for rec in records:
            if rec["index"] in self.done:
                continue
            self.done[rec["index"]] = dict(rec)
            lines.append(json.dumps(rec, sort_keys=True, allow_nan=False))
        if lines:
            with open(self.path, "a", encoding="utf-8") as fh:
                fh.write("\n".join(lines) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
        return len(lines)

    def missing(self) -> list[int]:
        return [i for i in range(self.samples) if i not in self.done]

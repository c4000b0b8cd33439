"""The results store of a study: one JSON Lines file per study, a point per line.

Why JSON Lines: a point is one line, written with one ``write`` and flushed to disk before the
next point is reported, so a killed run leaves at most one truncated last line, which
:func:`load_records` detects and drops; the nested modes (a record each) and the continuation
state fit without a schema; nothing beyond the standard library. ``DIR/NAME.jsonl`` is the
store; ``DIR/NAME.csv`` is derived from it after every run (one row per mode of each point, the
point's inputs repeated: tidy, for pandas or a spreadsheet), and so is the figure.

A later record of the same point (``key``) replaces an earlier one, which is how
``--retry-failed`` records a retried point.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

__all__ = ["store_path", "load_records", "append_record", "write_csv", "CSV_FIELDS"]

CSV_FIELDS = ("study", "series", "x", "status", "error", "start", "collective_deg",
              "lateral_cyclic_deg", "longitudinal_cyclic_deg", "shaft_tilt_deg",
              "residual_norm", "iterations", "wall_s", "mode", "dof", "kind", "real_part",
              "frequency", "damping_ratio", "track", "track_agrees")


def store_path(out_dir: Path, name: str) -> Path:
    return Path(out_dir) / f"{name}.jsonl"


def load_records(path: Path) -> dict[str, dict]:
    """Records by point key; a truncated or unreadable line (a run killed mid-write) is
    dropped, so that point is computed again."""
    out: dict[str, dict] = {}
    if not path.exists():
        return out
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if not line.endswith("\n"):
                break                         # the last line of a killed run
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(rec, dict) and "key" in rec:
                out[rec["key"]] = rec
    return out


def append_record(path: Path, rec: dict) -> None:
    """Append one record as one line, on disk before returning."""
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(rec, separators=(",", ":")) + "\n"
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def write_csv(path: Path, records: list[dict]) -> None:
    """The tidy CSV: one row per mode of each point (a failed point: one row, no mode)."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        w.writeheader()
        for r in records:
            deg = r.get("controls_deg") or [None] * 4
            head = {"study": r["study"], "series": " | ".join(r["series"]), "x": r["x"],
                    "status": r["status"], "error": r.get("error") or "",
                    "start": r.get("start", ""), "collective_deg": deg[0],
                    "lateral_cyclic_deg": deg[1], "longitudinal_cyclic_deg": deg[2],
                    "shaft_tilt_deg": deg[3], "residual_norm": r.get("residual_norm"),
                    "iterations": r.get("iterations"), "wall_s": r.get("wall_s")}
            modes = r.get("modes") or []
            if not modes:
                w.writerow(head)
            for m in modes:
                w.writerow({**head, "mode": m["name"], "dof": m["dof"], "kind": m["kind"],
                            "real_part": m["real_part"], "frequency": m["frequency"],
                            "damping_ratio": m["damping_ratio"], "track": m.get("track"),
                            "track_agrees": m.get("track_agrees")})

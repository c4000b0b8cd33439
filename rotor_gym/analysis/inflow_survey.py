"""Measured inflow surveys: reading one, and comparing a trimmed rotor's time-averaged inflow
with it (the NASA Langley laser-velocimeter survey of Elliott, Althoff and Sailey, 1988, is
the one the package knows by name: :data:`LANGLEY_SURVEY`).

A survey file is a CSV with one row per measured point: azimuth (deg, 0 downstream), r/R, the
mean inflow ratio (by Omega R, NEGATIVE for downwash, the survey's sign) and its standard
deviation; header spellings vary between files and are matched by :data:`COLUMN_NAMES`. On
reading, the inflow is turned into the package's sign (lambda_i positive down), points beyond
the disk (r/R > 1) are dropped, and so is an azimuth of 360 deg that repeats the 0 deg point.

The measured numbers stay in their data folder (``../shared/data/langley-inflow`` beside the
repository, or the folder in ``$ROTOR_GYM_LANGLEY_DATA``); the package ships the case files of
the three conditions (``rotor_gym/cases/langley_mu*.toml``).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from rotor_gym.analysis.inflow_map import (
    InflowGradients,
    fit_inflow_gradients,
    mean_induced_inflow,
)
from rotor_gym.analysis.shooting import TrimResult
from rotor_gym.config import Config, load_config

__all__ = ["InflowSurvey", "SurveyError", "read_inflow_survey", "InflowComparison",
           "compare_inflow", "LANGLEY_SURVEY", "langley_case", "langley_data_dir",
           "COLUMN_NAMES"]

#: Accepted header spellings of each column (case-insensitive, surrounding blanks ignored).
COLUMN_NAMES: dict[str, tuple[str, ...]] = {
    "psi": ("psi", "azimuth"),
    "r": ("r/r", "r"),
    "mean": ("mean", "lam mean", "lambda mean"),
    "std": ("std", "lam std", "lambda std"),
}

#: The Langley survey: advance ratio key -> (data file, case file in rotor_gym/cases).
LANGLEY_SURVEY: dict[str, tuple[str, str]] = {
    "0.15": ("inflow_mu_015.csv", "langley_mu015.toml"),
    "0.23": ("inflow_mu_023.csv", "langley_mu023.toml"),
    "0.35": ("inflow_mu_35.csv", "langley_mu035.toml"),
}


class SurveyError(ValueError):
    """A missing or malformed survey file: one line naming the file (and column, line)."""


@dataclass(frozen=True)
class InflowSurvey:
    """A measured inflow survey over the disk (points with r <= 1 only).

    ``psi`` (N,) azimuth in rad from downstream, ``r`` (N,) r/R, ``induced`` (N,) the mean
    induced inflow lambda_i by Omega R, positive down (the package's sign), ``std`` (N,) its
    standard deviation, ``source`` the file; ``dropped`` counts the rows left out (r > 1, or
    the 360 deg repeat of a 0 deg point)."""

    psi: np.ndarray
    r: np.ndarray
    induced: np.ndarray
    std: np.ndarray
    source: str
    dropped: int

    def gradients(self) -> InflowGradients:
        """The linear fit lambda_0 (1 + k_x r cos psi + k_y r sin psi) of the measurement."""
        return fit_inflow_gradients(self.psi, self.r, self.induced)


def _column(header: list[str], key: str, path: Path) -> int:
    names = [h.strip().lower() for h in header]
    for alias in COLUMN_NAMES[key]:
        if alias in names:
            return names.index(alias)
    raise SurveyError(f"{path}: no {key!r} column (accepted headers: "
                      f"{', '.join(COLUMN_NAMES[key])}; found: {', '.join(header)})")


def read_inflow_survey(path: str | Path) -> InflowSurvey:
    """Read a survey CSV (see the module docstring for the layout and conventions).

    Raises
    ------
    SurveyError
        The file is missing or empty, a column is missing, or a value is not a finite number
        (the message names the file, and the line and column where it applies).
    """
    path = Path(path)
    if not path.is_file():
        raise SurveyError(f"{path}: survey file not found")
    with path.open(newline="") as fh:
        rows = [row for row in csv.reader(fh) if any(cell.strip() for cell in row)]
    if len(rows) < 2:
        raise SurveyError(f"{path}: no data rows")
    header, body = rows[0], rows[1:]
    cols = {key: _column(header, key, path) for key in COLUMN_NAMES}
    data = np.empty((len(body), 4))
    for i, row in enumerate(body):
        for j, key in enumerate(("psi", "r", "mean", "std")):
            k = cols[key]
            cell = row[k].strip() if k < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise SurveyError(f"{path}: line {i + 2}, column {header[k].strip()!r}: "
                                  f"{cell!r} is not a finite number")
            data[i, j] = value
    psi_deg, r = data[:, 0], data[:, 1]
    if np.any(psi_deg < 0) or np.any(psi_deg > 360) or np.any(r < 0):
        raise SurveyError(f"{path}: column {header[cols['psi']].strip()!r} must lie in "
                          f"[0, 360] deg and {header[cols['r']].strip()!r} be >= 0")
    keep = r <= 1.0
    at_zero = {float(x) for x in r[(psi_deg == 0.0) & keep]}
    repeat = (psi_deg == 360.0) & np.array([float(x) in at_zero for x in r])
    keep &= ~repeat
    return InflowSurvey(psi=np.radians(psi_deg[keep] % 360.0), r=r[keep],
                        induced=-data[keep, 2], std=data[keep, 3], source=str(path),
                        dropped=int(np.sum(~keep)))


@dataclass(frozen=True)
class InflowComparison:
    """A prediction against a survey, on the survey's points.

    ``predicted`` (N,) lambda_i (positive down); ``rms`` the RMS of predicted - measured;
    ``mean_error`` the mean of predicted - measured (positive: too much downwash);
    ``predicted_fit`` and ``measured_fit`` the linear gradient fits of each."""

    predicted: np.ndarray
    rms: float
    mean_error: float
    predicted_fit: InflowGradients
    measured_fit: InflowGradients

    @property
    def rms_shape(self) -> float:
        """RMS of the error about its mean: the part that a change of thrust cannot remove."""
        return float(math.sqrt(max(self.rms ** 2 - self.mean_error ** 2, 0.0)))

    def as_dict(self) -> dict[str, float]:
        return {"rms": self.rms, "mean_error": self.mean_error, "rms_shape": self.rms_shape,
                "kx": self.predicted_fit.kx, "ky": self.predicted_fit.ky}


def compare_inflow(survey: InflowSurvey, result: TrimResult) -> InflowComparison:
    """The trimmed rotor's time-averaged inflow (:func:`mean_induced_inflow`, in the disk
    plane) against the survey at its points."""
    pred = mean_induced_inflow(result, survey.psi, survey.r)
    diff = pred - survey.induced
    return InflowComparison(predicted=pred, rms=float(np.sqrt(np.mean(diff ** 2))),
                            mean_error=float(np.mean(diff)),
                            predicted_fit=fit_inflow_gradients(survey.psi, survey.r, pred),
                            measured_fit=survey.gradients())


def langley_data_dir() -> Path:
    """Folder of the Langley survey files: ``$ROTOR_GYM_LANGLEY_DATA`` if set, else
    ``../shared/data/langley-inflow`` beside the repository."""
    env = os.environ.get("ROTOR_GYM_LANGLEY_DATA")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3] / "shared" / "data" / "langley-inflow"


def langley_case(mu_key: str, overrides: dict | None = None) -> Config:
    """The case of one Langley condition (``mu_key`` one of :data:`LANGLEY_SURVEY`'s keys),
    with ``{"section.key": value}`` overrides (e.g. the wake model)."""
    if mu_key not in LANGLEY_SURVEY:
        raise SurveyError(f"advance ratio {mu_key!r} is not one of the survey's "
                          f"{', '.join(LANGLEY_SURVEY)}")
    ref = resources.files("rotor_gym") / "cases" / LANGLEY_SURVEY[mu_key][1]
    with resources.as_file(ref) as path:
        return load_config(path, overrides=overrides)

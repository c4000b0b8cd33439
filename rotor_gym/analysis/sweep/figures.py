"""The figures of a study (matplotlib, headless), one PNG per study.

* ``modes``: one panel per multiblade kind (collective, regressive, progressive, then
  differential, regressive2, ... as the rotor has them), the real part of the exponent per rev
  against x, a line per (mode, series). Curves follow the tracked identity of each mode
  (:mod:`~rotor_gym.analysis.sweep.tracking`), so a curve stays on its mode where labels swap;
  failed points are gaps.
* ``controls``: four panels, theta_0, theta_1c, theta_1s, alpha_s in deg against x.
* ``response``: one panel per degree of freedom of blade 1 (flap1, flap2, lag1, torsion1, as
  the blade has them) over one revolution of the periodic response.

The same colours stand for the same series in every figure; in ``modes`` figures with several
degrees of freedom the colour is the degree of freedom and the line style the series.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotor_gym.analysis.sweep.spec import StudyError, StudySpec

__all__ = ["plot_study"]

_KIND_ORDER = ("collective", "regressive", "progressive", "differential")
_STYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1)), (0, (1, 1)), (0, (3, 1, 1, 1, 1, 1)))
_RESPONSE_DOFS = ("flap1", "flap2", "lag1", "torsion1")


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise StudyError("plots need matplotlib: pip install 'rotor-gym[envs]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _series_label(rec: dict) -> str:
    return ", ".join(rec["series"]) or "-"


def _kind_rank(kind: str) -> tuple:
    base = kind.rstrip("0123456789")
    return (_KIND_ORDER.index(base) if base in _KIND_ORDER else 9, kind)


def _track_curves(spec: StudySpec, records: list[dict]):
    """{(track name, series label): (x list, real part list)} over the ok records."""
    wanted = None if spec.modes == "structural" else set(spec.modes)
    curves: dict[tuple[str, str], tuple[list, list]] = {}
    for r in records:
        if r["status"] != "ok":
            continue
        for m in r["modes"]:
            name = m.get("track", m["name"])
            if name == "wake" or (wanted is not None and name not in wanted):
                continue
            xs, ys = curves.setdefault((name, _series_label(r)), ([], []))
            xs.append(r["x"])
            ys.append(m["real_part"])
    return curves


def _modes_figure(plt, spec, records):
    curves = _track_curves(spec, records)
    if not curves:
        raise StudyError(f"study {spec.name}: no finished point has the modes to plot")
    kinds = sorted({name.split("-", 1)[1] for name, _ in curves}, key=_kind_rank)
    dofs = sorted({name.split("-", 1)[0] for name, _ in curves})
    series = list(dict.fromkeys(_series_label(r) for r in records))
    fig, axes = plt.subplots(1, len(kinds), figsize=(max(4.2 * len(kinds), 7.5), 4.0),
                             squeeze=False, sharex=True)
    cmap = plt.get_cmap("tab10")
    for ax, kind in zip(axes[0], kinds):
        for (name, s), (xs, ys) in sorted(curves.items(),
                                          key=lambda kv: (series.index(kv[0][1]), kv[0][0])):
            dof, k = name.split("-", 1)
            if k != kind:
                continue
            si = series.index(s)
            if len(dofs) > 1:
                color, style = cmap(dofs.index(dof) % 10), _STYLES[si % len(_STYLES)]
                label = f"{dof}, {s}" if len(series) > 1 else dof
            else:
                color, style = cmap(si % 10), "-"
                label = s
            order = np.argsort(xs)
            ax.plot(np.asarray(xs)[order], np.asarray(ys)[order], linestyle=style,
                    color=color, marker="o", markersize=2.5, linewidth=1.2, label=label)
        ax.set_title(kind if len(dofs) > 1 else f"{dofs[0]}-{kind}", fontsize=10)
        ax.set_xlabel(spec.x.title)
        ax.axhline(0.0, color="0.6", linewidth=0.6)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("real part of exponent (1/rev)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles and labels != ["-"]:
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 4), fontsize=7,
                   frameon=False)
    return fig, len(labels) // 4 + 1


def _controls_figure(plt, spec, records):
    names = ("collective theta_0", "lateral cyclic theta_1c", "longitudinal cyclic theta_1s",
             "shaft tilt alpha_s")
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8), squeeze=False, sharex=True)
    cmap = plt.get_cmap("tab10")
    series = list(dict.fromkeys(_series_label(r) for r in records))
    for si, s in enumerate(series):
        ok = sorted((r for r in records if _series_label(r) == s and r["status"] == "ok"),
                    key=lambda r: r["x"])
        for j, ax in enumerate(axes[0]):
            ax.plot([r["x"] for r in ok], [r["controls_deg"][j] for r in ok], marker="o",
                    markersize=2.5, color=cmap(si % 10), label=s)
    for ax, n in zip(axes[0], names):
        ax.set_title(n, fontsize=10)
        ax.set_xlabel(spec.x.title)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("deg")
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=min(len(lab), 4), fontsize=8, frameon=False)
    return fig, len(lab) // 4 + 1


def _response_figure(plt, spec, records):
    ok = [r for r in records if r["status"] == "ok" and "response" in r]
    if not ok:
        raise StudyError(f"study {spec.name}: no finished point has a response to plot")
    dofs = [d for d in _RESPONSE_DOFS if d in ok[0]["response"]]
    fig, axes = plt.subplots(1, len(dofs), figsize=(max(4.2 * len(dofs), 7.5), 4.0),
                             squeeze=False, sharex=True)
    cmap = plt.get_cmap("tab10")
    for si, r in enumerate(ok):
        for ax, d in zip(axes[0], dofs):
            ax.plot(r["response"]["psi_deg"], r["response"][d], color=cmap(si % 10),
                    label=_series_label(r))
    for ax, d in zip(axes[0], dofs):
        ax.set_title(f"{d}, blade 1", fontsize=10)
        ax.set_xlabel("azimuth psi (deg)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("modal displacement (by R)")
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=min(len(lab), 4), fontsize=8, frameon=False)
    return fig, len(lab) // 4 + 1


def plot_study(spec: StudySpec, records: list[dict], path: Path) -> Path:
    """Draw the study's figure from its records into ``path`` (PNG)."""
    plt = _pyplot()
    make = {"modes": _modes_figure, "controls": _controls_figure,
            "response": _response_figure}[spec.figure]
    fig, legend_rows = make(plt, spec, records)
    failed = sum(r["status"] != "ok" for r in records)
    note = f" ({failed} failed points not shown)" if failed else ""
    import textwrap

    title = textwrap.fill(f"{spec.name}: {spec.title}{note}", width=int(fig.get_figwidth() * 11))
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0.05 + 0.04 * legend_rows, 1, 0.95))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

#!/usr/bin/python3
"""fsi chart work-precision: error against wall time, PNG with its CSV (called from chart.py).

Two measures of the error of each sweep point against a fine run of our own (--reference):
- trajectory (`chart_work_precision`): the relative L2 difference of an interface field over every
  time both runs hold, or at the final time; for transients both runs follow from the same start;
- periodic (`chart_work_precision_periodic`): Turek-Hron FSI2/FSI3 values of each point
  (tools/fsi_stats.py: mean and amplitude of u_y(A), u_x(A), drag and lift, the u_y frequency),
  each against the reference run's and against the published values (Turek & Hron 2006,
  ../shared/reference/turek_hron.toml). Phases drift between grids, so a trajectory difference
  of two periodic runs measures the phase, not the error: the periodic values do not. The wall
  time is per simulated second, so points branched from a periodic state (`fsi sweep --from`)
  over a short span compare with whole runs.
"""
import math
import os
import pathlib
import sys
import tomllib

import matplotlib.ticker
import numpy as np

from chart import (METHOD_ORDER, _save, get_key, load_sweep, load_toml, method_of, plt,
                   point_mark, read_fields, read_summary, short, case_title, value_of, write_csv)

MARKERS = ["o", "s", "D", "^", "v", "P"]


def relative_error(run_dir, ref_dir, field, at="common"):
    """Relative L2 difference of `field` against the reference run: over every time both runs
    hold (at = "common"), or at the final time."""
    t, f, _ = read_fields(run_dir)
    rt, rf, _ = read_fields(ref_dir)
    a, r = f[field], rf[field]
    if at == "final":
        j = int(np.argmin(np.abs(rt - t[-1])))
        if abs(rt[j] - t[-1]) > 1e-9 * max(1.0, abs(t[-1])):
            raise ValueError(f"the reference has no time {t[-1]}")
        return float(np.linalg.norm(a[-1] - r[j]) / np.linalg.norm(r[j])), 1
    idx = [(i, int(np.argmin(np.abs(rt - tt)))) for i, tt in enumerate(t)]
    idx = [(i, j) for i, j in idx if abs(rt[j] - t[i]) <= 1e-9 * max(1.0, abs(t[i]))]
    if not idx:
        raise ValueError("no common times with the reference")
    num_ = sum(float(np.sum((a[i] - r[j]) ** 2)) for i, j in idx)
    den = sum(float(np.sum(r[j] ** 2)) for i, j in idx)
    return math.sqrt(num_ / den), len(idx)


def work_precision_subject(base, swept):
    """The case a work-precision chart is about: the tube's name, outlet and wall stiffness E
    where the case has them (participants.solid.settings.young_modulus); any other case (the 2D
    ones have no E) by its name and the keys its sweep varies."""
    E = get_key(base, "participants.solid.settings.young_modulus")
    if isinstance(E, (int, float)) and not isinstance(E, bool):
        return f"{case_title(base)}, E = {E:g} Pa"
    return f"{case_title(base)}, swept: {', '.join(short(k) for k in swept) or 'nothing'}"


def sweep_points(sweep_dirs, out):
    """(points of every sweep, the first sweep's base case, the PNG path with its folder made)."""
    pts, base = [], None
    for d in sweep_dirs:
        _, b, ps = load_sweep(d)
        base = base or b
        pts += ps
    out = out or os.path.join(sweep_dirs[0], "charts", "work_precision.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    return pts, base, out


def chart_work_precision(sweep_dirs, reference, field="pressure", group="method",
                         label="run.window_size", at="common", out=None):
    pts, base, out = sweep_points(sweep_dirs, out)
    ref_summary = read_summary(reference) or {}
    rows = []
    for p in pts:
        g = str(value_of(p["doc"], group))
        lab = value_of(p["doc"], label)
        err, n = float("nan"), 0
        if p["outcome"] in ("converged", "not-converged"):
            try:
                err, n = relative_error(p["run_dir"], reference, field, at)
            except (OSError, KeyError, ValueError) as e:
                print(f"fsi chart work-precision: {p['run_dir']}: {e}", file=sys.stderr)
        rows.append([g, lab, p["summary"].get("wall_seconds", float("nan")), err, n,
                     point_mark(p), p["summary"].get("mean_iterations", ""), p["run_dir"]])
    groups = sorted({r[0] for r in rows},
                    key=lambda s: (METHOD_ORDER.index(s) if s in METHOD_ORDER else 99, s))
    fig, ax = plt.subplots(figsize=(9.5, 6.5))
    markers = ["o", "s", "D", "^", "v", "P"]
    offsets = [(6, 5), (6, -11), (-44, 5), (-44, -11), (6, 14), (-44, 14)]
    good = [r for r in rows if r[3] == r[3] and r[3] > 0]
    ytop = max([r[3] for r in good], default=1.0) * 2.5
    failed = {}
    lab_short = "dt" if label == "run.window_size" else label
    for gi, g in enumerate(groups):
        rs = sorted([r for r in rows if r[0] == g], key=lambda r: float(r[1]))
        ok = [r for r in rs if r[3] == r[3] and r[3] > 0]
        col = f"C{gi}"
        if ok:
            ax.loglog([r[2] for r in ok], [r[3] for r in ok], marker=markers[gi % 6], color=col,
                      ms=6, lw=1.3, alpha=0.9, label=g)
            for r in ok:
                ax.annotate(f"{r[1]}", (r[2], r[3]), textcoords="offset points",
                            xytext=offsets[gi % 6], fontsize=7, color=col)
        for r in rs:
            if r in ok:
                continue
            if not (r[2] == r[2] and r[2] > 0):
                continue
            ax.scatter([r[2]], [ytop], marker="x", color=col, s=60, zorder=3,
                       label=None if ok else g)
            failed.setdefault((g, r[5]), []).append(str(r[1]))
    if failed:
        ax.text(0.01, 0.01, "\n".join(f"{g}: {o} at {lab_short} {', '.join(v)}"
                                      for (g, o), v in failed.items()),
                transform=ax.transAxes, fontsize=8, va="bottom", ha="left",
                bbox=dict(boxstyle="round", fc="white", ec="#999", alpha=0.9))
    xs_ = [r[2] for r in rows if r[2] == r[2] and r[2] > 0]
    if xs_:
        ax.set_xlim(min(xs_) / 1.5, max(xs_) * 1.5)
    ax.set_xlabel("wall time of the coupled run [s]")
    ax.set_ylabel(f"relative L2 error of {field} [-]" +
                  (" (all common times)" if at == "common" else " (final time)"))
    ref_doc = {}
    try:
        ref_doc = load_toml(os.path.join(reference, "case.toml"))
    except (OSError, tomllib.TOMLDecodeError):
        pass
    ref_txt = (f"reference: {method_of(ref_doc) if ref_doc else '?'} run, dt = "
               f"{get_key(ref_doc, 'run.window_size', '?')} s, "
               f"wall {ref_summary.get('wall_seconds', float('nan')):.3g} s")
    lab = "window size dt [s]" if label == "run.window_size" else label
    swept = sorted({k for p in pts for k in p["values"]})
    ax.set_title(f"Work-precision: {work_precision_subject(base, swept)}; point labels: {lab}\n"
                 f"{ref_txt}; x at the top: diverged or failed", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8.5, loc="upper right")
    fig.tight_layout()
    stem = os.path.splitext(out)[0]
    return [_save(fig, out),
            write_csv(stem + ".csv", [group, label, "wall_seconds", f"relative_error_{field}",
                                      "times_compared", "outcome", "mean_iterations", "run_dir"],
                      [r[:-1] + [os.path.relpath(r[-1], os.path.dirname(os.path.abspath(out)))]
                       for r in rows])]


def seconds_per_simulated_second(summary, seconds=None):
    """`seconds` (default the run's wall seconds) over the flow time it simulated (windows x
    window_size)."""
    span = float(summary.get("windows", 0)) * float(summary.get("window_size", float("nan")))
    if seconds is None:
        seconds = float(summary.get("wall_seconds", float("nan")))
    return seconds / span if span > 0 else float("nan")


def point_cpu(p):
    """CPU seconds fsi sweep recorded for a point (tools/sweep.py `reap`), or None."""
    from sweep import cpu_of
    c = cpu_of(p["run_dir"])
    return c if isinstance(c, float) else None


def periodic_of(run_dir, t0, force, t1=None):
    """fsi_stats.periodic_values of a run, or (None, the reason) when it has none."""
    import fsi_stats
    try:
        values, _ = fsi_stats.periodic_values(pathlib.Path(run_dir), t0, force, t1)
        return values, ""
    except fsi_stats.StatsError as e:
        return None, str(e)


def chart_work_precision_periodic(sweep_dirs, reference, test="FSI3",
                                  quantities=("uy_A_amplitude", "uy_A_frequency", "drag_mean",
                                              "lift_amplitude"),
                                  group="method", label="participants.fluid.settings.grid.spacing",
                                  force="forcing", t0=None, out=None, t1=None):
    """One panel per periodic quantity: its relative error against the reference run (filled,
    solid line) and against the published value (open, dashed) over the CPU (or wall) time per
    simulated second, a line per `group` value, points labelled by `label`. Returns the files written."""
    import fsi_stats
    pts, base, out = sweep_points(sweep_dirs, out)
    ref_vals, why = periodic_of(reference, t0, force, t1)
    if ref_vals is None:
        raise ValueError(f"the reference run {reference} has no periodic values: {why}")
    published, _ = fsi_stats.reference(test)
    unknown = [q for q in quantities if q not in ref_vals]
    if unknown:
        raise ValueError(f"unknown quantity {', '.join(unknown)}; choose from "
                         f"{', '.join(ref_vals)}")
    # The work: CPU seconds of all the point's processes where the sweep recorded them for every
    # point (other jobs on the machine inflate wall times, not these), else wall seconds.
    cpu = {p["run_dir"]: point_cpu(p) for p in pts}
    use_cpu = all(c is not None for c in cpu.values())
    work = "CPU" if use_cpu else "wall"
    rows = []
    for p in pts:
        g, lab = str(value_of(p["doc"], group)), value_of(p["doc"], label)
        cost = seconds_per_simulated_second(p["summary"], cpu[p["run_dir"]] if use_cpu else None)
        vals, why = (periodic_of(p["run_dir"], t0, force, t1) if p["outcome"] == "converged"
                     else (None, p["outcome"]))
        if vals is None:
            print(f"fsi chart work-precision: {p['run_dir']}: {why}", file=sys.stderr)
        for q in quantities:
            v = vals[q] if vals else float("nan")
            pub = published.get(q)
            rows.append([g, lab, q, cost, v, abs(v - ref_vals[q]) / abs(ref_vals[q]),
                         abs(v - pub) / abs(pub) if pub else float("nan"), point_mark(p),
                         p["summary"].get("mean_iterations", ""), p["run_dir"]])
    groups = sorted({r[0] for r in rows},
                    key=lambda s: (METHOD_ORDER.index(s) if s in METHOD_ORDER else 99, s))
    ncol = min(2, len(quantities))
    nrow = math.ceil(len(quantities) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow), squeeze=False)
    for ax, q in zip(axes.flat, quantities):
        for gi, g in enumerate(groups):
            rs = sorted([r for r in rows if r[0] == g and r[2] == q and r[3] == r[3]],
                        key=lambda r: float(r[1]) if r[1] is not None else 0.0)
            col, mk = f"C{gi}", MARKERS[gi % len(MARKERS)]
            ok = [r for r in rs if r[5] == r[5] and r[5] > 0]
            if ok:
                ax.loglog([r[3] for r in ok], [r[5] for r in ok], marker=mk, color=col, lw=1.2,
                          label=f"{g}: against the reference run")
                for r in ok:
                    ax.annotate(f"{r[1]:g}" if isinstance(r[1], float) else str(r[1]),
                                (r[3], r[5]), textcoords="offset points", xytext=(5, 4),
                                fontsize=7, color=col)
            okp = [r for r in rs if r[6] == r[6] and r[6] > 0]
            if okp:
                ax.loglog([r[3] for r in okp], [r[6] for r in okp], marker=mk, color=col,
                          ls="--", lw=1.0, markerfacecolor="none",
                          label=f"{g}: against Turek & Hron")
        ax.set_title(q, fontsize=10)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())  # no crowded labels
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel(f"{work} time per simulated second [s/s]" +
                      (" (all processes)" if use_cpu else ""))
        ax.set_ylabel("relative error [-]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(quantities):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7.5, loc="best")
    ref_doc = {}
    try:
        ref_doc = load_toml(os.path.join(reference, "case.toml"))
    except (OSError, tomllib.TOMLDecodeError):
        pass
    fig.suptitle(f"Work-precision, {test} periodic values ({force} forces): {case_title(base)}; "
                 f"labels: {short(label)}\nreference run: {method_of(ref_doc) if ref_doc else '?'}, "
                 f"{short(label)} = {get_key(ref_doc, label, '?')}; a point equal to it has no "
                 "marker against it (log axes)", fontsize=10)
    fig.tight_layout()
    stem = os.path.splitext(out)[0]
    return [_save(fig, out),
            write_csv(stem + ".csv", [group, label, "quantity", f"{work}_seconds_per_simulated_second",
                                      "value", "relative_error_vs_reference_run",
                                      "relative_error_vs_published", "outcome", "mean_iterations",
                                      "run_dir"],
                      [r[:-1] + [os.path.relpath(r[-1], os.path.dirname(os.path.abspath(out)))]
                       for r in rows])]

#!/usr/bin/python3
"""fsi chart: charts of runs and sweeps, each PNG with the data behind it as CSV beside it.

    fsi chart run RUN_DIR [--reference RUN_DIR] [--out DIR]
    fsi chart sweep SWEEP_DIR [--out DIR]
    fsi chart stability SWEEP_DIR [SWEEP_DIR...] --x KEY --y KEY [--panel KEY|method]
                        [--boundary tube|tube-gs|tube-explicit|none] [--out FILE.png]
    fsi chart work-precision SWEEP_DIR [SWEEP_DIR...] --reference RUN_DIR [--field pressure]
                        [--group KEY|method] [--label KEY] [--at common|final] [--out FILE.png]
                        [--metric trajectory|periodic] [--test FSI2|FSI3] [--quantity Q,...]
                        [--force forcing|stress] [--from T0] [--to T1]
    (the work-precision charts are in chart_work_precision.py)

KEY is a case-file key (e.g. run.window_size, participants.solid.settings.young_modulus); its
value at a sweep point is the case file's, then the sweep's --set, then the point's own value.
`method` names the coupling: "explicit" for an explicit scheme, otherwise the acceleration
("Gauss-Seidel (no acceleration)", "Aitken", "IQN-ILS", ...).

The tube boundaries (docs/tube_stability.md, fixed-pressure outlet, tube law): plain
Gauss-Seidel converges iff c dt / L > 2/pi, c^2 = E h / (2 rho r0), i.e. for
E > E*_GS(dt) = 2 rho r0 (2 L / (pi dt))^2 / h; explicit coupling is stable iff
|lambda_1| < 1/4, i.e. E > E*_explicit = 4 E*_GS.
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

os.environ.setdefault("MPLBACKEND", "Agg")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
from run_history import GROWTH_LIMIT, OUTCOMES, explicit_growth, read_fields  # noqa: E402,F401

# How each outcome is drawn on a stability map. "stable" is a completed explicit run.
STYLE = {
    "stable": dict(marker="o", color="#1a9850", label="stable (explicit: completed, not growing)"),
    "growing": dict(marker="D", color="#d73027",
                    label="unstable (explicit: completed, but growing > 0.5 %/window)"),
    "converged": dict(marker="o", color="#2166ac", label="converged (number: mean iterations)"),
    "not-converged": dict(marker="^", color="#f46d43", label="not converged (max iterations)"),
    "diverged": dict(marker="x", color="#d73027", label="diverged"),
    "failed": dict(marker="s", color="#777777", label="failed (other error)"),
}
METHOD_ORDER = ["explicit", "Gauss-Seidel (no acceleration)", "constant relaxation", "Aitken",
                "IQN-ILS", "IQN-IMVJ"]


# ----------------------------------------------------------------------------- case values
def load_toml(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def parse_value(text):
    """A --set value as the launcher reads it: a TOML value, else a bare string."""
    try:
        return tomllib.loads("v = " + text)["v"]
    except tomllib.TOMLDecodeError:
        return text


def get_key(doc, key, default=None):
    """The value at a dotted case-file key; a number part indexes an array of tables
    (participants.solid.settings.materials.0.density), as `fsi run --set` does."""
    cur = doc
    for part in key.split("."):
        if isinstance(cur, list) and part.isdigit() and int(part) < len(cur):
            cur = cur[int(part)]
            continue
        if not isinstance(cur, dict) or part not in cur:
            return default
        cur = cur[part]
    return cur


def set_key(doc, key, value):
    """Sets a dotted key; a number part indexes an array of tables (as get_key reads it)."""
    parts = key.split(".")
    cur = doc
    for p in parts[:-1]:
        if isinstance(cur, list) and p.isdigit() and int(p) < len(cur):
            cur = cur[int(p)]
        else:
            cur = cur.setdefault(p, {})
    if isinstance(cur, list) and parts[-1].isdigit() and int(parts[-1]) < len(cur):
        cur[int(parts[-1])] = value
    else:
        cur[parts[-1]] = value


def case_file_of(path):
    return os.path.join(path, "case.toml") if os.path.isdir(path) else path


def method_of(doc):
    scheme = str(get_key(doc, "coupling.scheme", ""))
    if "explicit" in scheme:
        return "explicit"
    kind = str(get_key(doc, "coupling.acceleration.kind", "none"))
    name = {"none": "Gauss-Seidel (no acceleration)", "aitken": "Aitken", "iqn-ils": "IQN-ILS",
            "iqn-imvj": "IQN-IMVJ", "constant": "constant relaxation"}.get(kind, kind)
    if scheme.startswith("parallel"):
        name += " (Jacobi)"
    return name


def value_of(doc, key):
    return method_of(doc) if key == "method" else get_key(doc, key)


def short(key):
    return {"run.window_size": "window size dt [s]",
            "participants.solid.settings.young_modulus": "wall stiffness E [Pa]",
            "participants.solid.settings.wall_density": "wall density rho_s [kg/m^3]",
            "participants.solid.settings.materials.0.density": "solid density rho_s [kg/m^3]",
            "method": "coupling"}.get(key, key)


# ----------------------------------------------------------------------------- runs and sweeps
def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_csv(path, header, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(v) for v in r])
    os.replace(tmp, path)
    return path


def fmt(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.10g}"
    return v


def num(text, default=float("nan")):
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


def read_summary(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_coupling(run_dir):
    """coupling.csv as {column: numpy array}; empty dict when there is none."""
    path = os.path.join(run_dir, "coupling.csv")
    if not os.path.exists(path):
        return {}
    rows = read_csv(path)
    if not rows:
        return {}
    return {k: np.array([num(r[k]) for r in rows]) for k in rows[0]}


def outcome_of(summary, run_dir=None):
    """The outcome as tools/sweep.py records it (one of OUTCOMES)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import sweep
    code = 0 if summary and summary.get("status") == "completed" else 1
    return sweep.outcome_of(summary, code, run_dir)


def load_sweep(sweep_dir):
    """The points of a sweep: list of dicts with the effective case, outcome, summary, run dir."""
    with open(os.path.join(sweep_dir, "sweep.json")) as f:
        spec = json.load(f)
    base = load_toml(case_file_of(spec["case"]))
    for s in spec.get("set", []):
        k, v = s.split("=", 1)
        set_key(base, k, parse_value(v))
    results = {}
    rpath = os.path.join(sweep_dir, "results.csv")
    if os.path.exists(rpath):
        results = {r["point"]: r for r in read_csv(rpath)}
    points = []
    for i, p in enumerate(spec["points"]):
        doc = json.loads(json.dumps(base))
        for k, v in p.items():
            set_key(doc, k, parse_value(v))
        run_dir = os.path.join(sweep_dir, "points", f"{i:04d}")
        summary = read_summary(run_dir)
        r = results.get(f"{i:04d}")
        outcome = r["outcome"] if r else outcome_of(summary, run_dir)
        points.append({"index": i, "values": p, "doc": doc, "run_dir": run_dir,
                       "summary": summary or {}, "outcome": outcome})
    return spec, base, points


def case_title(doc):
    name = get_key(doc, "run.name", "case")
    outlet = get_key(doc, "participants.fluid.settings.outlet")
    return f"{name}" + (f", {outlet} outlet" if outlet else "")


# ----------------------------------------------------------------------------- tube closed forms
def tube_parameters(doc):
    """L, r0, h, rho and the outlet of a tube case (docs/tube_stability.md)."""
    L = get_key(doc, "participants.fluid.settings.length",
                get_key(doc, "participants.solid.settings.length"))
    r0 = get_key(doc, "participants.solid.settings.r0")
    h = get_key(doc, "participants.solid.settings.wall_thickness")
    rho = get_key(doc, "participants.solid.settings.fluid_density", 1.0)
    outlet = get_key(doc, "participants.fluid.settings.outlet", "fixed-pressure")
    if None in (L, r0, h):
        raise ValueError("not a tube case: participants.fluid.settings.length, "
                         "participants.solid.settings.r0 and .wall_thickness are needed")
    return float(L), float(r0), float(h), float(rho), outlet


def tube_gs_critical_stiffness(dt, L, r0, h, rho, outlet="fixed-pressure"):
    """E*(dt) above which plain Gauss-Seidel converges: kappa z_1 = 1, kappa = c dt / L,
    c^2 = E h / (2 rho r0); z_1 = pi/2 (fixed-pressure outlet) or pi/4 (non-reflecting, the
    table in docs/tube_stability.md section 4)."""
    z1 = math.pi / 2 if outlet == "fixed-pressure" else math.pi / 4
    c_star = L / (z1 * np.asarray(dt, dtype=float))
    return 2.0 * rho * r0 * c_star ** 2 / h


def tube_explicit_critical_stiffness(dt, L, r0, h, rho, outlet="fixed-pressure"):
    """E* above which explicit coupling is stable: |lambda_1| < 1/4, i.e. 4 E*_GS
    (fixed-pressure outlet only; docs/tube_stability.md section 7)."""
    if outlet != "fixed-pressure":
        raise ValueError("the explicit boundary is derived for a fixed-pressure outlet only")
    return 4.0 * tube_gs_critical_stiffness(dt, L, r0, h, rho, outlet)


def tube_lambda1(doc):
    """Closed-form |lambda_1| of one plain Gauss-Seidel pass for a tube-law case:
    1 / (kappa z_1)^2, kappa = c dt / L; z_1 = pi/2 (fixed pressure) or the root of
    cot z = kappa z in (0, pi/2) (non-reflecting). None when the case is not a tube-law tube."""
    try:
        L, r0, h, rho, outlet = tube_parameters(doc)
        E = float(get_key(doc, "participants.solid.settings.young_modulus"))
        dt = float(get_key(doc, "run.window_size"))
    except (ValueError, TypeError):
        return None
    if get_key(doc, "participants.solid.settings.model", "tube-law") != "tube-law":
        return None
    kappa = math.sqrt(E * h / (2 * rho * r0)) * dt / L
    if outlet == "fixed-pressure":
        z = math.pi / 2
    else:
        lo, hi = 1e-12, math.pi / 2
        for _ in range(200):  # cot z - kappa z falls from +inf to -kappa pi/2
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if math.cos(mid) / math.sin(mid) > kappa * mid else (lo, mid)
        z = 0.5 * (lo + hi)
    return 1.0 / (kappa * z) ** 2


# ----------------------------------------------------------------------------- run charts
def _save(fig, path):
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def chart_run(run_dir, out_dir=None, reference=None):
    """Per-run charts: iterations, residuals, relaxation, amplification and (when the run has
    interface.h5) the monitored quantity against its reference. Returns the files written."""
    out_dir = out_dir or os.path.join(run_dir, "charts")
    os.makedirs(out_dir, exist_ok=True)
    summary = read_summary(run_dir) or {}
    try:
        doc = load_toml(os.path.join(run_dir, "case.toml"))
    except (OSError, tomllib.TOMLDecodeError):
        doc = {}
    title = f"{case_title(doc)}: {summary.get('scheme', '?')}, {method_of(doc) if doc else ''}"
    cp = read_coupling(run_dir)
    written = []
    w = cp.get("window", np.array([]))
    t = cp.get("time", np.array([]))
    empty = len(w) == 0

    def base(ylabel, what):
        fig, ax = plt.subplots(figsize=(8, 4.2))
        ax.set_xlabel("window (time = (window + 1) dt)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{what}\n{title}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        if empty:
            ax.text(0.5, 0.5, "no windows completed (see the run's verdict)", ha="center",
                    va="center", transform=ax.transAxes)
        return fig, ax

    # Iterations per window.
    fig, ax = base("coupling iterations [-]", "Iterations per window")
    if not empty:
        it = cp["iterations"]
        conv = cp.get("converged", np.ones_like(it))
        ax.bar(w[conv > 0], it[conv > 0], color="#2166ac", label="converged")
        if np.any(conv <= 0):
            ax.bar(w[conv <= 0], it[conv <= 0], color="#d73027", label="not converged")
        ax.axhline(np.mean(it), color="k", ls="--", lw=1, label=f"mean {np.mean(it):.2f}")
        ax.legend(fontsize=8)
    written += [_save(fig, os.path.join(out_dir, "iterations.png")),
                write_csv(os.path.join(out_dir, "iterations.csv"),
                          ["window", "time_s", "iterations", "converged"],
                          zip(w, t, cp.get("iterations", []), cp.get("converged", [])))]

    # Final residual of every window, per field, against the convergence limits.
    res_cols = [k for k in cp if k.startswith("residual_")]
    fig, ax = base("residual at the last iteration [-]", "Residual per window (per field)")
    limits = {c.get("field"): c.get("limit") for c in get_key(doc, "coupling.convergence", [])
              if isinstance(c, dict)}
    for i, k in enumerate(res_cols):
        f = k[len("residual_"):]
        vals = np.where(cp[k] > 0, cp[k], np.nan)
        ax.semilogy(w, vals, "o-", ms=3, color=f"C{i}", label=f"{f}")
        if limits.get(f):
            ax.axhline(limits[f], color=f"C{i}", ls=":", lw=1,
                       label=f"{f} limit {limits[f]:g} ({get_key(doc, 'coupling.convergence')[0].get('kind', '')})")
    if res_cols:
        ax.legend(fontsize=8)
    written += [_save(fig, os.path.join(out_dir, "residuals.png")),
                write_csv(os.path.join(out_dir, "residuals.csv"), ["window", "time_s"] + res_cols,
                          zip(w, t, *[cp[k] for k in res_cols]))]

    # Residual histories: every iteration of every window (iterations.csv, by the coupler).
    hist_path = os.path.join(run_dir, "iterations.csv")
    if os.path.exists(hist_path):
        rows = read_csv(hist_path)
        fig, ax = plt.subplots(figsize=(8, 4.2))
        ax.set_xlabel("coupling iteration within the window [-]")
        ax.set_ylabel("relative residual [-]")
        ax.set_title(f"Residual history of every window (colour: window)\n{title}", fontsize=10)
        ax.grid(True, alpha=0.3)
        fields = [k for k in (rows[0] if rows else {}) if k.startswith("residual_")]
        by_window = {}
        for r in rows:
            vals = [num(r[k]) for k in fields]
            vals = [v for v in vals if np.isfinite(v) and v > 0]
            by_window.setdefault(int(num(r["window"])), []).append(max(vals) if vals else np.nan)
        cmap = matplotlib.colormaps["viridis"]
        n = max(1, len(by_window) - 1)
        for i, (win, hist) in enumerate(sorted(by_window.items())):
            ax.semilogy(range(len(hist)), hist, "-", lw=0.8, alpha=0.6, color=cmap(i / n))
        for f, lim in limits.items():
            if lim:
                ax.axhline(lim, color="k", ls=":", lw=1, label=f"{f} limit {lim:g}")
        if limits:
            ax.legend(fontsize=8)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        written += [_save(fig, os.path.join(out_dir, "residual_histories.png")),
                    write_csv(os.path.join(out_dir, "residual_histories.csv"),
                              ["window", "iteration", "largest_relative_residual"],
                              [(win, k, v) for win, h in sorted(by_window.items())
                               for k, v in enumerate(h)])]

    # Relaxation factor (Aitken / constant) and quasi-Newton columns.
    fig, ax = base("relaxation factor omega [-]", "Relaxation factor and quasi-Newton columns")
    if not empty:
        rel = cp.get("relaxation", np.full_like(w, np.nan))
        if np.any(np.isfinite(rel)):
            ax.plot(w, rel, "o-", ms=3, color="C0", label="relaxation (last iteration)")
            ax.legend(loc="upper left", fontsize=8)
        else:
            ax.text(0.02, 0.95, "no relaxation factor recorded (quasi-Newton or explicit)",
                    transform=ax.transAxes, va="top", fontsize=8)
            ax.set_yticks([])
        if "columns" in cp and np.nanmax(cp["columns"]) > 0:
            ax2 = ax.twinx()
            ax2.plot(w, cp["columns"], "s-", ms=3, color="C1", label="IQN columns")
            ax2.set_ylabel("quasi-Newton columns [-]")
            ax2.legend(loc="upper right", fontsize=8)
    written += [_save(fig, os.path.join(out_dir, "relaxation.png")),
                write_csv(os.path.join(out_dir, "relaxation.csv"),
                          ["window", "time_s", "relaxation", "columns"],
                          zip(w, t, cp.get("relaxation", []), cp.get("columns", [])))]

    # Estimated amplification factor.
    fig, ax = base("estimated amplification |lambda| [-]", "Estimated amplification of one coupling pass")
    if not empty:
        ax.plot(w, cp["amplification"], "o-", ms=3, label="estimated |lambda| (coupler)")
        ax.axhline(1.0, color="k", ls="--", lw=1, label="1: plain Gauss-Seidel limit")
        ax.axhline(0.25, color="k", ls=":", lw=1, label="1/4: explicit limit (tube)")
        lam = tube_lambda1(doc)
        if lam:
            ax.axhline(lam, color="C2", ls="-.", lw=1.2,
                       label=f"closed form |lambda_1| = {lam:.4g} (docs/tube_stability.md)")
        if summary.get("probe_amplification"):
            ax.axhline(summary["probe_amplification"], color="C3", lw=1,
                       label=f"stability probe {summary['probe_amplification']:.3g}")
        if np.nanmax(cp["amplification"]) > 20:
            ax.set_yscale("log")
        ax.legend(fontsize=8)
    written += [_save(fig, os.path.join(out_dir, "amplification.png")),
                write_csv(os.path.join(out_dir, "amplification.csv"),
                          ["window", "time_s", "amplification"],
                          zip(w, t, cp.get("amplification", [])))]

    written += chart_monitored(run_dir, out_dir, doc, title, reference)
    return written


PUBLISHED = {  # ../shared/reference/elastic_tube_1d.toml, converged serial-implicit run
    "elastic_tube_1d": {"field": "pressure", "x": 5.0, "t": 1.0, "value": -222.85,
                        "source": "shared/reference/elastic_tube_1d.toml (p(x=5, t=1), converged)",
                        "requires": {"participants.fluid.settings.outlet": "non-reflecting",
                                     "participants.solid.settings.young_modulus": 1e4,
                                     "run.window_size": 0.01}},
}


def published_reference(doc):
    ref = PUBLISHED.get(get_key(doc, "run.name", ""))
    if not ref:
        return None
    for k, v in ref["requires"].items():
        got = get_key(doc, k)
        if got != v and not (isinstance(v, float) and isinstance(got, (int, float))
                             and abs(got - v) <= 1e-9 * abs(v)):
            return None
    return ref


def monitor_point(run_dir):
    """The monitored quantity: the first exchanged field at the mesh point nearest mid-length."""
    times, fields, meshes = read_fields(run_dir)
    name = "pressure" if "pressure" in fields else sorted(fields)[0]
    mesh = next(iter(meshes.values()), None)
    x = mesh[:, 0] if mesh is not None and len(mesh) == fields[name].shape[1] else \
        np.arange(fields[name].shape[1], dtype=float)
    return times, fields, name, x


def chart_monitored(run_dir, out_dir, doc, title, reference=None):
    """The monitored field at mid-length over time, against a reference run and, where the
    case is the published set, the published value."""
    if not os.path.exists(os.path.join(run_dir, "interface.h5")):
        return []
    try:
        times, fields, name, x = monitor_point(run_dir)
    except (OSError, KeyError, StopIteration, IndexError):
        return []
    pub = published_reference(doc)
    x0 = pub["x"] if pub else 0.5 * (x.min() + x.max())
    j = int(np.argmin(np.abs(x - x0)))
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(times, fields[name][:, j], "-", label=f"this run, x = {x[j]:.3g} m")
    rows = [(tt, v, "", "") for tt, v in zip(times, fields[name][:, j])]
    if reference:
        rt, rf, _, rx = monitor_point(reference)
        jr = int(np.argmin(np.abs(rx - x[j])))
        ax.plot(rt, rf[name][:, jr], "--", label=f"reference run {os.path.basename(reference.rstrip('/'))}")
        interp = np.interp(times, rt, rf[name][:, jr])
        rows = [(tt, v, r, "") for tt, v, r in zip(times, fields[name][:, j], interp)]
    if pub:
        ax.plot([pub["t"]], [pub["value"]], "k*", ms=12, label=f"published {pub['value']:g}")
        rows.append((pub["t"], "", "", pub["value"]))
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"{name}" + (" [m^2/s^2, kinematic]" if name == "pressure" else
                                " [m^2]" if name == "area" else ""))
    ax.set_title(f"Monitored: {name} at x = {x[j]:.3g} m against references\n{title}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return [_save(fig, os.path.join(out_dir, "monitored.png")),
            write_csv(os.path.join(out_dir, "monitored.csv"),
                      ["time_s", f"{name}_at_x", f"reference_run_{name}", f"published_{name}"], rows)]


# ----------------------------------------------------------------------------- sweep overview
def chart_sweep(sweep_dir, out_dir=None):
    """Outcome counts per value of each swept key (any sweep)."""
    out_dir = out_dir or os.path.join(sweep_dir, "charts")
    os.makedirs(out_dir, exist_ok=True)
    spec, base, points = load_sweep(sweep_dir)
    keys = list(spec["vary"].keys())
    rows = []
    fig, axes = plt.subplots(len(keys), 1, figsize=(9, 2.8 * len(keys) + 0.8), squeeze=False)
    for ax, key in zip(axes[:, 0], keys):
        vals = spec["vary"][key]
        counts = {o: [sum(1 for p in points if p["values"].get(key) == v and p["outcome"] == o)
                      for v in vals] for o in OUTCOMES}
        bottom = np.zeros(len(vals))
        for o in OUTCOMES:
            ax.bar(range(len(vals)), counts[o], bottom=bottom, color=STYLE[o]["color"], label=o)
            bottom += counts[o]
        ax.set_xticks(range(len(vals)))
        ax.set_xticklabels(vals, rotation=30, fontsize=8)
        ax.set_xlabel(short(key))
        ax.set_ylabel("points [-]")
        for i, v in enumerate(vals):
            rows.append([key, v] + [counts[o][i] for o in OUTCOMES])
    axes[0, 0].legend(fontsize=8, ncol=4)
    fig.suptitle(f"Sweep outcomes: {case_title(base)} ({len(points)} points)", fontsize=10)
    fig.tight_layout()
    return [_save(fig, os.path.join(out_dir, "sweep.png")),
            write_csv(os.path.join(out_dir, "sweep.csv"), ["key", "value"] + list(OUTCOMES), rows)]


# ----------------------------------------------------------------------------- stability map
def point_mark(p):
    """stable | growing | converged | not-converged | diverged | failed for one point."""
    o = p["outcome"]
    # Sweeps since classify explicit runs themselves (stable / growing); older sweeps
    # recorded them as "converged", so the growth is computed here for those.
    if o == "converged" and method_of(p["doc"]) == "explicit":
        if "growth" not in p:
            p["growth"] = explicit_growth(p["run_dir"])
        return "growing" if p["growth"] > GROWTH_LIMIT else "stable"
    return o


def chart_stability(sweep_dirs, xkey, ykey, panel="method", boundary="tube", out=None):
    pts, base = [], None
    for d in sweep_dirs:
        _, b, ps = load_sweep(d)
        base = base or b
        pts += ps
    if not pts:
        raise SystemExit("fsi chart stability: no points")
    out = out or os.path.join(sweep_dirs[0], "charts", "stability.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    stem = os.path.splitext(out)[0]
    panels = sorted({str(value_of(p["doc"], panel)) for p in pts} if panel else {""},
                    key=lambda s: (METHOD_ORDER.index(s) if s in METHOD_ORDER else 99, s))
    tube = None
    if boundary != "none":
        try:
            tube = tube_parameters(base)
        except ValueError as e:
            print(f"fsi chart stability: no boundary drawn: {e}", file=sys.stderr)
    xs = np.array([float(value_of(p["doc"], xkey)) for p in pts])
    ys = np.array([float(value_of(p["doc"], ykey)) for p in pts])
    logx = xs.min() > 0 and xs.max() / xs.min() > 5
    logy = ys.min() > 0 and ys.max() / ys.min() > 5
    ncol = 2 if len(panels) > 1 else 1
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(7.5 * ncol, 5.6 * nrow + 1.4), squeeze=False,
                             sharex=True, sharey=True)
    # The curves: only for x = window size and y = wall stiffness (the closed forms' variables).
    curves = []
    want_gs = boundary in ("tube", "tube-gs")
    want_ex = boundary in ("tube", "tube-explicit")
    if tube and xkey == "run.window_size" and ykey == "participants.solid.settings.young_modulus":
        L, r0, h, rho, outlet = tube
        dts = np.geomspace(xs.min() / 1.3, xs.max() * 1.3, 200)
        if want_gs:
            curves.append(("gs", dts, tube_gs_critical_stiffness(dts, *tube),
                           "derived plain Gauss-Seidel boundary E*(dt) = 2 rho r0 (L/(z1 dt))^2 / h, "
                           f"z1 = {'pi/2' if outlet == 'fixed-pressure' else 'pi/4'}"))
        if want_ex:
            try:
                curves.append(("explicit", dts, tube_explicit_critical_stiffness(dts, *tube),
                               "derived explicit boundary 4 E* (|lambda_1| = 1/4)"))
            except ValueError as e:
                print(f"fsi chart stability: {e}", file=sys.stderr)
    elif tube and boundary != "none":
        print("fsi chart stability: the tube boundary is drawn for --x run.window_size --y "
              "participants.solid.settings.young_modulus only", file=sys.stderr)
    rows, brows, used = [], [], set()
    for ax, name in zip(axes.flat, panels):
        sel = [i for i, p in enumerate(pts) if not panel or str(value_of(p["doc"], panel)) == name]
        for i in sel:
            p = pts[i]
            m = point_mark(p)
            st = STYLE[m]
            ax.scatter([xs[i]], [ys[i]], marker=st["marker"], color=st["color"], s=30, zorder=3,
                       facecolors="none" if m in ("not-converged", "growing") else None)
            used.add(m)
            mi = p["summary"].get("mean_iterations", "")
            if m == "converged" and mi != "":
                v = float(mi)
                ax.annotate(f"{v:.0f}" if v >= 9.5 else f"{v:.1f}", (xs[i], ys[i]),
                            textcoords="offset points", xytext=(0, 4.5), ha="center",
                            fontsize=6.5, color="#08306b")
            gs = float(tube_gs_critical_stiffness(xs[i], *tube)) if tube else float("nan")
            rows.append([name, xs[i], ys[i], m, mi, p["summary"].get("max_iterations_in_a_window", ""),
                         p["summary"].get("windows", ""), p["summary"].get("wall_seconds", ""),
                         p.get("growth", ""), gs, 4 * gs, p["run_dir"]])
        for kind, dts, es, label in curves:
            ax.plot(dts, es, "-" if kind == "gs" else "--", color="k" if kind == "gs" else "#7b3294",
                    lw=1.6 if kind == "gs" else 1.3, zorder=2)
        # Measured boundary per x: between the largest unstable y and the smallest stable y above
        # it (stable: the iteration did not diverge, or the explicit run did not grow).
        for xv in sorted(set(xs[sel])):
            col = sorted((ys[i], point_mark(pts[i])) for i in sel if xs[i] == xv)
            good = [m in ("stable", "converged", "not-converged") for _, m in col]
            lo = hi = float("nan")
            for k in range(len(col)):
                if all(good[k:]) and (k == 0 or not good[k - 1]):
                    hi = col[k][0]
                    lo = col[k - 1][0] if k > 0 else float("nan")
                    break
            if tube:
                gs = float(tube_gs_critical_stiffness(xv, *tube))
                # The closed forms hold for explicit and plain Gauss-Seidel only.
                derived = (4 * gs if name == "explicit" else
                           gs if name.startswith("Gauss-Seidel (no") else float("nan"))
            else:
                derived = float("nan")
            inside = ("yes" if lo == lo and hi == hi and lo <= derived <= hi else
                      "" if derived != derived else
                      "below the points" if lo != lo and hi == hi and derived <= hi else "no")
            brows.append([name, xv, lo, hi, derived, inside])
        ax.set_title(name or "all points", fontsize=11)
        if logx:
            ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ux = sorted(set(xs))
        if len(ux) <= 12:
            ax.set_xticks(ux)
            ax.set_xticklabels([f"{v:.3g}" for v in ux], rotation=35, fontsize=8)
            ax.minorticks_off() if not logy else ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlim(xs.min() / 1.25, xs.max() * 1.25)
        ax.set_ylim(ys.min() / 1.6, ys.max() * 1.6)
        ax.grid(True, which="both", alpha=0.25)
    for ax in axes[-1, :]:
        ax.set_xlabel(short(xkey))
    for ax in axes[:, 0]:
        ax.set_ylabel(short(ykey))
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    sub = ""
    if tube:
        L, r0, h, rho, outlet = tube
        sub = f" (L = {L:g} m, r0 = {r0:.4g} m, h = {h:g} m, rho = {rho:g})"
    fig.suptitle(f"Stability map: {case_title(base)}{sub}", fontsize=12)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], ls="none", marker=STYLE[m]["marker"], color=STYLE[m]["color"],
                      markerfacecolor="none" if m in ("not-converged", "growing") else STYLE[m]["color"],
                      label=STYLE[m]["label"]) for m in STYLE if m in used]
    handles += [Line2D([], [], ls="-" if k == "gs" else "--", color="k" if k == "gs" else "#7b3294",
                       label=lab) for k, _, _, lab in curves]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.tight_layout(rect=(0, 0.07 if handles else 0, 1, 1))
    written = [_save(fig, out)]
    written.append(write_csv(stem + ".csv",
                             [panel or "panel", xkey, ykey, "mark", "mean_iterations",
                              "max_iterations", "windows", "wall_seconds",
                              "explicit_growth_per_window", "derived_E_gs", "derived_E_explicit", "run_dir"],
                             [r[:-1] + [os.path.relpath(r[-1], os.path.dirname(os.path.abspath(out)))]
                              for r in rows]))
    written.append(write_csv(stem + "_boundary.csv",
                             [panel or "panel", xkey, "largest_unstable_below_stable",
                              "smallest_stable", "derived", "derived_inside_measured_bracket"],
                             brows))
    if curves:
        written.append(write_csv(stem + "_curves.csv", [xkey] + [f"derived_{k}" for k, *_ in curves],
                                 zip(curves[0][1], *[c[2] for c in curves])))
    return written


# ----------------------------------------------------------------------------- command line
def fluid2d_faces(f, nx, ny, size):
    """Face coordinates (x: nx + 1, y: ny + 1 values) of a partita-fluid2d field file `f` (open
    h5py file): a stretched grid stores them (x_faces, y_faces); files without them, or with
    sizes that do not fit the cell-centred fields, get a uniform grid over `size` [lx, ly]."""
    xf = np.ravel(f["x_faces"][...]) if "x_faces" in f else None
    yf = np.ravel(f["y_faces"][...]) if "y_faces" in f else None
    if xf is None or yf is None or xf.size != nx + 1 or yf.size != ny + 1:
        xf, yf = np.linspace(0.0, size[0], nx + 1), np.linspace(0.0, size[1], ny + 1)
    return xf, yf


def chart_fluid2d(out_dir, charts_dir=None):
    """Output folder of partita-fluid2d: force histories against the case's [reference] and the
    vorticity of the last field file. Returns the files written."""
    import glob
    import h5py
    charts_dir = charts_dir or os.path.join(out_dir, "charts")
    os.makedirs(charts_dir, exist_ok=True)
    summary = load_toml(os.path.join(out_dir, "summary.toml"))
    case = load_toml(summary["case"]) if os.path.exists(summary.get("case", "")) else {}
    ref = case.get("reference", {})
    name = os.path.basename(os.path.dirname(summary.get("case", out_dir)))
    rows = read_csv(os.path.join(out_dir, "forces.csv"))
    t = np.array([num(r["time"]) for r in rows])
    written = []
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, key, unit in ((axes[0], "drag", "N/m"), (axes[1], "lift", "N/m")):
        ax.plot(t, [num(r[key]) for r in rows], color="C0", label=f"{key}, {summary.get('cells')}")
        if key in ref:
            ax.axhline(ref[key], color="k", ls="--", lw=1,
                       label=f"reference {ref[key]:g} ({ref.get('source', '')[:40]})")
        ax.set_ylabel(f"{key} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(f"{name}: forces on the body, h = {summary.get('h')} m", fontsize=10)
    written += [_save(fig, os.path.join(charts_dir, "forces.png")),
                write_csv(os.path.join(charts_dir, "forces.csv"), ["time_s", "drag", "lift"],
                          [(r["time"], r["drag"], r["lift"]) for r in rows])]
    fields = sorted(glob.glob(os.path.join(out_dir, "fields_*.h5")))
    if fields:
        with h5py.File(fields[-1], "r") as f:
            w = np.asarray(f["vorticity"][...])
            ny, nx = w.shape
            xf, yf = fluid2d_faces(f, nx, ny, case.get("grid", {}).get("size", [nx, ny]))
        lx, ly = xf[-1] - xf[0], yf[-1] - yf[0]
        fig, ax = plt.subplots(figsize=(10, 10 * ly / lx + 1.2))
        lim = np.nanpercentile(np.abs(w), 99) or 1.0
        im = ax.pcolormesh(xf, yf, w, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="flat")
        ax.set_aspect("equal")
        fig.colorbar(im, ax=ax, orientation="horizontal", label="vorticity [1/s]", shrink=0.6,
                     pad=0.3)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{name}: vorticity at t = {summary.get('time', 0):.3g} s "
                     f"({os.path.basename(fields[-1])})", fontsize=10)
        written.append(_save(fig, os.path.join(charts_dir, "vorticity.png")))
        np.savetxt(os.path.join(charts_dir, "vorticity.csv"), w, delimiter=",",
                   header=f"vorticity [1/s], {ny} rows (y) x {nx} columns (x), domain {lx} x {ly} m")
        written.append(os.path.join(charts_dir, "vorticity.csv"))
    return written


def main(argv):
    ap = argparse.ArgumentParser(prog="fsi chart", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    a = sub.add_parser("run", help="charts of one run folder")
    a.add_argument("run_dir")
    a.add_argument("--reference", help="a run folder to compare the monitored quantity with")
    a.add_argument("--out", help="folder (default RUN_DIR/charts)")
    a = sub.add_parser("sweep", help="outcomes of a sweep")
    a.add_argument("sweep_dir")
    a.add_argument("--out", help="folder (default SWEEP_DIR/charts)")
    a = sub.add_parser("stability", help="stability map of one or more sweeps")
    a.add_argument("sweep_dirs", nargs="+")
    a.add_argument("--x", required=True)
    a.add_argument("--y", required=True)
    a.add_argument("--panel", default="method", help="key (or `method`) with one panel per value")
    a.add_argument("--boundary", default="tube",
                   choices=["tube", "tube-gs", "tube-explicit", "none"])
    a.add_argument("--out", help="PNG file (default SWEEP_DIR/charts/stability.png)")
    a = sub.add_parser("fluid2d", help="forces and vorticity of a partita-fluid2d output")
    a.add_argument("out_dir")
    a.add_argument("--out", help="folder (default OUT_DIR/charts)")
    a = sub.add_parser("work-precision", help="error against wall time")
    a.add_argument("sweep_dirs", nargs="+")
    a.add_argument("--reference", required=True, help="run folder of a fine reference run")
    a.add_argument("--field", default="pressure")
    a.add_argument("--group", default="method")
    a.add_argument("--label", default="run.window_size")
    a.add_argument("--at", default="common", choices=["common", "final"])
    a.add_argument("--metric", default="trajectory", choices=["trajectory", "periodic"],
                   help="trajectory: L2 error of --field in time; periodic: Turek-Hron values")
    a.add_argument("--test", default="FSI3", choices=["FSI2", "FSI3"])
    a.add_argument("--quantity", default="uy_A_amplitude,uy_A_frequency,drag_mean,lift_amplitude",
                   help="periodic quantities of tools/fsi_stats.py, comma-separated")
    a.add_argument("--force", default="forcing", choices=["forcing", "stress"])
    a.add_argument("--from", dest="t0", type=float, default=None,
                   help="periodic: measure from this time (default: each run's second half)")
    a.add_argument("--to", dest="t1", type=float, default=None,
                   help="periodic: only the periods that end by this time")
    a.add_argument("--out", help="PNG file (default SWEEP_DIR/charts/work_precision.png)")
    args = ap.parse_args(argv)
    if args.what == "run":
        files = chart_run(args.run_dir, args.out, args.reference)
    elif args.what == "sweep":
        files = chart_sweep(args.sweep_dir, args.out)
    elif args.what == "fluid2d":
        files = chart_fluid2d(args.out_dir, args.out)
    elif args.what == "stability":
        files = chart_stability(args.sweep_dirs, args.x, args.y,
                                None if args.panel in ("", "none") else args.panel,
                                args.boundary, args.out)
    elif args.metric == "periodic":
        from chart_work_precision import chart_work_precision_periodic
        files = chart_work_precision_periodic(args.sweep_dirs, args.reference, args.test,
                                              args.quantity.split(","), args.group, args.label,
                                              args.force, args.t0, args.out, args.t1)
    else:
        from chart_work_precision import chart_work_precision
        files = chart_work_precision(args.sweep_dirs, args.reference, args.field, args.group,
                                     args.label, args.at, args.out)
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

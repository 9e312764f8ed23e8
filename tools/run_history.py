"""What a finished run folder says about its interface history; shared by sweep.py and chart.py.

Kept free of matplotlib so that `fsi sweep` can classify its points without loading it.
"""
import os

import numpy as np

# Outcomes of a sweep point. Explicit schemes do not iterate, so "converged" does not apply to
# them: a completed explicit run is "stable" or "growing" (its interface history still grows
# by more than GROWTH_LIMIT per window: unstable, only not yet blown up).
OUTCOMES = ("converged", "stable", "growing", "not-converged", "diverged", "failed")
GROWTH_LIMIT = 1.005  # per window: above it a completed explicit run counts as unstable


def read_fields(run_dir):
    """interface.h5: (times, {field: windows x values}, {mesh: coordinates})."""
    import h5py
    path = os.path.join(run_dir, "interface.h5")
    with h5py.File(path, "r") as f:
        times = np.asarray(f["time"][...]).reshape(-1)
        fields = {k: np.asarray(v[...]) for k, v in f["fields"].items()}
        meshes = {k: np.asarray(v[...]) for k, v in f["mesh"].items()} if "mesh" in f else {}
    n = min([len(times)] + [len(v) for v in fields.values()])
    return times[:n], {k: v[:n] for k, v in fields.items()}, meshes


def explicit_growth(run_dir, last=20):
    """Growth per window of ||d^n||, d^n the window-to-window second difference of the first
    exchanged field, over the last `last` windows: below 1 (or d decayed to round-off) for a
    stable explicit run that relaxes after a kick, above 1 for the growing sign-flip mode of an
    unstable one that has not yet left the tube law's range. Meant for runs without periodic
    forcing (a forced run's d does not decay). NaN when the run is shorter than last + 3."""
    try:
        _, fields, _ = read_fields(run_dir)
    except (OSError, KeyError):
        return float("nan")
    f = fields["pressure"] if "pressure" in fields else fields[sorted(fields)[0]]
    if len(f) < last + 3:
        return float("nan")
    d = np.linalg.norm(f[2:] - 2 * f[1:-1] + f[:-2], axis=1)
    if not np.all(np.isfinite(d)):
        return float("inf")
    if d[-1] <= 1e-9 * max(np.max(d), 1e-300):
        return 0.0  # decayed to round-off
    a, b = np.mean(d[-last - 3:-last]), np.mean(d[-3:])
    return float((b / a) ** (1.0 / last)) if a > 0 else float("inf")

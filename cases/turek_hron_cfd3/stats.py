#!/usr/bin/python3
"""Periodic statistics of a CFD3 run's forces.csv against the case's reference values.

    /usr/bin/python3 cases/turek_hron_cfd3/stats.py OUT_DIR [--from T0] [--case CASE.toml]

Takes the lift history of OUT_DIR/forces.csv from T0 (default: the second half of the run),
finds the upward crossings of the lift's mid-value over the window (linear interpolation between
rows; a drift, measured by the lift's averages over whole periods, is taken off first) and keeps
the whole periods between the first and last crossing. Frequency: of the last whole period, and periods / (t_last - t_first)
as the average; an FFT peak of the same window (Hann, zero-padded x16) is printed as a check.
Mean and amplitude follow the reference's definition, (max+min)/2 and (max-min)/2, over the
last whole period, and averaged over all whole periods in the window ("avg"). Reference values:
the `[reference]` table of CASE.toml (default: case.toml beside this script), which gives
Turek & Hron 2006's CFD3 values with their source.
--sampled DT also reads the lift as a run with time steps of DT would: sampled at t0 + k DT
for 200 phases t0 within one step, lift maxima at samples (above both neighbours), the period
as the spacing of maxima N = 1, 2, 4 periods apart in whole steps divided by N; it prints how
often each value comes out. With DT = 0.005 s (the reference's step) this shows what the
reference's 4.3956 Hz = 1/(45.5 DT) can resolve (BENCHMARKS.md, CFD3).
Exit status 0, or 2 with a message naming what is wrong (no forces.csv, non-finite or missing
columns, no whole lift period in the window, reference values missing from the case).
"""
import argparse
import csv
import pathlib
import sys
import tomllib

import numpy as np

QUANTITIES = ("drag_mean", "drag_amplitude", "lift_mean", "lift_amplitude", "lift_frequency")
CASE_KEYS = {"drag_mean": "drag", "lift_mean": "lift"}  # the program's own names of the means


def fail(msg):
    print(f"stats.py: {msg}", file=sys.stderr)
    sys.exit(2)


def reference(case):
    try:
        ref = tomllib.loads(case.read_text()).get("reference", {})
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"cannot read the reference values of {case}: {e}")
    out = {}
    for q in QUANTITIES:
        key = CASE_KEYS.get(q, q)
        if not isinstance(ref.get(key), (int, float)):
            fail(f"{case} has no number `[reference] {key}` ({q}); give the case whose "
                 "[reference] lists drag, drag_amplitude, lift, lift_amplitude, lift_frequency")
        out[q] = float(ref[key])
    return out, ref.get("source", "(no source given)")


def read_forces(out):
    path = out / "forces.csv"
    if not path.is_file():
        fail(f"no file {path}: OUT_DIR is the --output folder of a partita-fluid2d run")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in ("time", "drag", "lift") if c not in (reader.fieldnames or [])]
        if missing:
            fail(f"{path} has no column {', '.join(missing)} (header: {reader.fieldnames})")
        # A run still writing may end in a cut row: it is left out.
        rows = [r for r in reader if None not in r.values() and "" not in r.values()]
    try:
        cols = [np.array([float(r[c]) for r in rows]) for c in ("time", "drag", "lift")]
    except ValueError as e:
        fail(f"{path}: a value is not a number ({e})")
    for name, c in zip(("time", "drag", "lift"), cols):
        if not np.all(np.isfinite(c)):
            k = int(np.argmin(np.isfinite(c)))
            fail(f"{path}: {name} is not finite in data row {k + 1} (t = {cols[0][k]:g} s)")
    return cols


def crossings(t, s, band=0.0):
    """Upward zero crossings of s, linearly interpolated. With band > 0, a crossing counts only
    once s has been below -band since the last one (hysteresis: a wiggle of the restart
    transient or of round-off near zero is not a period)."""
    up = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    if band > 0.0:
        below = np.nonzero(s < -band)[0]
        kept, last = [], -1
        for k in up:
            j = np.searchsorted(below, last + 1)  # first sample below -band after the last one
            if j < len(below) and below[j] <= k:
                kept.append(k)
                last = k
        up = np.array(kept, dtype=int)
    return t[up] - s[up] * (t[up + 1] - t[up]) / (s[up + 1] - s[up])


def periodic_stats(t, drag, lift):
    """Per-period means and amplitudes, last-period and average frequency, FFT peak."""
    # Upward crossings of the lift's mid-value. A linear trend fitted over the window is not
    # taken off first: over a window that ends inside a period it tilts the level line and
    # moves the crossings (a 1-2 % frequency error over 4 periods; 1.7 % over 1.3 periods).
    band = 0.1 * (lift.max() - lift.min())  # hysteresis: a fifth of the half swing
    cross = crossings(t, lift - 0.5 * (lift.max() + lift.min()), band)
    if len(cross) < 2:
        return None
    # A drift d of the lift moves each crossing of a level line by d T / (A omega) a period
    # (0.17 % of the frequency for d = 20 N/m/s here). The drift is measured by the time
    # averages over whole periods (constant for a periodic signal, whatever its shape; a
    # least-squares line through a sine is not flat even over whole periods) and taken off
    # before the crossings are found again.
    drift = 0.0
    if len(cross) >= 3:
        mids, means = [], []
        for a, b in zip(cross[:-1], cross[1:]):
            tt = np.concatenate(([a], t[(t > a) & (t < b)], [b]))
            ll = np.interp(tt, t, lift)
            means.append(np.sum(0.5 * (ll[1:] + ll[:-1]) * np.diff(tt)) / (b - a))
            mids.append(0.5 * (a + b))
        drift = np.polyfit(mids, means, 1)[0]
    level = lift - drift * (t - t[0])  # the lift without its drift
    if drift != 0.0:
        again = crossings(t, level - 0.5 * (level.max() + level.min()), band)
        if len(again) >= 2:
            cross = again

    def per_period(x):
        vals = []
        for a, b in zip(cross[:-1], cross[1:]):
            m = (t >= a) & (t < b)
            vals.append(((x[m].max() + x[m].min()) / 2, (x[m].max() - x[m].min()) / 2))
        return np.array(vals)

    pd_, pl = per_period(drag), per_period(lift)
    # FFT check on the whole periods (uniform resampling: rows are at varying dt)
    m = (t >= cross[0]) & (t <= cross[-1])
    n = 4096
    tu = np.linspace(cross[0], cross[-1], n, endpoint=False)
    lu = np.interp(tu, t[m], level[m])
    spec = np.abs(np.fft.rfft((lu - lu.mean()) * np.hanning(n), 16 * n))
    periods = len(cross) - 1
    return dict(
        cross=cross,
        last={"drag_mean": pd_[-1, 0], "drag_amplitude": pd_[-1, 1], "lift_mean": pl[-1, 0],
              "lift_amplitude": pl[-1, 1], "lift_frequency": 1.0 / (cross[-1] - cross[-2])},
        avg={"drag_mean": pd_[:, 0].mean(), "drag_amplitude": pd_[:, 1].mean(),
             "lift_mean": pl[:, 0].mean(), "lift_amplitude": pl[:, 1].mean(),
             "lift_frequency": periods / (cross[-1] - cross[0])},
        lift_amplitudes=pl[:, 1],
        frequencies=1.0 / np.diff(cross),
        fft=np.fft.rfftfreq(16 * n, tu[1] - tu[0])[np.argmax(spec)],
        drift=drift)


def sampled_periods(t, lift, dt, periods, phases=200):
    """{steps per period: share} of the lift's maxima read at samples t0 + k dt (t0 over
    `phases` offsets within one step), from maxima `periods` apart."""
    counts = {}
    half = 0.5 * (lift.max() + lift.min())
    for t0 in t[0] + dt * np.arange(phases) / phases:
        ts = np.arange(t0, t[-1], dt)
        ls = np.interp(ts, t, lift)
        k = np.nonzero((ls[1:-1] > ls[:-2]) & (ls[1:-1] >= ls[2:]) & (ls[1:-1] > half))[0] + 1
        for a, b in zip(k[:-periods], k[periods:]):
            steps = round((b - a) / periods, 6)
            counts[steps] = counts.get(steps, 0) + 1
    total = sum(counts.values())
    return {s: n / total for s, n in sorted(counts.items())} if total else {}


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n\n", 2)[2])
    p.add_argument("out_dir", metavar="OUT_DIR", type=pathlib.Path,
                   help="the --output folder of a partita-fluid2d run (holds forces.csv)")
    p.add_argument("--from", dest="t0", type=float, metavar="T0",
                   help="start of the window in s (default: the second half of the run)")
    p.add_argument("--case", type=pathlib.Path,
                   default=pathlib.Path(__file__).resolve().parent / "case.toml",
                   help="the case file whose [reference] gives the values (default: %(default)s)")
    p.add_argument("--sampled", type=float, metavar="DT",
                   help="also print the frequency as read from lift maxima at time steps of DT s")
    a = p.parse_args(argv[1:])
    ref, source = reference(a.case)
    t, drag, lift = read_forces(a.out_dir)
    if len(t) < 3:
        fail(f"{a.out_dir / 'forces.csv'} has {len(t)} rows: too few for a period")
    t0 = 0.5 * (t[0] + t[-1]) if a.t0 is None else a.t0  # the second half, also of a continued run
    w = t >= t0
    if w.sum() < 3:
        fail(f"--from {t0:g}: the run ends at t = {t[-1]:g} s; choose an earlier T0")
    t, drag, lift = t[w], drag[w], lift[w]
    st = periodic_stats(t, drag, lift)
    if st is None:
        fail(f"no whole lift period after t = {t0:g} s (lift {lift.min():.4g}..{lift.max():.4g} "
             "N/m): fewer than two upward crossings of its mid-value, each after a swing below "
             "it; a steady lift, or a window shorter than about 1.5 periods: run longer or "
             "choose an earlier --from")
    cross = st["cross"]
    period = 1.0 / st["avg"]["lift_frequency"]
    if a.sampled is not None and not (0.0 < a.sampled <= period / 8):
        fail(f"--sampled {a.sampled:g}: the step must be positive and at most an eighth of "
             f"the lift period ({period / 8:.4g} s) to resolve its maxima")
    print(f"window t = {cross[0]:.4f} .. {cross[-1]:.4f} s, {len(cross) - 1} whole lift periods "
          f"(data from t >= {t0:g} s)")
    print(f"{'quantity':16s} {'last period':>12s} {'avg / FFT':>12s} {'reference':>10s} {'error':>9s}")
    for q in QUANTITIES:
        last, avg, r = st["last"][q], st["avg"][q], ref[q]
        print(f"{q:16s} {last:12.4f} {avg:12.4f} {r:10.4f} {100 * (last / r - 1):+8.2f} %")
    print("lift amplitude per period:", " ".join(f"{x:.4g}" for x in st["lift_amplitudes"]))
    print("lift frequency per period:", " ".join(f"{x:.5g}" for x in st["frequencies"]))
    print(f"FFT peak of the window: {st['fft']:.4f} Hz (check); lift drift "
          f"{st['drift']:.3g} N/m/s (taken off for the crossings)")
    print("(frequency: the last whole period between upward crossings, then the average over "
          "the window; errors of the last-period values)")
    if a.sampled is not None:
        m = (t >= cross[0]) & (t <= cross[-1])
        print(f"read at steps of {a.sampled:g} s (maxima at samples, 200 phases):")
        for n in (1, 2, 4):
            shares = sampled_periods(t[m], lift[m], a.sampled, n)
            if not shares:  # fewer than n + 1 sampled maxima in the window
                continue
            print(f"  over {n} period{'s' if n > 1 else ' '}: " + ", ".join(
                f"{s:g} steps = {1 / (s * a.sampled):.4f} Hz ({100 * x:.0f} %)"
                for s, x in shares.items()))
    print(f"reference: {source} ({a.case})")


if __name__ == "__main__":
    main(sys.argv)

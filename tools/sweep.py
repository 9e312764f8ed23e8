#!/usr/bin/python3
"""fsi sweep: run a case over a grid of case-file values, one run folder per point.

    fsi sweep CASE --vary KEY=V1,V2,... [--vary KEY=...] [--set KEY=VALUE]... \
              [--from CHECKPOINT] [--out DIR] [--jobs N] [--timeout S]

Every combination of the --vary values is a point; --set applies to all points. A --with
KEY=W1,W2,... right after a --vary moves in step with it (same number of values): for keys that
must change together, e.g. a wall's stiffness and the fluid's matching outlet wave speed. Points run on
--jobs processes (default: the number of cores). The sweep folder holds sweep.json (the grid),
points/<index>/ (each point's run folder) and results.csv (one row per point, with the
CPU seconds of the point's processes beside its wall time). Running the same
command again resumes: points with a summary.json are kept, interrupted ones are run again.
A failed or diverged point is an outcome, recorded like any other; a completed explicit run is
"stable" or "growing" (run_history.py), never "converged": explicit schemes do not iterate.
With --from every point is branched from the same checkpoint (`fsi run CASE --from`,
docs/restart.md): a sweep of coupling settings in a state that takes long to reach, such as
FSI3's periodic flag; only what a branch may change can be varied (the [coupling] table,
end_time), and each point's run refuses anything else before it makes a folder.
"""
import argparse
import csv
import itertools
import json
import os
import shutil
import subprocess
import sys
import time

from run_history import GROWTH_LIMIT, OUTCOMES, explicit_growth  # noqa: E402,F401


def parse_vary(text):
    if "=" not in text:
        sys.exit(f"fsi sweep: --vary {text}: expected KEY=V1,V2,... "
                 "e.g. --vary run.window_size=0.01,0.005")
    key, values = text.split("=", 1)
    vals = [v for v in values.split(",") if v != ""]
    if not vals:
        sys.exit(f"fsi sweep: --vary {text}: no values after '='")
    return key, vals


def outcome_of(summary, code, run_dir=None):
    """One of OUTCOMES, from what the coupler recorded (and, for a completed explicit run, from
    the growth of its interface history in run_dir)."""
    if summary is None:
        return "failed"
    if summary.get("status") == "completed":
        if "explicit" in str(summary.get("scheme", "")):
            if run_dir is None:
                return "stable"
            return "growing" if explicit_growth(run_dir) > GROWTH_LIMIT else "stable"
        return "not-converged" if summary.get("windows_not_converged", 0) > 0 else "converged"
    err = summary.get("error", "")
    if "did not converge" in err:
        return "not-converged"  # on_max_iterations = "stop": the window ran out of iterations
    # fsi exit 3: the coupler stopped the run numerically (diverged, non-finite values); a
    # participant leaving its model's range under a diverging iteration says so in its text.
    if code == 3 or "diverged" in err or "exceeds the tube law's range" in err:
        return "diverged"
    return "failed"


def growth_of(summary, run_dir):
    """An explicit run's growth per window (see run_history.explicit_growth), else empty."""
    if summary and summary.get("status") == "completed" and \
            "explicit" in str(summary.get("scheme", "")):
        return f"{explicit_growth(run_dir):.6g}"
    return ""


def read_summary(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def main(argv):
    ap = argparse.ArgumentParser(prog="fsi sweep", description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("--vary", action="append", default=[], metavar="KEY=V1,V2,...")
    ap.add_argument("--with", dest="with_", action="append", default=[],
                    metavar="KEY=W1,W2,...", help="moves in step with the preceding --vary")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", help="sweep folder (default: <case>/sweeps/<first key>...)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--timeout", type=float, default=3600, help="seconds per point")
    ap.add_argument("--from", dest="from_", metavar="CHECKPOINT",
                    help="branch every point from this checkpoint or run folder")
    ap.add_argument("--fsi", default=os.environ.get("PARTITA_FSI", "fsi"))
    args = ap.parse_args(argv)
    if not args.vary:
        sys.exit("fsi sweep: give at least one --vary KEY=V1,V2,...")
    if args.jobs < 1:
        sys.exit("fsi sweep: --jobs must be at least 1")
    # Keep the command-line order of --vary and --with to know which --vary a --with follows.
    order = [a for a in argv if a in ("--vary", "--with")]
    grid, linked = [], {}
    vi = wi = 0
    for a in order:
        if a == "--vary":
            grid.append(parse_vary(args.vary[vi]))
            vi += 1
        else:
            if not grid:
                sys.exit("fsi sweep: --with must follow a --vary")
            k, vals = parse_vary(args.with_[wi])
            wi += 1
            if len(vals) != len(grid[-1][1]):
                sys.exit(f"fsi sweep: --with {k}: {len(vals)} values, but the --vary before it "
                         f"({grid[-1][0]}) has {len(grid[-1][1])}")
            linked.setdefault(grid[-1][0], []).append((k, vals))
    keys = [k for k, _ in grid]
    if len(set(keys)) != len(keys):
        sys.exit("fsi sweep: a key is varied twice: " + ", ".join(keys))
    case = os.path.abspath(args.case)
    if not os.path.exists(case):
        sys.exit(f"fsi sweep: {args.case}: no such case folder or file")
    case_dir = case if os.path.isdir(case) else os.path.dirname(case)
    source = None
    if args.from_:
        source = os.path.abspath(args.from_)
        if not os.path.exists(source):
            sys.exit(f"fsi sweep: --from {args.from_}: no such checkpoint or run folder")
    out = os.path.abspath(args.out or os.path.join(
        case_dir, "sweeps", "-".join(k.split(".")[-1] for k in keys)))
    # Validate once before starting anything: a typo fails here, not in every point.
    check = subprocess.run([args.fsi, "check", case] + sum(
        (["--set", s] for s in args.set + [f"{k}={v[0]}" for k, v in grid] +
         [f"{lk}={lv[0]}" for l in linked.values() for lk, lv in l]), []),
        capture_output=True, text=True)
    if check.returncode != 0:
        sys.exit("fsi sweep: the case is not valid with these values:\n" + check.stderr.strip())

    points = []
    for combo in itertools.product(*[list(enumerate(v)) for _, v in grid]):
        p = {}
        for key, (idx, val) in zip(keys, combo):
            p[key] = val
            for lk, lvals in linked.get(key, []):
                p[lk] = lvals[idx]
        points.append(p)
    keys = list(points[0].keys())
    spec = {"case": case, "vary": {k: v for k, v in grid},
            "with": {k: [[lk, lv] for lk, lv in l] for k, l in linked.items()},
            "set": args.set, "points": points}
    if source:
        spec["from"] = source
    os.makedirs(os.path.join(out, "points"), exist_ok=True)
    spec_file = os.path.join(out, "sweep.json")
    if os.path.exists(spec_file):
        with open(spec_file) as f:
            old = json.load(f)
        if old != spec:
            sys.exit(f"fsi sweep: {out} holds a different sweep (sweep.json differs); "
                     "give another --out, or remove that folder to start over")
    else:
        with open(spec_file + ".tmp", "w") as f:
            json.dump(spec, f, indent=1)
        os.replace(spec_file + ".tmp", spec_file)

    todo = []
    for i, p in enumerate(points):
        run_dir = os.path.join(out, "points", f"{i:04d}")
        if read_summary(run_dir) is not None:
            continue  # done before (completed or failed): resumed sweeps keep it
        if os.path.exists(run_dir):
            # Interrupted mid-run: its partial output is moved aside, never mixed in.
            shutil.move(run_dir, run_dir + f".interrupted-{int(time.time())}")
        todo.append((i, p, run_dir))
    total = len(points)
    print(f"fsi sweep: {total} points, {total - len(todo)} already done, {len(todo)} to run "
          f"on {args.jobs} jobs; folder {out}", flush=True)

    running = {}
    codes = {}
    done = total - len(todo)
    start = time.time()
    queue = list(todo)
    try:
        while queue or running:
            while queue and len(running) < args.jobs:
                i, p, run_dir = queue.pop(0)
                cmd = [args.fsi, "run", case, "--quiet", "--run-dir", run_dir]
                if source:
                    cmd += ["--from", source]
                for s in args.set + [f"{k}={v}" for k, v in p.items()]:
                    cmd += ["--set", s]
                log = open(run_dir + ".log", "w")
                running[i] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT),
                              time.time(), log, p, run_dir)
            time.sleep(0.05)
            for i in list(running):
                proc, t0, log, p, run_dir = running[i]
                code, cpu = reap(proc, time.time() - t0 >= args.timeout)
                if code is None:
                    continue
                log.close()
                codes[i] = code
                with open(run_dir + ".code", "w") as f:  # kept for resumed sweeps' results
                    f.write(f"{code}\n")
                with open(run_dir + ".cpu", "w") as f:
                    f.write(f"{cpu:.3f}\n")
                done += 1
                s = read_summary(run_dir)
                label = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in p.items())
                el = time.time() - start
                print(f"[{done}/{total}] {label}: {outcome_of(s, code, run_dir)}"
                      f"  (elapsed {el:.0f} s)", flush=True)
                del running[i]
    except KeyboardInterrupt:
        for proc, *_ in running.values():
            proc.send_signal(2)
        for proc, *_ in running.values():
            proc.wait()
        sys.exit("fsi sweep: interrupted; run the same command again to resume")

    write_results(out, keys, points)
    print(f"fsi sweep: results in {os.path.join(out, 'results.csv')}")
    return 0


def reap(proc, overdue):
    """(exit code, CPU seconds) of a finished point's `fsi run`, or (None, None) while it runs.
    The CPU seconds (user + system) are those of fsi and every process it waited for: the
    coupler and the participants (wait4's rusage), a measure of work that other jobs on the
    machine do not inflate as they inflate the wall time. An overdue run is terminated first."""
    if overdue:
        proc.terminate()
    pid, status, ru = os.wait4(proc.pid, 0 if overdue else os.WNOHANG)
    if pid == 0:
        return None, None
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, ru.ru_utime + ru.ru_stime


def cpu_of(run_dir):
    """The CPU seconds `reap` recorded for a point, or "" (a point of an older sweep)."""
    try:
        with open(run_dir + ".cpu") as f:
            return float(f.read().strip())
    except (OSError, ValueError):
        return ""


def write_results(out, keys, points):
    rows = []
    for i, p in enumerate(points):
        run_dir = os.path.join(out, "points", f"{i:04d}")
        s = read_summary(run_dir) or {}
        try:
            with open(run_dir + ".code") as f:
                code = int(f.read().strip())
        except (OSError, ValueError):
            code = 0 if s.get("status") == "completed" else 1
        rows.append({**{k: p[k] for k in keys},
                     "point": f"{i:04d}", "outcome": outcome_of(s or None, code, run_dir),
                     "mean_iterations": s.get("mean_iterations", ""),
                     "max_iterations": s.get("max_iterations_in_a_window", ""),
                     "windows": s.get("windows", ""),
                     "wall_seconds": s.get("wall_seconds", ""),
                     "cpu_seconds": cpu_of(run_dir),
                     "probe_amplification": s.get("probe_amplification", ""),
                     "growth_per_window": growth_of(s, run_dir),
                     "error": s.get("error", "")[:300]})
    tmp = os.path.join(out, "results.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(out, "results.csv"))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

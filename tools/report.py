#!/usr/bin/python3
"""fsi report: one HTML page for a run folder or a sweep folder.

    fsi report FOLDER [--reference RUN_DIR] [--no-charts]

A run folder (holding summary.json) gets FOLDER/report.html with the verdict, the timing split
(fluid, solid, coupler, communication), the iteration statistics, the run's charts (made with
tools/chart.py into FOLDER/charts/) and the effective case. A sweep folder (holding sweep.json)
gets the results table with outcomes, the outcome chart and every other chart already in
FOLDER/charts/ or FOLDER itself (stability map, work-precision). The page is self-contained:
images by relative path, no scripts, no network; all text is escaped.
"""
import argparse
import glob
import html
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chart  # noqa: E402

CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 1.5em auto; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }
th { background: #eee; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
.verdict { padding: 0.5em 0.8em; border-radius: 4px; font-weight: bold; }
.ok { background: #d9f0d3; } .warn { background: #fee8c8; } .bad { background: #f4cccc; }
.converged, .stable { background: #d9f0d3; } .not-converged { background: #fee8c8; }
.diverged { background: #f4cccc; } .failed { background: #ddd; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; }
"""

e = html.escape


def page(title, body):
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{e(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            f"<h1>{e(title)}</h1>\n{body}\n</body>\n</html>\n")


def table(header, rows, classes=None):
    out = ["<table>", "<tr>" + "".join(f"<th>{e(str(h))}</th>" for h in header) + "</tr>"]
    for i, r in enumerate(rows):
        cls = f' class="{e(classes[i])}"' if classes and classes[i] else ""
        cells = []
        for v in r:
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            text = f"{v:.4g}" if isinstance(v, float) else str(v)
            cells.append(f'<td class="num">{e(text)}</td>' if num else f"<td>{e(text)}</td>")
        out.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def figure(folder, path, caption):
    rel = os.path.relpath(path, folder)
    csv_ = os.path.splitext(path)[0] + ".csv"
    link = (f' (data: <a href="{e(os.path.relpath(csv_, folder))}">'
            f'{e(os.path.basename(csv_))}</a>)') if os.path.exists(csv_) else ""
    return (f'<figure><img src="{e(rel)}" alt="{e(caption)}">'
            f"<figcaption>{e(caption)}{link}</figcaption></figure>")


def verdict(summary, doc):
    """(css class, text) saying how the run ended and against which references."""
    status = summary.get("status", "unknown")
    lines = []
    if status == "completed":
        nc = summary.get("windows_not_converged", 0)
        if nc:
            cls = "warn"
            lines.append(f"completed, but {nc} of {summary.get('windows')} windows did not "
                         "converge within max_iterations")
        else:
            cls = "ok"
            lines.append(f"completed: {summary.get('windows')} windows, every window converged")
        probe = summary.get("probe_amplification", 0) or 0
        if probe > 1:
            cls = "warn"
            lines.append(f"stability probe |lambda| = {probe:.3g} > 1: explicit coupling is "
                         "unstable here, its results are not to be trusted")
        elif probe > 0.25:
            cls = "warn"
            lines.append(f"stability probe |lambda| = {probe:.3g} > 1/4: explicit coupling may be "
                         "unstable here (1/4 is the tube's bound, 1 that of a one-window lag)")
    else:
        cls = "bad"
        lines.append(f"{status}: {summary.get('error', '')}")
    return cls, lines


def reference_checks(folder, doc, summary):
    """Rows comparing monitored values with published ones (where the case is a published set)."""
    rows = []
    pub = chart.published_reference(doc) if doc else None
    if pub and os.path.exists(os.path.join(folder, "interface.h5")):
        try:
            times, fields, name, x = chart.monitor_point(folder)
            j = int(chart.np.argmin(abs(x - pub["x"])))
            k = int(chart.np.argmin(abs(times - pub["t"])))
            if abs(times[k] - pub["t"]) < 1e-9:
                got = float(chart.np.interp(pub["x"], x, fields[pub["field"]][k]))
                rel = abs(got - pub["value"]) / abs(pub["value"])
                rows.append([f"{pub['field']}(x = {pub['x']:g} m, t = {pub['t']:g} s), "
                             "interpolated between cell centres", got,
                             pub["value"], f"{rel:.2%}", pub["source"]])
        except (OSError, KeyError, ValueError):
            pass
    if (doc and chart.get_key(doc, "run.name") == "elastic_tube_1d" and pub
            and chart.get_key(doc, "coupling.acceleration.kind") == "iqn-ils"
            and summary.get("status") == "completed"):
        rows.append(["mean IQN-ILS iterations per window", summary.get("mean_iterations"),
                     8.50, "", "preCICE 3.4.1, tutorial settings, fluid first "
                     "(shared/reference/elastic_tube_1d.toml); ours runs the solid first"])
    return rows


def run_report(folder, reference=None, charts=True):
    summary = chart.read_summary(folder) or {}
    try:
        doc = chart.load_toml(os.path.join(folder, "case.toml"))
        case_text = open(os.path.join(folder, "case.toml")).read()
    except (OSError, chart.tomllib.TOMLDecodeError):
        doc, case_text = {}, "(no case.toml in this folder)"
    files = chart.chart_run(folder, None, reference) if charts else \
        sorted(glob.glob(os.path.join(folder, "charts", "*.png")))
    cls, lines = verdict(summary, doc)
    body = [f"<p>Run folder: <code>{e(os.path.abspath(folder))}</code></p>",
            "<h2>Verdict</h2>",
            f'<div class="verdict {cls}">' + "<br>".join(e(s) for s in lines) + "</div>"]
    refs = reference_checks(folder, doc, summary)
    if refs:
        body += ["<h3>Against references</h3>",
                 table(["quantity", "this run", "reference", "relative difference", "source"],
                       refs)]
    body.append("<h2>Coupling</h2>")
    body.append(table(["", ""], [
        ["case", summary.get("case", "")], ["scheme", summary.get("scheme", "")],
        ["acceleration", summary.get("acceleration", "")],
        ["window size [s]", summary.get("window_size", "")],
        ["windows (planned)", f"{summary.get('windows', '')} ({summary.get('windows_planned', '')})"],
        ["iterations (total)", summary.get("iterations", "")],
        ["mean iterations per window", summary.get("mean_iterations", "")],
        ["max iterations in a window", summary.get("max_iterations_in_a_window", "")],
        ["windows not converged", summary.get("windows_not_converged", "")],
        ["stability probe |lambda| (explicit only)", summary.get("probe_amplification", "")]]))
    body.append("<h2>Timing split</h2>")
    wall = summary.get("wall_seconds", 0) or 0
    rows = []
    for name, p in (summary.get("participants") or {}).items():
        s = p.get("compute_seconds", 0)
        rows.append([f"{name} (compute)", s, f"{s / wall:.1%}" if wall else "",
                     f"{p.get('solves', '')} solves"])
    for key, label in (("coupler_seconds", "coupler (total, includes waiting)"),
                       ("wait_seconds", "coupler waiting for participants"),
                       ("communication_seconds", "communication"),
                       ("wall_seconds", "wall time")):
        v = summary.get(key)
        if v is not None:
            rows.append([label, v, f"{v / wall:.1%}" if wall else "", ""])
    if "outside_solvers_fraction" in summary:
        rows.append(["fraction outside the solvers", summary["outside_solvers_fraction"], "", ""])
    body.append(table(["part", "seconds", "of wall time", ""], rows))
    body.append("<h2>Charts</h2>")
    captions = {"iterations": "Iterations per window", "residuals": "Residual per window",
                "relaxation": "Relaxation factor and quasi-Newton columns",
                "amplification": "Estimated amplification factor",
                "monitored": "Monitored quantity against its references"}
    for f in files:
        if f.endswith(".png"):
            stem = os.path.splitext(os.path.basename(f))[0]
            body.append(figure(folder, f, captions.get(stem, stem)))
    body.append("<p>Per-iteration residual histories are not recorded in coupling.csv (only "
                "each window's last residual); a window that fails quotes its history in the "
                "error above.</p>")
    body += ["<h2>Case (effective)</h2>", f"<pre>{e(case_text)}</pre>"]
    out = os.path.join(folder, "report.html")
    with open(out + ".tmp", "w") as f:
        f.write(page(f"Run report: {summary.get('case', os.path.basename(folder))}",
                     "\n".join(body)))
    os.replace(out + ".tmp", out)
    return out


def sweep_report(folder, charts=True):
    spec, base, points = chart.load_sweep(folder)
    files = chart.chart_sweep(folder) if charts else []
    others = sorted(set(glob.glob(os.path.join(folder, "charts", "*.png")) +
                        glob.glob(os.path.join(folder, "*.png"))) - set(files))
    keys = list(points[0]["values"].keys()) if points else []
    counts = {o: sum(1 for p in points if p["outcome"] == o) for o in chart.OUTCOMES}
    body = [f"<p>Sweep folder: <code>{e(os.path.abspath(folder))}</code>; case "
            f"<code>{e(spec['case'])}</code> ({e(chart.case_title(base))})</p>",
            "<h2>Verdict</h2>",
            f'<div class="verdict {"ok" if counts["converged"] + counts["stable"] == len(points) else "warn"}">'
            + e(", ".join(f"{n} {o}" for o, n in counts.items() if n) + f" of {len(points)} points")
            + "</div>",
            "<h2>Grid</h2>",
            table(["key", "values"], [[k, ", ".join(v)] for k, v in spec["vary"].items()] +
                  [["--set", s] for s in spec.get("set", [])]),
            "<h2>Charts</h2>"]
    for f in files + others:
        if f.endswith(".png"):
            body.append(figure(folder, f, os.path.splitext(os.path.basename(f))[0]))
    rows, classes = [], []
    for p in points:
        s = p["summary"]
        mark = chart.point_mark(p) if p["outcome"] == "converged" else p["outcome"]
        rows.append([f"{p['index']:04d}"] + [p["values"][k] for k in keys] +
                    [mark, s.get("mean_iterations", ""), s.get("max_iterations_in_a_window", ""),
                     s.get("windows", ""), s.get("wall_seconds", ""),
                     (s.get("error", "") or "")[:160]])
        classes.append(mark)
    body += ["<h2>Results</h2>",
             table(["point"] + keys + ["outcome", "mean it.", "max it.", "windows", "wall [s]",
                                       "error"], rows, classes)]
    out = os.path.join(folder, "report.html")
    with open(out + ".tmp", "w") as f:
        f.write(page(f"Sweep report: {chart.case_title(base)}", "\n".join(body)))
    os.replace(out + ".tmp", out)
    return out


def main(argv):
    ap = argparse.ArgumentParser(prog="fsi report", description=__doc__.split("\n")[0])
    ap.add_argument("folder", help="a run folder (summary.json) or a sweep folder (sweep.json)")
    ap.add_argument("--reference", help="run folder to compare the monitored quantity with")
    ap.add_argument("--no-charts", action="store_true", help="use the charts already there")
    args = ap.parse_args(argv)
    if os.path.exists(os.path.join(args.folder, "sweep.json")):
        out = sweep_report(args.folder, not args.no_charts)
    elif os.path.exists(os.path.join(args.folder, "summary.json")):
        out = run_report(args.folder, args.reference, not args.no_charts)
    else:
        sys.exit(f"fsi report: {args.folder}: neither a run folder (summary.json) nor a sweep "
                 "folder (sweep.json)")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/python3
"""Tests of tools/chart.py and tools/report.py.

    test_tools.py unit --source SRC
    test_tools.py integration --source SRC --fsi BUILD/bin/fsi

unit: the tube's closed-form boundaries, value parsing, the error measure, the run charts and
report on a synthetic run folder (HTML escaping) and the work-precision chart of a synthetic 2D
sweep (no tube keys). integration: a 2x2 sweep of the tube through
fsi (plain Gauss-Seidel, fixed-pressure outlet, 3 windows a point), its stability map, the
charts and reports of a run and of the sweep, and both reports rendered by headless Chromium
(screenshot not blank, DOM holding the headings). Temporary HOME, MPLCONFIGDIR and
XDG_CACHE_HOME; everything is written under a fresh temporary folder.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = None


def setup_env(tmp):
    for var, sub in (("HOME", "home"), ("MPLCONFIGDIR", "mpl"), ("XDG_CACHE_HOME", "cache"),
                     ("XDG_CONFIG_HOME", "config")):
        os.makedirs(os.path.join(tmp, sub), exist_ok=True)
        os.environ[var] = os.path.join(tmp, sub)
    os.environ["MPLBACKEND"] = "Agg"


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def tools():
    sys.path.insert(0, os.path.join(ARGS.source, "tools"))
    import chart
    import report
    return chart, report


def work_precision():
    sys.path.insert(0, os.path.join(ARGS.source, "tools"))
    import chart_work_precision
    return chart_work_precision


def fixed_pressure_case(src, dst):
    """The tube's case file with a fixed-pressure outlet (as the case folders' make.sh do)."""
    out = []
    with open(os.path.join(src, "cases", "elastic_tube_1d", "case.toml")) as f:
        for line in f:
            if line.startswith("outlet_wave_speed"):
                continue
            if line.startswith('outlet = "non-reflecting"'):
                line = 'outlet = "fixed-pressure"\n'
            out.append(line)
    with open(dst, "w") as f:
        f.writelines(out)
    return dst


def fake_run(folder, error="", status="completed"):
    """A synthetic run folder: case, summary, coupling.csv and interface.h5."""
    import h5py
    import numpy as np
    os.makedirs(folder)
    with open(os.path.join(folder, "case.toml"), "w") as f:
        f.write('[run]\nname = "fake <case> & co"\nwindow_size = 0.1\n'
                '[coupling]\nscheme = "serial-implicit"\n'
                '[coupling.acceleration]\nkind = "aitken"\n'
                '[[coupling.convergence]]\nfield = "pressure"\nkind = "relative"\nlimit = 1e-5\n')
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump({"status": status, "error": error, "case": "fake <case>",
                   "scheme": "serial-implicit", "acceleration": "aitken", "window_size": 0.1,
                   "windows_planned": 3, "windows": 3, "iterations": 12, "mean_iterations": 4,
                   "max_iterations_in_a_window": 5, "windows_not_converged": 0,
                   "probe_amplification": 0,
                   "participants": {"fluid": {"compute_seconds": 0.2, "solves": 12},
                                    "solid": {"compute_seconds": 0.1, "solves": 12}},
                   "wall_seconds": 0.5, "coupler_seconds": 0.2, "wait_seconds": 0.1,
                   "communication_seconds": 0.05, "outside_solvers_fraction": 0.4}, f)
    with open(os.path.join(folder, "coupling.csv"), "w") as f:
        f.write("window,time,iterations,converged,residual_pressure,relaxation,columns,"
                "amplification,wall_seconds\n")
        for w in range(3):
            f.write(f"{w},{0.1 * (w + 1)},{3 + w},1,{1e-6 * (w + 1)},0.5,0,0.8,0.1\n")
    with h5py.File(os.path.join(folder, "interface.h5"), "w") as f:
        t = np.array([[0.1], [0.2], [0.3]])
        f["time"] = t
        x = np.linspace(0, 1, 5)
        f["fields/pressure"] = np.array([np.sin(x + tt) for tt in t[:, 0]])
        f["mesh/m"] = x.reshape(-1, 1)


class Unit(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="partita-tools-")
        setup_env(self.tmp)
        self.chart, self.report = tools()

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_fluid2d_charts(self):
        # A partita-fluid2d output folder in miniature: forces against the case's reference,
        # vorticity of the last field file.
        import h5py
        import numpy as np
        out = os.path.join(self.tmp, "cfd")
        os.makedirs(out)
        case = os.path.join(self.tmp, "case.toml")
        with open(case, "w") as f:
            f.write('[grid]\nsize = [2.5, 0.41]\n[reference]\ndrag = 14.2929\nlift = 1.11905\n')
        with open(os.path.join(out, "summary.toml"), "w") as f:
            f.write(f'case = "{case}"\ncells = [20, 4]\nh = 0.1\ntime = 1.0\n')
        with open(os.path.join(out, "forces.csv"), "w") as f:
            f.write("time,dt,drag,lift\n0.5,0.5,15.0,1.0\n1.0,0.5,14.5,1.1\n")
        with h5py.File(os.path.join(out, "fields_000002.h5"), "w") as f:
            f["vorticity"] = np.arange(80.0).reshape(4, 20)
        files = self.chart.chart_fluid2d(out)
        names = sorted(os.path.basename(p) for p in files)
        self.assertEqual(names, ["forces.csv", "forces.png", "vorticity.csv", "vorticity.png"])
        rows = read_rows(os.path.join(out, "charts", "forces.csv"))
        self.assertEqual([r["drag"] for r in rows], ["15.0", "14.5"])
        w = np.loadtxt(os.path.join(out, "charts", "vorticity.csv"), delimiter=",")
        self.assertEqual(w.shape, (4, 20))
        # Without face coordinates: uniform over the case's domain.
        with h5py.File(os.path.join(out, "fields_000002.h5"), "r") as f:
            xf, yf = self.chart.fluid2d_faces(f, 20, 4, [2.5, 0.41])
        self.assertAlmostEqual(xf[1], 2.5 / 20)
        self.assertAlmostEqual(yf[-1], 0.41)
        # A stretched grid's file carries its faces (1 x (n + 1) datasets): drawn where they are.
        stretched = [0.0, 0.1, 0.15, 0.2, 0.3, 0.5]
        with h5py.File(os.path.join(out, "fields_000003.h5"), "w") as f:
            f["vorticity"] = np.zeros((2, 5))
            f["x_faces"] = np.array([stretched])
            f["y_faces"] = np.array([[0.0, 0.2, 0.41]])
        with h5py.File(os.path.join(out, "fields_000003.h5"), "r") as f:
            xf, yf = self.chart.fluid2d_faces(f, 5, 2, [2.5, 0.41])
        self.assertEqual(list(xf), stretched)
        self.assertEqual(list(yf), [0.0, 0.2, 0.41])
        self.assertIn("vorticity.png", [os.path.basename(p) for p in self.chart.chart_fluid2d(out)])

    def test_boundary_matches_docs(self):
        # docs/tube_stability.md section 6: E* = 4.573e5 Pa at dt = 0.01 (fixed-pressure outlet)
        r0 = 0.5641895835477563
        e = float(self.chart.tube_gs_critical_stiffness(0.01, 10.0, r0, 1.0, 1.0))
        self.assertAlmostEqual(e / 4.573e5, 1.0, delta=2e-4)
        ex = float(self.chart.tube_explicit_critical_stiffness(0.01, 10.0, r0, 1.0, 1.0))
        self.assertAlmostEqual(ex / 1.829e6, 1.0, delta=2e-4)
        # non-reflecting outlet: 4x the fixed-pressure boundary (docs table): 1.829e6
        nr = float(self.chart.tube_gs_critical_stiffness(0.01, 10.0, r0, 1.0, 1.0, "non-reflecting"))
        self.assertAlmostEqual(nr / 1.829e6, 1.0, delta=2e-4)
        with self.assertRaises(ValueError):
            self.chart.tube_explicit_critical_stiffness(0.01, 10.0, r0, 1.0, 1.0, "non-reflecting")
        # E* scales like 1/dt^2
        e2 = float(self.chart.tube_gs_critical_stiffness(0.02, 10.0, r0, 1.0, 1.0))
        self.assertAlmostEqual(e / e2, 4.0, places=10)

    def test_lambda1_matches_docs(self):
        # docs/tube_stability.md section 5: -45.73 (fixed pressure), -54.69 (non-reflecting)
        doc = self.chart.load_toml(os.path.join(ARGS.source, "cases", "elastic_tube_1d",
                                                "case.toml"))
        self.assertAlmostEqual(self.chart.tube_lambda1(doc), 54.69, delta=0.01)
        self.chart.set_key(doc, "participants.fluid.settings.outlet", "fixed-pressure")
        self.assertAlmostEqual(self.chart.tube_lambda1(doc), 45.73, delta=0.01)

    def test_tube_parameters_from_case(self):
        doc = self.chart.load_toml(os.path.join(ARGS.source, "cases", "elastic_tube_1d",
                                                "case.toml"))
        L, r0, h, rho, outlet = self.chart.tube_parameters(doc)
        self.assertEqual((L, h, rho, outlet), (10.0, 1.0, 1.0, "non-reflecting"))
        self.assertAlmostEqual(r0, 0.5641895835477563)

    def test_values_and_methods(self):
        c = self.chart
        self.assertEqual(c.parse_value("0.01"), 0.01)
        self.assertEqual(c.parse_value("iqn-ils"), "iqn-ils")
        self.assertEqual(c.parse_value('"serial-explicit"'), "serial-explicit")
        doc = {}
        c.set_key(doc, "coupling.scheme", "serial-explicit")
        self.assertEqual(c.method_of(doc), "explicit")
        c.set_key(doc, "coupling.scheme", "serial-implicit")
        c.set_key(doc, "coupling.acceleration.kind", "none")
        self.assertEqual(c.method_of(doc), "Gauss-Seidel (no acceleration)")

    def test_relative_error_zero_against_itself(self):
        a = os.path.join(self.tmp, "a")
        fake_run(a)
        err, n = work_precision().relative_error(a, a, "pressure")
        self.assertEqual((err, n), (0.0, 3))

    def test_work_precision_of_a_2d_case(self):
        # A 2D case has no participants.solid.settings.young_modulus (the tube's wall stiffness,
        # which the title used to format): a synthetic sweep of a fluid2d-solid case over the
        # window size, three points and a reference, charted without error; the CSV holds one
        # row per point with the error of each against the reference.
        import h5py
        import numpy as np
        sweep = os.path.join(self.tmp, "sweep2d")
        case = os.path.join(self.tmp, "case2d.toml")
        with open(case, "w") as f:
            f.write('[run]\nname = "flag 2d"\nwindow_size = 0.004\nend_time = 0.02\n'
                    '[participants.fluid]\nprogram = "partita-fluid2d"\n'
                    '[participants.solid]\nprogram = "partita-solid"\n'
                    '[participants.solid.settings.material]\nyoung_modulus = 1.4e6\n'
                    '[coupling]\nscheme = "serial-implicit"\n'
                    '[coupling.acceleration]\nkind = "iqn-ils"\n')
        dts = ["0.002", "0.004", "0.008"]
        os.makedirs(os.path.join(sweep, "points"))
        with open(os.path.join(sweep, "sweep.json"), "w") as f:
            json.dump({"case": case, "vary": {"run.window_size": dts}, "with": {}, "set": [],
                       "points": [{"run.window_size": d} for d in dts]}, f)
        times = np.array([0.008, 0.016])
        x = np.linspace(0.0, 1.0, 6)

        def interface(folder, shift):
            with h5py.File(os.path.join(folder, "interface.h5"), "w") as f:
                f["time"] = times.reshape(-1, 1)
                f["fields/displacement"] = np.array([np.sin(x + t) + shift for t in times])
                f["mesh/interface"] = np.stack([x, x], axis=1)

        for i, d in enumerate(dts):
            run = os.path.join(sweep, "points", f"{i:04d}")
            os.makedirs(run)
            with open(os.path.join(run, "summary.json"), "w") as f:
                json.dump({"status": "completed", "wall_seconds": 10.0 / (i + 1),
                           "mean_iterations": 4}, f)
            interface(run, 0.01 * (i + 1))
        ref = os.path.join(self.tmp, "ref2d")
        os.makedirs(ref)
        shutil.copy(case, os.path.join(ref, "case.toml"))
        with open(os.path.join(ref, "summary.json"), "w") as f:
            json.dump({"status": "completed", "wall_seconds": 40.0}, f)
        interface(ref, 0.0)
        files = work_precision().chart_work_precision([sweep], ref, field="displacement")
        png = os.path.join(sweep, "charts", "work_precision.png")
        csv_ = os.path.join(sweep, "charts", "work_precision.csv")
        self.assertEqual(files, [png, csv_])
        self.assertTrue(os.path.getsize(png) > 1000)
        rows = read_rows(csv_)
        self.assertEqual([r["run.window_size"] for r in rows], [str(float(d)) for d in dts])
        # error = shift sqrt(6 points x 2 times) / ||sin(x + t)|| over both times; the CSV
        # holds 10 significant digits (chart.fmt), hence the relative 1e-9
        errs = [float(r["relative_error_displacement"]) for r in rows]
        ref_norm = np.sqrt(sum(float(np.sum(np.sin(x + t) ** 2)) for t in times))
        for i, e in enumerate(errs):
            exact = 0.01 * (i + 1) * np.sqrt(12.0) / ref_norm
            self.assertAlmostEqual(e / exact, 1.0, delta=1e-9)
        self.assertEqual({r["outcome"] for r in rows}, {"converged"})
        # The generic title names the swept key; the tube's still carries E.
        self.assertEqual(work_precision().work_precision_subject(self.chart.load_toml(case),
                                                           ["run.window_size"]),
                         "flag 2d, swept: window size dt [s]")
        tube = self.chart.load_toml(os.path.join(ARGS.source, "cases", "elastic_tube_1d",
                                                 "case.toml"))
        self.assertIn("E = ", work_precision().work_precision_subject(tube, ["run.window_size"]))

    def test_periodic_work_precision(self):
        # Two branched points (Aitken, IQN-ILS) of a periodic run whose u_y(A) amplitude is 2 %
        # and 1 % above the reference run's, 0.035 m; the published value (a synthetic
        # turek_hron.toml through PARTITA_SHARED) is 0.036 m. The CSV must hold both errors per
        # quantity and the wall time per simulated second (wall / (windows x window size)); the
        # sampling (1e-3 s) bounds the amplitude's error by 1 - cos(pi 5.5 1e-3) ~ 1.5e-4.
        import numpy as np
        shared = os.path.join(self.tmp, "shared", "reference")
        os.makedirs(shared)
        with open(os.path.join(shared, "turek_hron.toml"), "w") as f:
            f.write("[results.FSI3]\nuy_A_amplitude = 0.036\nuy_A_frequency = 5.5\n")
        os.environ["PARTITA_SHARED"] = os.path.join(self.tmp, "shared")
        case = os.path.join(self.tmp, "fsi3.toml")
        with open(case, "w") as f:
            f.write('[run]\nname = "fsi3"\nwindow_size = 0.001\nend_time = 6\n'
                    '[participants.fluid.settings.grid]\nspacing = 0.005\n'
                    '[coupling]\nscheme = "serial-implicit"\n'
                    '[coupling.acceleration]\nkind = "iqn-ils"\n')

        def periodic_run(folder, amplitude, wall):
            os.makedirs(folder)
            t = np.arange(5.0, 5.6, 1e-3)
            with open(os.path.join(folder, "solid.points.csv"), "w") as f:
                f.write("window,time,A_ux,A_uy\n")
                for k, tt in enumerate(t):
                    f.write(f"{k},{tt},{-3e-3},{amplitude * np.sin(2 * np.pi * 5.5 * tt)}\n")
            with open(os.path.join(folder, "fluid.forces.csv"), "w") as f:
                f.write("window,time,fx,fy\n")
                for k, tt in enumerate(t):
                    f.write(f"{k},{tt},460,{150 * np.sin(2 * np.pi * 5.5 * tt)}\n")
            with open(os.path.join(folder, "summary.json"), "w") as f:
                json.dump({"status": "completed", "wall_seconds": wall, "windows": len(t),
                           "window_size": 1e-3, "mean_iterations": 3.0}, f)

        sweep = os.path.join(self.tmp, "branches")
        os.makedirs(os.path.join(sweep, "points"))
        kinds = ["aitken", "iqn-ils"]
        with open(os.path.join(sweep, "sweep.json"), "w") as f:
            json.dump({"case": case, "vary": {"coupling.acceleration.kind": kinds}, "with": {},
                       "set": [], "points": [{"coupling.acceleration.kind": k} for k in kinds]},
                      f)
        for i, (amp, wall) in enumerate([(0.035 * 1.02, 120.0), (0.035 * 1.01, 60.0)]):
            periodic_run(os.path.join(sweep, "points", f"{i:04d}"), amp, wall)
        ref = os.path.join(self.tmp, "fine")
        periodic_run(ref, 0.035, 600.0)
        shutil.copy(case, os.path.join(ref, "case.toml"))
        files = work_precision().chart_work_precision_periodic(
            [sweep], ref, "FSI3", ["uy_A_amplitude", "uy_A_frequency"])
        self.assertTrue(os.path.getsize(files[0]) > 1000)
        rows = [r for r in read_rows(files[1]) if r["quantity"] == "uy_A_amplitude"]
        self.assertEqual([r["method"] for r in rows], ["Aitken", "IQN-ILS"])
        for r, rel in zip(rows, [0.02, 0.01]):
            self.assertAlmostEqual(float(r["relative_error_vs_reference_run"]), rel, delta=2e-4)
            self.assertAlmostEqual(float(r["relative_error_vs_published"]),
                                   abs(0.035 * (1 + rel) - 0.036) / 0.036, delta=2e-4)
        self.assertAlmostEqual(float(rows[0]["wall_seconds_per_simulated_second"]),
                               120.0 / 0.6, delta=1e-6)
        # With the CPU seconds fsi sweep records for every point, the work is those instead.
        for i, cpu in enumerate([90.0, 45.0]):
            with open(os.path.join(sweep, "points", f"{i:04d}.cpu"), "w") as f:
                f.write(f"{cpu}\n")
        files = work_precision().chart_work_precision_periodic([sweep], ref, "FSI3",
                                                               ["uy_A_amplitude"])
        rows = read_rows(files[1])
        self.assertEqual([float(r["CPU_seconds_per_simulated_second"]) for r in rows],
                         [90.0 / 0.6, 45.0 / 0.6])
        with self.assertRaisesRegex(ValueError, "unknown quantity"):
            work_precision().chart_work_precision_periodic([sweep], ref, "FSI3", ["nonsense"])
        del os.environ["PARTITA_SHARED"]

    def test_run_charts_and_escaped_report(self):
        run = os.path.join(self.tmp, "run")
        fake_run(run, error="", status="completed")
        files = self.chart.chart_run(run)
        for stem in ("iterations", "residuals", "relaxation", "amplification", "monitored"):
            self.assertIn(os.path.join(run, "charts", stem + ".png"), files)
            self.assertTrue(os.path.getsize(os.path.join(run, "charts", stem + ".png")) > 1000)
            self.assertTrue(os.path.exists(os.path.join(run, "charts", stem + ".csv")))
        rows = read_rows(os.path.join(run, "charts", "iterations.csv"))
        self.assertEqual([r["iterations"] for r in rows], ["3", "4", "5"])
        self.assertEqual(list(rows[0].keys()), ["window", "time_s", "iterations", "converged"])
        out = self.report.run_report(run)
        text = open(out).read()
        self.assertIn("fake &lt;case&gt; &amp; co", text)
        self.assertNotIn("<case>", text)
        self.assertNotIn("<script", text)
        self.assertIn('src="charts/iterations.png"', text)
        bad = os.path.join(self.tmp, "bad")
        fake_run(bad, error="solver said <b>no</b> & stopped", status="failed")
        text = open(self.report.run_report(bad)).read()
        self.assertIn("solver said &lt;b&gt;no&lt;/b&gt; &amp; stopped", text)
        self.assertNotIn("<b>no", text)


def chromium_binary():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def render(browser, html, png, tmp):
    """Headless Chromium: a screenshot and the DOM of a local page."""
    profile = tempfile.mkdtemp(prefix="chromium-", dir=tmp)
    common = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
              "--no-first-run", "--disable-background-networking", "--disable-component-update",
              "--disable-sync", "--disable-dev-shm-usage", f"--user-data-dir={profile}"]
    url = "file://" + os.path.abspath(html)
    subprocess.run(common + [f"--screenshot={png}", "--window-size=1200,2000", url],
                   capture_output=True, timeout=60)
    dom = subprocess.run(common + ["--dump-dom", url], capture_output=True, text=True,
                         timeout=60)
    return dom.stdout


class Integration(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="partita-tools-it-")
        setup_env(cls.tmp)
        cls.chart, cls.report = tools()
        case = fixed_pressure_case(ARGS.source, os.path.join(cls.tmp, "case.toml"))
        cls.sweep = os.path.join(cls.tmp, "sweep")
        # Plain Gauss-Seidel: E* = 4.57e5 Pa at dt = 0.01, 1.83e6 Pa at dt = 0.005.
        cmd = [ARGS.fsi, "sweep", case, "--jobs", "2", "--out", cls.sweep,
               "--vary", "run.window_size=0.01,0.005", "--with", "run.end_time=0.03,0.015",
               "--vary", "participants.solid.settings.young_modulus=1e5,1e6",
               "--set", "coupling.acceleration.kind=none",
               "--set", "coupling.on_max_iterations=continue"]
        env = dict(os.environ, PARTITA_FSI=ARGS.fsi)
        cls.sweep_out = subprocess.run(cmd, capture_output=True, text=True, timeout=100, env=env)

    @classmethod
    def tearDownClass(cls):
        if os.environ.get("PARTITA_KEEP_TEST_OUTPUT"):
            print(f"output kept in {cls.tmp}", file=sys.stderr)
        else:
            shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_1_sweep_outcomes(self):
        self.assertEqual(self.sweep_out.returncode, 0, self.sweep_out.stdout + self.sweep_out.stderr)
        rows = read_rows(os.path.join(self.sweep, "results.csv"))
        got = {(r["run.window_size"], r["participants.solid.settings.young_modulus"]): r["outcome"]
               for r in rows}
        self.assertEqual(got, {("0.01", "1e5"): "diverged", ("0.01", "1e6"): "converged",
                               ("0.005", "1e5"): "diverged", ("0.005", "1e6"): "diverged"})

    def test_2_stability_map(self):
        out = os.path.join(self.tmp, "map", "stability.png")
        # Through fsi, as a user calls it.
        r = subprocess.run([ARGS.fsi, "chart", "stability", self.sweep, "--x", "run.window_size",
                            "--y", "participants.solid.settings.young_modulus",
                            "--panel", "method", "--boundary", "tube", "--out", out],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.getsize(out) > 10000)
        rows = read_rows(os.path.join(self.tmp, "map", "stability.csv"))
        self.assertEqual(len(rows), 4)
        self.assertEqual(list(rows[0].keys())[:4],
                         ["method", "run.window_size", "participants.solid.settings.young_modulus",
                          "mark"])
        self.assertEqual(sorted(r["mark"] for r in rows),
                         ["converged", "diverged", "diverged", "diverged"])
        conv = [r for r in rows if r["mark"] == "converged"][0]
        self.assertGreater(float(conv["mean_iterations"]), 1)
        for r_ in rows:  # the boundary read from the swept case: 4.573e5 (0.01 / dt)^2
            self.assertAlmostEqual(float(r_["derived_E_gs"]) /
                                   (4.573e5 * (0.01 / float(r_["run.window_size"])) ** 2), 1, delta=3e-4)
        b = {r_["run.window_size"]: r_ for r_ in
             read_rows(os.path.join(self.tmp, "map", "stability_boundary.csv"))}
        # dt = 0.01: diverged at 1e5, converged at 1e6, and the derived 4.57e5 lies between.
        self.assertEqual(b["0.01"]["derived_inside_measured_bracket"], "yes")
        self.assertTrue(os.path.exists(os.path.join(self.tmp, "map", "stability_curves.csv")))

    def test_3_reports_render_in_chromium(self):
        rows = read_rows(os.path.join(self.sweep, "results.csv"))
        conv = [r for r in rows if r["outcome"] == "converged"][0]
        run = os.path.join(self.sweep, "points", conv["point"])
        r = subprocess.run([ARGS.fsi, "report", run], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        for stem in ("iterations", "residuals", "relaxation", "amplification"):
            self.assertTrue(os.path.exists(os.path.join(run, "charts", stem + ".png")), stem)
            rows_ = read_rows(os.path.join(run, "charts", stem + ".csv"))
            self.assertEqual(len(rows_), 3, stem)  # 3 windows
        run_html = os.path.join(run, "report.html")
        r = subprocess.run([ARGS.fsi, "report", self.sweep], capture_output=True, text=True,
                           timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        sweep_html = os.path.join(self.sweep, "report.html")
        text = open(sweep_html).read()
        self.assertEqual(text.count('class="diverged"'), 3)
        browser = chromium_binary()
        if browser is None:
            self.skipTest("chromium is not installed (tools/debian-packages.txt lists it; "
                          "tools/setup.sh installs it): the HTML was written but not rendered")
        import matplotlib.image as mpimg
        import numpy as np
        for html, heads in ((run_html, ["Run report", "Verdict", "Timing split", "Charts",
                                        "Case (effective)"]),
                            (sweep_html, ["Sweep report", "Verdict", "Charts", "Results"])):
            png = html[:-5] + ".screenshot.png"
            dom = render(browser, html, png, self.tmp)
            self.assertTrue(os.path.exists(png), f"no screenshot of {html}")
            img = mpimg.imread(png)
            self.assertGreater(float(np.var(img[..., :3])), 1e-3, f"blank screenshot of {html}")
            for h in heads:
                self.assertIn(h, dom, f"{html}: heading {h!r} not in the rendered DOM")
            self.assertIn("<img", dom)


class SweepResume(unittest.TestCase):
    """An interrupted sweep resumes: finished points are kept, the interrupted one is moved
    aside (never mixed in) and run again; a different grid in the same folder is refused."""

    def test_resume_after_interruption(self):
        tmp = tempfile.mkdtemp(prefix="partita-tools-resume-")
        setup_env(tmp)
        try:
            case = fixed_pressure_case(ARGS.source, os.path.join(tmp, "case.toml"))
            out = os.path.join(tmp, "sweep")
            cmd = [ARGS.fsi, "sweep", case, "--jobs", "2", "--out", out,
                   "--vary", "participants.solid.settings.young_modulus=1e5,1e6,3e6",
                   "--set", "run.end_time=0.02", "--set", "coupling.acceleration.kind=none",
                   "--set", "coupling.on_max_iterations=continue"]
            first = subprocess.run(cmd, capture_output=True, text=True, timeout=100)
            self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
            before = {r["point"]: r["outcome"] for r in read_rows(os.path.join(out, "results.csv"))}
            # Interrupt point 1 after the fact: its run folder without a summary is what a
            # killed run leaves.
            os.remove(os.path.join(out, "points", "0001", "summary.json"))
            os.remove(os.path.join(out, "results.csv"))
            again = subprocess.run(cmd, capture_output=True, text=True, timeout=100)
            self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
            self.assertIn("3 points, 2 already done, 1 to run", again.stdout)
            self.assertEqual(sum(1 for f in os.listdir(os.path.join(out, "points"))
                                 if f.startswith("0001.interrupted-")), 1)
            after = {r["point"]: r["outcome"] for r in read_rows(os.path.join(out, "results.csv"))}
            self.assertEqual(after, before)
            other = subprocess.run(cmd[:-8] + ["--vary", "run.window_size=0.01,0.02"],
                                   capture_output=True, text=True, timeout=60)
            self.assertNotEqual(other.returncode, 0)
            self.assertIn("holds a different sweep", other.stdout + other.stderr)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


class SweepFrom(unittest.TestCase):
    """fsi sweep --from: every point branched from one checkpoint (docs/restart.md). Each point's
    summary names the checkpoint and holds only the windows after it; a missing source is
    refused before anything is made."""

    def test_points_branch_from_the_checkpoint(self):
        tmp = tempfile.mkdtemp(prefix="partita-tools-from-")
        setup_env(tmp)
        try:
            case = fixed_pressure_case(ARGS.source, os.path.join(tmp, "case.toml"))
            src = os.path.join(tmp, "source")
            r = subprocess.run([ARGS.fsi, "run", case, "--quiet", "--run-dir", src,
                                "--set", "run.end_time=0.04", "--set", "run.window_size=0.01",
                                "--set", "run.checkpoint_interval=2"],
                               capture_output=True, text=True, timeout=100)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            out = os.path.join(tmp, "sweep")
            cmd = [ARGS.fsi, "sweep", case, "--jobs", "2", "--out", out, "--from", src,
                   "--vary", "coupling.acceleration.kind=aitken,iqn-ils",
                   "--set", "run.end_time=0.07", "--set", "run.window_size=0.01"]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=100)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            for i in range(2):
                with open(os.path.join(out, "points", f"{i:04d}", "summary.json")) as f:
                    summary = json.load(f)
                self.assertEqual(summary["status"], "completed")
                # The newest checkpoint is w2 (the finished run writes none at its end).
                self.assertEqual(summary["branched_from"]["window"], 2)
                self.assertEqual(summary["windows"], 5)  # windows 3-7, t = 0.02 to 0.07
                with open(os.path.join(out, "points", f"{i:04d}.cpu")) as f:
                    self.assertGreater(float(f.read()), 0.0)  # fsi, coupler and participants
            rows = read_rows(os.path.join(out, "results.csv"))
            self.assertTrue(all(float(r["cpu_seconds"]) > 0.0 for r in rows))
            gone = subprocess.run(cmd[:7] + ["--from", os.path.join(tmp, "nothing")] + cmd[9:],
                                  capture_output=True, text=True, timeout=60)
            self.assertEqual(gone.returncode, 1, gone.stdout + gone.stderr)
            self.assertIn("no such checkpoint or run folder", gone.stderr)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


class ExplicitOutcomes(unittest.TestCase):
    """A completed explicit run is not "converged": the sweep records it as stable or growing.
    Explicit coupling of the fixed-pressure tube is stable for E above 4 (0.01/dt)^2 E_GS,
    1.83e6 Pa at dt = 0.01 (docs/tube_stability.md); the stability map measured a growth of
    1.014 per window at 1.778e6 (cases/tube_stability_map/stability_map.csv) and a decaying
    history at 5.62e6. Same kick and 60 windows as cases/tube_stability_map/make.sh."""

    def test_stable_and_growing(self):
        tmp = tempfile.mkdtemp(prefix="partita-tools-explicit-")
        setup_env(tmp)
        try:
            case = fixed_pressure_case(ARGS.source, os.path.join(tmp, "case.toml"))
            out = os.path.join(tmp, "sweep")
            cmd = [ARGS.fsi, "sweep", case, "--jobs", "2", "--out", out,
                   "--vary", "participants.solid.settings.young_modulus=1.778e6,5.623e6",
                   "--set", "run.window_size=0.01", "--set", "run.end_time=0.6",
                   "--set", "coupling.scheme=serial-explicit",
                   "--set", "coupling.max_iterations=1",
                   "--set", "participants.fluid.settings.inlet_velocity_amplitude=0",
                   "--set", "participants.fluid.settings.initial_pressure=100"]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=100)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            rows = {r_["participants.solid.settings.young_modulus"]: r_
                    for r_ in read_rows(os.path.join(out, "results.csv"))}
            self.assertEqual(rows["1.778e6"]["outcome"], "growing")
            self.assertEqual(rows["5.623e6"]["outcome"], "stable")
            self.assertGreater(float(rows["1.778e6"]["growth_per_window"]), 1.005)
            self.assertLess(float(rows["5.623e6"]["growth_per_window"]), 1.0)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("which", choices=["unit", "integration"])
    ap.add_argument("--source", required=True)
    ap.add_argument("--fsi")
    ARGS, rest = ap.parse_known_args()
    loader = unittest.TestLoader()
    if ARGS.which == "unit":
        suite = loader.loadTestsFromTestCase(Unit)
    else:
        suite = unittest.TestSuite([loader.loadTestsFromTestCase(Integration),
                                    loader.loadTestsFromTestCase(SweepResume),
                                    loader.loadTestsFromTestCase(SweepFrom),
                                    loader.loadTestsFromTestCase(ExplicitOutcomes)])
    res = unittest.TextTestRunner(verbosity=2).run(suite)
    return 0 if res.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

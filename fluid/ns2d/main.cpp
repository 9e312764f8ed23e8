// partita-fluid2d: the MAC / immersed-boundary fluid program, standalone from a TOML case.
//
//   partita-fluid2d CASE.toml [--cells NXxNY | --spacing H] [--end SECONDS] [--output DIR]
//                   [--initial FIELDS.h5 [--initial-time SECONDS]] [--quiet]
//   partita-fluid2d --check SETTINGS   (a participant's settings, as `fsi check` hands them over)
//
// --initial starts from a snapshot of an earlier run (its velocity and pressure, on this grid
// or interpolated from another one of the same domain, and its time; partita/ns2d/output.hpp):
// a long run continued, or a fine grid started from a coarse grid's developed flow. --end is
// the absolute end time.
//
// Writes DIR/forces.csv (t, dt, drag, lift per unit depth in N/m, Courant number, slip, max
// divergence), DIR/fields_*.h5 + DIR/fields.xmf (velocity, pressure, vorticity for ParaView;
// every [output] fields_every steps and at the end) and DIR/summary.toml (grid, step, cost,
// final forces, errors against [reference]).
// Exit status from the shared table (partita/common/exit_status.hpp): 0 success, 2 a case or
// usage error, 3 a numerical failure, 5 an output that cannot be written, 6 out of memory,
// 128 + N when stopped by signal N (SIGTERM 143, SIGINT 130: the state written, summary.toml
// says `stopped = true`, the last fields_NNNNNN.h5 continues the run with --initial).
// Under `fsi run` (PARTITA_ENDPOINT set) it is a participant of the coupled run instead
// (partita/ns2d/participant.hpp, docs/fluid_ns2d.md "Participant modes").
#include <sys/resource.h>

#include <csignal>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/settings_check.hpp"
#include "partita/common/version.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/output.hpp"
#include "partita/ns2d/participant.hpp"

namespace {

using partita::ns2d::CaseSpec;
using partita::ns2d::Solver;

struct Args {
  std::string case_file;
  std::string cells;
  std::string spacing;
  double end = 0.0;
  std::string output;
  std::string initial;                 // snapshot file, or empty
  std::optional<double> initial_time;  // overrides the snapshot's time attribute
  bool quiet = false;
};

// SIGTERM / SIGINT: the step in progress ends, the state is written (a snapshot to continue
// from with --initial, and summary.toml with `stopped = true`), exit status 128 + the signal.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int sig) { g_stop_signal = sig; }

constexpr const char* kUsage =
    "usage: partita-fluid2d CASE.toml [--cells NXxNY | --spacing H] [--end SECONDS] [--output DIR]\n"
    "                       [--initial FIELDS.h5 [--initial-time SECONDS]] [--quiet]\n";

int usage(const std::string& why) {
  std::cerr << "partita-fluid2d: " << why << "\n" << kUsage << "(--help describes the options)\n";
  return 2;
}

// --help: what each option does, on stdout, exit status 0.
int help() {
  std::cout
      << kUsage
      << "\n"
         "Runs the 2D fluid of CASE.toml alone (rigid bodies; under `fsi run` it is the coupled\n"
         "run's fluid participant instead). Options override the case file:\n"
         "  --cells NXxNY        a uniform grid of NX x NY cells\n"
         "  --spacing H          the spacing (m) at the bodies of a stretched grid ([grid] spacing)\n"
         "  --end SECONDS        the end time ([time] end), absolute, also after --initial\n"
         "  --output DIR         the output folder (default [output] folder, which is relative to\n"
         "                       the case file's folder)\n"
         "  --initial FIELDS.h5  start from a snapshot of an earlier run (fields_NNNNNN.h5): its\n"
         "                       velocity and pressure, interpolated if the grid differs, and time\n"
         "  --initial-time T     the start time instead of the snapshot's `time` attribute\n"
         "  --quiet              no progress lines\n"
         "  -h, --help           this text\n"
         "  --version            the release and git revision of this build\n"
         "Writes DIR/forces.csv, DIR/fields_*.h5 + fields.xmf and DIR/summary.toml.\n"
         "Exit status (the table every Partita program shares): 0 done, 2 case or usage error,\n"
         "3 numerical failure, 5 an output that cannot be written, 6 out of memory, 1 anything\n"
         "else (the message names it), 128 + N stopped by signal N (SIGTERM 143, SIGINT 130;\n"
         "state written: continue with --initial).\n";
  return 0;
}

double cpu_seconds() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

double peak_memory_mb() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return static_cast<double>(r.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

int run(const Args& a) {
  auto spec = partita::ns2d::read_case(partita::Config::load(a.case_file));
  if (!a.cells.empty()) partita::ns2d::override_cells(spec, a.cells);
  if (!a.spacing.empty()) partita::ns2d::override_spacing(spec, a.spacing);
  if (a.end > 0.0) spec.end_time = a.end;
  if (!a.output.empty()) spec.output = a.output;
  std::optional<partita::ns2d::Snapshot> snapshot;
  if (!a.initial.empty()) {
    snapshot = partita::ns2d::read_snapshot(a.initial, a.initial_time);
    // The new run writes forces.csv, summary.toml and fields_*.h5: never over the run it
    // continues (the snapshot itself could be overwritten).
    const auto from = std::filesystem::weakly_canonical(std::filesystem::absolute(a.initial)).parent_path();
    const auto to = std::filesystem::weakly_canonical(std::filesystem::absolute(spec.output));
    if (from == to) {
      throw partita::Error("partita-fluid2d: --output " + spec.output.string() +
                           " is the folder of the snapshot " + a.initial +
                           ": its forces.csv and fields would be overwritten; give another "
                           "--output folder");
    }
    if (!(spec.end_time > snapshot->time)) {
      std::ostringstream os;
      os << "partita-fluid2d: the end time " << spec.end_time << " s is not after the snapshot's "
         << snapshot->time << " s (" << a.initial << "); --end is the absolute end time";
      throw partita::Error(os.str());
    }
  }
  {
    // A read-only case folder (the default output is <case folder>/out): an error naming the
    // folder and the way out, not an uncaught filesystem_error.
    std::error_code ec;
    std::filesystem::create_directories(spec.output, ec);
    if (ec) {
      throw partita::FileError("cannot create the output folder " +
                           spec.output.string() + ": " + ec.message() +
                           ". Give a writable one with --output DIR (or `[output] folder`).");
    }
  }

  const auto wall0 = std::chrono::steady_clock::now();
  auto solver = make_solver(spec);
  Solver& s = *solver;
  if (snapshot) partita::ns2d::start_from_snapshot(s, *snapshot, spec.density);
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  partita::ns2d::FieldWriter fields(spec.output, spec.density);
  std::ofstream csv(spec.output / "forces.csv");
  csv << "time,dt,drag,lift,courant,slip,max_divergence\n";
  csv.precision(10);

  // Steady-state test: relative change of both forces and of the kinetic energy over the last
  // second of flow time (the energy, so that a box or channel without a body, whose forces are
  // zero, is not "steady" at once).
  const auto& vol = s.operators();
  auto kinetic_energy = [&] {  // m^4/s^2 per unit depth and density
    return 0.5 * (s.u().cwiseProduct(s.u()).dot(vol.vol_u) +
                  s.v().cwiseProduct(s.v()).dot(vol.vol_v));
  };
  std::deque<std::array<double, 4>> history;
  double dt = spec.fixed_dt.value_or(0.0);
  double next_report = s.time();
  bool steady = false;
  std::array<double, 2> f{0.0, 0.0};
  double slip = 0.0;
  double first_dt = 0.0;
  std::signal(SIGTERM, request_stop);
  std::signal(SIGINT, request_stop);
  while (s.time() < spec.end_time * (1.0 - 1e-12) && g_stop_signal == 0) {
    if (spec.fixed_dt) {
      // The last step ends at `end` (a fixed dt is the coupler's or the user's: not split).
      dt = std::min(*spec.fixed_dt, spec.end_time - s.time());
      s.check_dt(dt, spec.max_cfl);
    } else {
      // Refactorizing the Helmholtz matrices costs about one step: change dt only when the
      // Courant number leaves [0.7, 1.1] x cfl.
      const double target = s.stable_dt(spec.cfl, spec.velocity_scale);
      if (dt == 0.0 || dt > 1.1 * target || dt < 0.7 * target) dt = target;
      if (first_dt == 0.0) first_dt = dt;
      // The CFL step shrinks with the speed: a thousandfold smaller step than at the start is a
      // flow blowing up, not a resolution need (velocity_scale already bounded the first step).
      if (dt < 1e-3 * first_dt) {
        std::ostringstream os;
        os << "ns2d: the flow is blowing up at t = " << s.time() << " s (step " << s.steps()
           << "): the CFL time step fell to " << dt << " s, below 1/1000 of the first step ("
           << first_dt << " s), so the largest velocity grew a thousandfold; the last forces "
              "are in forces.csv";
        throw partita::NumericalError(os.str());
      }
      // The run ends at `end`: the last one or two steps share what remains, so that none is
      // below dt/2 (a very short last step divides a body's forcing residual by it: measured,
      // the CFD3 D/20 drag at t = 1.6 s came out 0.25 % off with the remainder as one step).
      const double rest = spec.end_time - s.time();
      if (rest <= dt) {
        dt = rest;
      } else if (rest < 2.0 * dt) {
        dt = 0.5 * rest;
      }
    }
    s.step(dt);
    f = s.body_force(spec.density);
    slip = s.max_slip();
    if (s.steps() % spec.forces_every == 0) {
      csv << s.time() << ',' << dt << ',' << f[0] << ',' << f[1] << ',' << s.courant(dt) << ','
          << slip << ',' << s.max_divergence() << '\n';
    }
    if (spec.fields_every > 0 && s.steps() % spec.fields_every == 0) fields.write(s);
    history.push_back({s.time(), f[0], f[1], kinetic_energy()});
    while (history.size() > 2 && history[1][0] <= s.time() - 1.0) history.pop_front();
    if (spec.steady_tolerance > 0.0 && history.front()[0] <= s.time() - 1.0 &&
        s.time() > spec.ramp_time + 1.0) {
      const double scale = std::max(std::abs(f[0]), 1e-300);
      const double dd = std::abs(f[0] - history.front()[1]) / scale;
      const double dl = std::abs(f[1] - history.front()[2]) / scale;
      const double e = history.back()[3];
      const double de = std::abs(e - history.front()[3]) / std::max(e, 1e-300);
      if (dd < spec.steady_tolerance && dl < spec.steady_tolerance &&
          de < spec.steady_tolerance) {
        steady = true;
      }
    }
    if (!a.quiet && (s.time() >= next_report || steady)) {
      std::printf("t = %8.4f s  step %6ld  dt = %.3e s  drag = %.6f  lift = %.6f N/m  CFL %.2f\n",
                  s.time(), s.steps(), dt, f[0], f[1], s.courant(dt));
      std::fflush(stdout);
      csv.flush();
      next_report += spec.end_time / 20.0;
    }
    if (steady) break;
  }
  const bool stopped = g_stop_signal != 0 && s.time() < spec.end_time * (1.0 - 1e-12);
  csv.flush();
  if (spec.fields_every == 0 || s.steps() % spec.fields_every != 0) fields.write(s);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const auto& tm = s.times();

  std::ofstream sum(spec.output / "summary.toml");
  sum.precision(8);
  sum << "partita_version = \"" << partita::version() << "\"\n"
      << "partita_revision = \"" << partita::revision() << "\"\n"
      << "case = \"" << spec.file.string() << "\"\n"
      << "cells = [" << spec.nx << ", " << spec.ny << "]\n"
      << "h = " << partita::ns2d::body_spacing(spec) << "  # m, at the bodies\n"
      << "stretched = " << (spec.stretch_x ? "true" : "false") << "\n"
      << "max_spacing = [" << s.layout().grid().max_hx() << ", " << s.layout().grid().max_hy()
      << "]  # m\n"
      << "dt = " << dt << "  # s, last step\n"
      << "steps = " << s.steps() << "\n"
      << "time = " << s.time() << "  # s\n"
      << "steady = " << (steady ? "true" : "false") << "\n"
      << "stopped = " << (stopped ? "true" : "false")
      << "  # by a signal before the end time; continue with --initial\n"
      << "wall_seconds = " << wall << "\n"
      << "cpu_seconds = " << cpu_seconds() << "  # user + system; wall time counts waiting\n"
      << "setup_seconds = " << setup_s << "\n"
      << "factorize_seconds = " << tm.factorize + s.pressure_factorize_seconds()
      << "  # pressure once, Helmholtz per dt change\n"
      << "seconds_per_step = " << tm.total / std::max(1L, tm.steps) << "\n"
      << "pressure_share = " << tm.pressure / std::max(tm.total, 1e-300) << "\n"
      << "helmholtz_solver = \"" << (s.helmholtz_iterative() ? "cg" : "cholmod")
      << "\"  # the Crank-Nicolson solves at the last step (`[grid] helmholtz_solver`)\n"
      << "peak_memory_mb = " << peak_memory_mb() << "\n"
      << "drag = " << f[0] << "  # N/m\n"
      << "lift = " << f[1] << "  # N/m\n"
      << "slip = " << slip << "  # m/s\n"
      << "max_u = " << s.u().maxCoeff() << "  # m/s, largest x velocity on the faces\n"
      << "kinetic_energy = " << spec.density * kinetic_energy() << "  # J/m\n";
  if (s.layout().bc().pressure_inlet()) {
    sum << "inlet_pressure = " << spec.density * s.inlet_static_pressure()
        << "  # Pa, static, held on the pressure inlet in the next step\n";
  }
  if (!s.sharp_bodies().empty()) {
    std::size_t released = 0, cut = 0;
    for (const auto& b : s.sharp_bodies()) {
      released += b->released_faces();
      cut += b->cut_faces();  // 0 with `continuity = "faces"`
    }
    sum << "decoupled_cells = " << s.decoupled_cells()
        << "  # every face forced by a sharp body: no continuity equation there\n"
        << "decoupled_fluid_cells = " << s.decoupled_cells(true)
        << "  # of those, centre outside the bodies (a mass source each; 0 unless no face could be released)\n"
        << "released_faces = " << released
        << "  # interface faces left to the fluid, one per cell outside that had all faces forced\n"
        << "cut_faces = " << cut
        << "  # forced faces whose side the outline crosses, counted by their fluid part "
           "(`continuity = \"cut\"`)\n";
  }
  if (spec.reference_drag) {
    sum << "drag_error = " << (f[0] - *spec.reference_drag) / *spec.reference_drag << "\n";
  }
  if (spec.reference_lift) {
    sum << "lift_error = " << (f[1] - *spec.reference_lift) / *spec.reference_lift << "\n";
  }
  std::printf(
      "done: %d x %d cells, %ld steps to t = %.4f s (%s), wall %.1f s (cpu %.1f s), %.2f ms/step, "
      "pressure %.0f %%, peak %.0f MB\n       drag = %.6f N/m, lift = %.6f N/m",
      spec.nx, spec.ny, s.steps(), s.time(), steady ? "steady" : stopped ? "stopped" : "end time", wall, cpu_seconds(),
      1e3 * tm.total / std::max(1L, tm.steps), 100.0 * tm.pressure / tm.total, peak_memory_mb(),
      f[0], f[1]);
  if (spec.reference_drag)
    std::printf(", drag error %+.3f %%", 100 * (f[0] / *spec.reference_drag - 1));
  if (spec.reference_lift)
    std::printf(", lift error %+.3f %%", 100 * (f[1] / *spec.reference_lift - 1));
  std::printf("\n");
  if (stopped) {
    char snap[32];
    std::snprintf(snap, sizeof snap, "fields_%06ld.h5", s.steps());
    std::fprintf(stderr,
                 "partita-fluid2d: stopped by signal %d at t = %.6g s (end %.6g s); the state is in "
                 "%s: continue with --initial %s\n",
                 static_cast<int>(g_stop_signal), s.time(), spec.end_time,
                 (spec.output / snap).c_str(), (spec.output / snap).c_str());
    return partita::exit_status::kSignalBase + static_cast<int>(g_stop_signal);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (partita::print_version_if_asked(argc, argv, "partita-fluid2d")) return 0;
  // --check SETTINGS: a participant's settings read as a coupled run reads them.
  if (auto s = partita::check_settings_if_asked(argc, argv, "partita-fluid2d", [](const partita::Config& c) {
        partita::ns2d::read_participant_settings(c);
        partita::ns2d::read_case(c, true);
      }))
    return *s;
  // Under `fsi run` (PARTITA_ENDPOINT set by the launcher): a participant of the coupled run, with
  // the settings file the launcher wrote (PARTITA_SETTINGS; partita/ns2d/participant.hpp).
  if (const char* endpoint = std::getenv("PARTITA_ENDPOINT"); endpoint && *endpoint) {
    const char* name = std::getenv("PARTITA_NAME");
    return partita::run_participant(
        name && *name ? name : "fluid", "partita-fluid2d", [](partita::Participant& participant) {
          return partita::ns2d::run_fluid_participant(participant,
                                                      partita::Config::load_settings());
        });
  }
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string s = argv[k];
    auto value = [&](const char* name) -> std::string {
      if (k + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
      return argv[++k];
    };
    try {
      if (s == "-h" || s == "--help") {
        return help();
      } else if (s == "--cells") {
        a.cells = value("--cells");
      } else if (s == "--spacing") {
        a.spacing = value("--spacing");
      } else if (s == "--end") {
        a.end = std::stod(value("--end"));
      } else if (s == "--output") {
        a.output = value("--output");
      } else if (s == "--initial") {
        a.initial = value("--initial");
      } else if (s == "--initial-time") {
        a.initial_time = std::stod(value("--initial-time"));
      } else if (s == "--quiet") {
        a.quiet = true;
      } else if (!s.empty() && s[0] == '-') {
        return usage("unknown option `" + s + "`");
      } else if (a.case_file.empty()) {
        a.case_file = s;
      } else {
        return usage("more than one case file");
      }
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  if (a.case_file.empty()) return usage("no case file");
  if (a.initial_time && a.initial.empty()) return usage("--initial-time needs --initial FILE");
  try {
    return run(a);
  } catch (const std::bad_alloc& e) {
    std::cerr << "partita-fluid2d: out of memory; use a coarser grid (--cells, [grid] cells or "
                 "spacing)\n";
    return partita::exit_status::of(e);
  } catch (const std::exception& e) {
    std::cerr << "partita-fluid2d: " << e.what() << "\n";
    return partita::exit_status::of(e);
  }
}

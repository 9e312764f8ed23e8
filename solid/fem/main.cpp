// partita-solid: the nonlinear finite-element solid, standalone.
//
//   partita-solid <case.toml> [--table solid] [--output DIR]
//   partita-solid --check SETTINGS   (a participant's settings, as `fsi check` hands them over)
//
// Standalone runs write a run folder laid out as `fsi run`'s (partita/fem/run_record.hpp):
// <case dir>/runs/<name>-<UTC time>/ by default, or DIR; case.toml, solid.log, points.csv,
// fields.h5 + fields.xmf, summary.json.
//
// Reads the settings table (`solid` by default; a dotted path such as
// `participants.solid.settings` also works; under `fsi run`, PARTITA_SETTINGS names a file whose
// root is the settings), meshes or reads the mesh, solves, prints the output points after each
// load step and writes them to DIR/points.csv. Exit status from the shared table
// (partita/common/exit_status.hpp): 0 success, 2 a case error, 3 a numerical failure, 5 an output
// that cannot be written, 6 out of memory, 1 anything else.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/settings_check.hpp"
#include "partita/common/version.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/contact.hpp"
#include "partita/fem/field_output.hpp"
#include "partita/fem/ida_integrator.hpp"
#include "partita/fem/participant.hpp"
#include "partita/fem/run_record.hpp"
#include "partita/interfaces/participant.hpp"

namespace {

// The standalone run's folder record; it outlives run() so that main's error path can write
// the error into summary.json.
std::unique_ptr<partita::fem::RunRecord> g_record;

partita::Config settings_table(const partita::Config& root, const std::string& dotted) {
  partita::Config c = root;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key =
        dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    c = c.table(key);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return c;
}

int run(int argc, char** argv) {
  using namespace partita;
  using namespace partita::fem;
  std::filesystem::path file, output;
  std::string table = "solid";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--table" || a == "--output") && i + 1 < argc) {
      if (a == "--table") {
        table = argv[++i];
      } else {
        output = argv[++i];
      }
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: partita-solid <case.toml> [--table solid] [--output DIR]\n"
                   "       partita-solid --version\n";
      return 0;
    } else if (file.empty()) {
      file = a;
    } else {
      throw Error("unexpected argument `" + a +
                  "`; usage: partita-solid <case.toml> [--table solid] [--output DIR]");
    }
  }
  const char* env = std::getenv("PARTITA_SETTINGS");
  const bool launched = env && *env;
  if (!launched && file.empty())
    throw Error("usage: partita-solid <case.toml> [--table solid] [--output DIR]");
  const Config root = launched ? Config::load_settings(file) : Config::load(file);
  const Config settings = launched ? root : settings_table(root, table);
  // Standalone: the run folder (under fsi without a coupler endpoint: --output or here).
  std::unique_ptr<RunRecord>& record = g_record;
  if (!launched) {
    record = std::make_unique<RunRecord>(file, output);
    output = record->dir();
  } else if (output.empty()) {
    output = ".";
  }

  const auto t0 = std::chrono::steady_clock::now();
  SolidCase sc = setup_solid_case(settings);
  const auto t1 = std::chrono::steady_clock::now();
  const Model& model = *sc.model;
  std::cout << "partita-solid: " << model.num_elements() << " elements, "
            << model.mesh().nodes.size() << " nodes, " << model.num_free() << " free DOFs"
            << std::endl;
  if (record) {
    std::cout << "partita-solid: run folder " << output.string() << std::endl;
    record->set("analysis", sc.analysis == Analysis::dynamic ? "dynamic" : "static");
    record->set("dimension", static_cast<long>(model.dim()));
    record->set("elements", static_cast<long>(model.num_elements()));
    record->set("nodes", static_cast<long>(model.mesh().nodes.size()));
    record->set("free_dofs", static_cast<long>(model.num_free()));
    record->set("setup_seconds", std::chrono::duration<double>(t1 - t0).count());
  }

  std::filesystem::create_directories(output);
  long history_steps = 0;  // time steps (dynamic) or load steps (static) taken
  std::ofstream csv(output / sc.points_csv);
  if (!csv) throw Error("cannot write " + (output / sc.points_csv).string());
  const int d = model.dim();
  const char* comp[3] = {"ux", "uy", "uz"};
  const bool dynamic = sc.analysis == Analysis::dynamic;
  csv << (dynamic ? "time" : "step,load_factor") << ",newton_iterations";
  for (const auto& p : sc.probes)
    for (int k = 0; k < d; ++k) csv << "," << p.name << "_" << comp[k];
  csv << "\n" << std::setprecision(12);
  auto write_points = [&](const Eigen::VectorXd& u, bool echo) {
    for (const auto& p : sc.probes) {
      if (echo) std::cout << "  " << p.name << ":";
      for (int k = 0; k < d; ++k) {
        const double v = p.value(u, d, k);
        csv << "," << v;
        if (record) record->set(p.name + "_" + comp[k], v);  // the last values, m
        if (echo) std::cout << " " << comp[k] << " = " << std::setprecision(9) << v;
      }
      if (echo) std::cout << " m\n";
    }
    csv << "\n";
  };
  // Reaction force and moment per Dirichlet group (reactions.hpp): reactions.csv and the log.
  std::unique_ptr<Reactions> reactions;
  std::ofstream rcsv;
  if (!sc.reactions_csv.empty() && !sc.dirichlet.empty()) {
    reactions = std::make_unique<Reactions>(
        model, sc.dirichlet,
        Eigen::Vector3d(sc.reactions_point[0], sc.reactions_point[1], sc.reactions_point[2]));
    rcsv.open(output / sc.reactions_csv);
    if (!rcsv) throw Error("cannot write " + (output / sc.reactions_csv).string());
    rcsv << (dynamic ? "time" : "step,load_factor") << reactions->csv_header() << "\n";
  }
  // lead: the row's first columns ("step,load_factor" or "time").
  auto write_reactions = [&](const std::string& lead, const Eigen::VectorXd& residual,
                             const Eigen::VectorXd& u, bool echo) {
    if (!reactions) return;
    const auto values = reactions->evaluate(residual, u);
    rcsv << lead << reactions->csv_row(values) << "\n";
    const char* fc[3] = {"Fx", "Fy", "Fz"};
    const char* mc[3] = {"Mx", "My", "Mz"};
    for (const Reaction& r : values) {
      for (int k = 0; k < d; ++k) {
        if (record) record->set(r.group + "_" + fc[k], r.force(k));
      }
      for (int k = d == 3 ? 0 : 2; k < 3; ++k) {
        if (record) record->set(r.group + "_" + mc[k], r.moment(k));
      }
      if (!echo) continue;
      std::cout << "  reaction " << r.group << ": F = (" << std::setprecision(9);
      for (int k = 0; k < d; ++k) std::cout << (k ? ", " : "") << r.force(k);
      std::cout << (d == 2 ? ") N/m, Mz = " : ") N, M = (");
      if (d == 2) {
        std::cout << r.moment(2) << " N m/m\n";
      } else {
        std::cout << r.moment(0) << ", " << r.moment(1) << ", " << r.moment(2) << ") N m\n";
      }
    }
  };
  auto lead_of = [](double a, double b, bool two) {
    std::ostringstream os;
    os << std::setprecision(12) << a;
    if (two) os << "," << b;
    return os.str();
  };
  std::unique_ptr<FieldWriter> fields;
  if (!sc.fields.empty()) fields = std::make_unique<FieldWriter>(model, output / sc.fields);
  int analyses = 0, factorizations = 0;
  long newton_sum = 0;  // Newton iterations of the whole run
  LinearSolverKind used = LinearSolverKind::cholmod;
  std::string ida_summary;
  if (dynamic) {
    // generalized-alpha: one step per time_step; IDA: adaptive steps, state interpolated at the
    // output times n * time_step (IDA stops exactly at end_time).
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
    std::unique_ptr<GeneralizedAlpha> ga_ptr;
    std::unique_ptr<IdaIntegrator> ida;
    if (sc.integrator == DynamicIntegrator::ida) {
      ida = std::make_unique<IdaIntegrator>(model, sc.loads.force, sc.ida);
      ida->start(zero, zero);
      ida->set_stop_time(sc.end_time);
    } else {
      ga_ptr = std::make_unique<GeneralizedAlpha>(model, sc.loads.force, sc.dynamics);
      ga_ptr->start(zero, zero);
    }
    auto U = [&]() -> const Eigen::VectorXd& { return ida ? ida->u() : ga_ptr->u(); };
    auto V = [&]() -> const Eigen::VectorXd& { return ida ? ida->v() : ga_ptr->v(); };
    auto A = [&]() -> const Eigen::VectorXd& { return ida ? ida->a() : ga_ptr->a(); };
    auto T = [&]() { return ida ? ida->time() : ga_ptr->time(); };
    auto dynamic_reactions = [&](bool echo) {
      if (reactions)
        write_reactions(lead_of(T(), 0.0, false),
                        Reactions::dynamic_residual(model, U(), V(), A(), sc.loads.force), U(),
                        echo);
    };
    csv << 0.0 << "," << 0;
    write_points(U(), false);
    dynamic_reactions(false);
    if (fields) fields->write(0.0, {{"displacement", &U()}, {"velocity", &V()}});
    const auto steps = static_cast<long>(std::llround(sc.end_time / sc.dynamics.time_step));
    std::vector<double> history_t{0.0};
    std::vector<std::vector<double>> history(sc.probes.size() * static_cast<std::size_t>(d),
                                             std::vector<double>{0.0});
    long newton_total = 0;
    for (long n = 1; n <= steps; ++n) {
      long iterations = 0;  // Newton iterations of this step (IDA: since the last output time)
      if (ida) {
        ida->advance_to(n == steps ? sc.end_time : static_cast<double>(n) * sc.dynamics.time_step);
        iterations = ida->stats().nonlinear_iterations - newton_total;
        newton_total += iterations;
      } else {
        iterations = static_cast<long>(ga_ptr->step().residuals.size()) - 1;
      }
      newton_sum += iterations;
      history_t.push_back(T());
      ++history_steps;
      for (std::size_t p = 0; p < sc.probes.size(); ++p)
        for (int k = 0; k < d; ++k)
          history[p * d + k].push_back(sc.probes[p].value(U(), d, k));
      if (n % sc.output_every == 0 || n == steps) {
        csv << T() << "," << iterations;
        const bool echo = n == steps || n % (100L * sc.output_every) == 0;
        if (echo) {
          std::cout << "t = " << T() << " s, " << iterations << " Newton iterations";
          if (ida) {
            const IdaStatistics st = ida->stats();
            std::cout << " (IDA: " << st.steps << " steps so far, order " << st.last_order
                      << ", step " << st.last_step << " s)";
          }
          std::cout << "\n";
        }
        write_points(U(), echo);
        dynamic_reactions(echo);
      }
      if (fields && (n % sc.fields_every == 0 || n == steps)) {
        fields->write(T(), {{"displacement", &U()}, {"velocity", &V()}});
      }
    }
    if (ida) {
      const IdaStatistics st = ida->stats();
      std::ostringstream os;
      os << "IDA: " << st.steps << " steps, " << st.residual_evals << " residuals, "
         << st.jacobian_evals << " Jacobians (KLU), " << st.nonlinear_iterations
         << " Newton iterations, " << st.error_test_failures << " error-test failures, "
         << st.nonlinear_failures << " Newton failures, last order " << st.last_order
         << ", last step " << st.last_step << " s\n";
      ida_summary = os.str();
    } else {
      analyses = ga_ptr->symbolic_analyses();
      factorizations = ga_ptr->factorizations();
    }
    // Periodic statistics of each output point over the last period of its y component
    // (Turek-Hron convention; u_x oscillates at twice the frequency).
    for (std::size_t p = 0; p < sc.probes.size(); ++p) {
      try {
        const PeriodicStats sy = periodic_stats(history_t, history[p * d + 1]);
        for (int k = 0; k < d; ++k) {
          const PeriodicStats st =
              k == 1 ? sy : periodic_stats(history_t, history[p * d + k], sy.last_period);
          std::cout << sc.probes[p].name << " " << comp[k] << ": mean " << st.mean
                    << " m, amplitude " << st.amplitude << " m over the last period ["
                    << sy.last_period[0] << ", " << sy.last_period[1] << "] s\n";
        }
        std::cout << sc.probes[p].name << " frequency (uy): " << sy.frequency
                  << " Hz (last period), " << sy.mean_frequency << " Hz (mean of " << sy.periods
                  << " periods)\n";
      } catch (const Error& e) {
        std::cout << sc.probes[p].name << ": no periodic statistics (" << e.what() << ")\n";
      }
    }
  } else {
    int step = 0;
    auto observer = [&](const StepReport& rep, const Eigen::VectorXd& u) {
      ++step;
      ++history_steps;
      newton_sum += static_cast<long>(rep.residuals.size()) - 1;
      csv << step << "," << rep.load_factor << "," << rep.residuals.size() - 1;
      std::cout << "step " << step << " load factor " << rep.load_factor << ": "
                << rep.residuals.size() - 1 << " Newton iterations, |r| " << std::scientific
                << std::setprecision(3) << rep.residuals.front() << " -> " << rep.residuals.back()
                << std::defaultfloat << "\n";
      if (rep.cutbacks > 0 || rep.multiplier_updates > 0)
        std::cout << "  " << rep.cutbacks << " cutbacks, " << rep.multiplier_updates
                  << " augmented-Lagrange updates\n";
      for (const auto& c : model.contacts()) {
        const ContactSummary cs = c->summary(u);
        std::cout << "  " << c->options().name << ": force (" << cs.force(0) << ", "
                  << cs.force(1) << (d == 3 ? ", " + std::to_string(cs.force(2)) : "") << ") "
                  << (d == 2 ? "N/m" : "N") << ", " << cs.active_points << " of " << cs.points
                  << " points pressed, penetration " << cs.max_penetration << " m\n";
      }
      write_points(u, true);
      if (reactions)
        write_reactions(lead_of(step, rep.load_factor, true),
                        Reactions::static_residual(model, u, sc.loads.force, rep.load_factor), u,
                        true);
      if (fields) fields->write(rep.load_factor, {{"displacement", &u}});
    };
    const StaticResult res = solve_static(model, sc.loads, sc.statics, observer);
    analyses = res.symbolic_analyses;
    factorizations = res.factorizations;
    used = res.linear_solver;
  }
  const auto t2 = std::chrono::steady_clock::now();
  if (!ida_summary.empty()) {
    std::cout << ida_summary;
  } else {
    std::cout << "linear solver: " << (used == LinearSolverKind::umfpack ? "UMFPACK" : "CHOLMOD")
              << ", " << analyses << " symbolic analysis, " << factorizations
              << " factorizations\n";
  }
  std::cout << "wall time: setup " << std::chrono::duration<double>(t1 - t0).count() << " s, solve "
            << std::chrono::duration<double>(t2 - t1).count() << " s\n";
  if (record) {
    // Static: the load steps taken (more than static.load_steps after cutbacks).
    record->set(dynamic ? "time_steps" : "load_steps", history_steps);
    record->set("newton_iterations", newton_sum);
    record->set("factorizations", static_cast<long>(factorizations));
    record->set("solve_seconds", std::chrono::duration<double>(t2 - t1).count());
    record->finish();
    record.reset();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (partita::print_version_if_asked(argc, argv, "partita-solid")) return 0;
  // --check SETTINGS: a participant's settings read and its case set up as a coupled run does.
  if (auto s = partita::check_settings_if_asked(argc, argv, "partita-solid", [](const partita::Config& c) {
        partita::fem::setup_participant_case(c, partita::fem::read_participant_settings(c));
      }))
    return *s;
  // Under `fsi run` (PARTITA_ENDPOINT set by the launcher): a participant of the coupled run,
  // in the mode of the settings' [participant] table (partita/fem/participant.hpp).
  if (const char* endpoint = std::getenv("PARTITA_ENDPOINT"); endpoint && *endpoint) {
    const char* name = std::getenv("PARTITA_NAME");
    return partita::run_participant(
        name && *name ? name : "solid", "partita-solid", [](partita::Participant& participant) {
          return partita::fem::run_solid_participant(participant,
                                                     partita::Config::load_settings());
        });
  }
  try {
    return run(argc, argv);
  } catch (const partita::Error& e) {
    std::cerr << "partita-solid: error: " << e.what() << "\n";
    if (g_record) g_record->finish(e.what());
    g_record.reset();
    return partita::exit_status::of(e);
  } catch (const std::exception& e) {
    std::cerr << "partita-solid: internal error: " << e.what() << "\n";
    if (g_record) g_record->finish(std::string("internal error: ") + e.what());
    g_record.reset();
    return partita::exit_status::of(e);
  }
}

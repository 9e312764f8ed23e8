// partita-solid: the nonlinear finite-element solid, standalone.
//
//   partita-solid <case.toml> [--table solid] [--output DIR]
//
// Reads the settings table (`solid` by default; a dotted path such as
// `participants.solid.settings` also works; under `fsi run`, PARTITA_SETTINGS names a file whose
// root is the settings), meshes or reads the mesh, solves, prints the output points after each
// load step and writes them to DIR/points.csv. Exit 0 on success, 1 on a user or numerical error.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/field_output.hpp"

namespace {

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
  std::filesystem::path file, output = ".";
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
      std::cout << "usage: partita-solid <case.toml> [--table solid] [--output DIR]\n";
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

  const auto t0 = std::chrono::steady_clock::now();
  SolidCase sc = setup_solid_case(settings);
  const auto t1 = std::chrono::steady_clock::now();
  const Model& model = *sc.model;
  std::cout << "partita-solid: " << model.num_elements() << " elements, "
            << model.mesh().nodes.size() << " nodes, " << model.num_free() << " free DOFs"
            << std::endl;

  std::filesystem::create_directories(output);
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
        const double v = u(static_cast<Eigen::Index>(p.node) * d + k);
        csv << "," << v;
        if (echo) std::cout << " " << comp[k] << " = " << std::setprecision(9) << v;
      }
      if (echo) std::cout << " m\n";
    }
    csv << "\n";
  };
  std::unique_ptr<FieldWriter> fields;
  if (!sc.fields.empty()) fields = std::make_unique<FieldWriter>(model, output / sc.fields);
  int analyses = 0, factorizations = 0;
  LinearSolverKind used = LinearSolverKind::cholmod;
  if (dynamic) {
    GeneralizedAlpha ga(model, sc.loads.force, sc.dynamics);
    ga.start(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs())),
             Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs())));
    csv << 0.0 << "," << 0;
    write_points(ga.u(), false);
    if (fields) fields->write(0.0, {{"displacement", &ga.u()}, {"velocity", &ga.v()}});
    const auto steps = static_cast<long>(std::llround(sc.end_time / sc.dynamics.time_step));
    std::vector<double> history_t{0.0};
    std::vector<std::vector<double>> history(sc.probes.size() * static_cast<std::size_t>(d),
                                             std::vector<double>{0.0});
    for (long n = 1; n <= steps; ++n) {
      const StepReport rep = ga.step();
      history_t.push_back(ga.time());
      for (std::size_t p = 0; p < sc.probes.size(); ++p)
        for (int k = 0; k < d; ++k)
          history[p * d + k].push_back(
              ga.u()(static_cast<Eigen::Index>(sc.probes[p].node) * d + k));
      if (n % sc.output_every == 0 || n == steps) {
        csv << ga.time() << "," << rep.residuals.size() - 1;
        const bool echo = n == steps || n % (100L * sc.output_every) == 0;
        if (echo)
          std::cout << "t = " << ga.time() << " s, " << rep.residuals.size() - 1
                    << " Newton iterations\n";
        write_points(ga.u(), echo);
      }
      if (fields && (n % sc.fields_every == 0 || n == steps)) {
        fields->write(ga.time(), {{"displacement", &ga.u()}, {"velocity", &ga.v()}});
      }
    }
    analyses = ga.symbolic_analyses();
    factorizations = ga.factorizations();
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
      csv << step << "," << rep.load_factor << "," << rep.residuals.size() - 1;
      std::cout << "step " << step << " load factor " << rep.load_factor << ": "
                << rep.residuals.size() - 1 << " Newton iterations, |r| " << std::scientific
                << std::setprecision(3) << rep.residuals.front() << " -> " << rep.residuals.back()
                << std::defaultfloat << "\n";
      write_points(u, true);
      if (fields) fields->write(rep.load_factor, {{"displacement", &u}});
    };
    const StaticResult res = solve_static(model, sc.loads, sc.statics, observer);
    analyses = res.symbolic_analyses;
    factorizations = res.factorizations;
    used = res.linear_solver;
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::cout << "linear solver: " << (used == LinearSolverKind::umfpack ? "UMFPACK" : "CHOLMOD")
            << ", " << analyses << " symbolic analysis, " << factorizations << " factorizations\n"
            << "wall time: setup " << std::chrono::duration<double>(t1 - t0).count() << " s, solve "
            << std::chrono::duration<double>(t2 - t1).count() << " s\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const partita::Error& e) {
    std::cerr << "partita-solid: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "partita-solid: internal error: " << e.what() << "\n";
    return 2;
  }
}

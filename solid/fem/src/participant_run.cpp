// partita-solid's coupled loop (partita/fem/participant.hpp): declares the interface points,
// exchanges the fields of its mode window by window, and saves or restores its state when the
// coupler asks (implicit coupling).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/fem/field_output.hpp"
#include "partita/fem/participant.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/interfaces/run_folder.hpp"

namespace partita::fem {

namespace {

std::span<const double> span_of(const std::vector<double>& v) { return {v.data(), v.size()}; }

// A file of this participant in the run folder (PARTITA_RUN_DIR, else the working folder).
std::filesystem::path run_file(const std::string& suffix) {
  return participant_file("solid", suffix);
}

// The Welcome's spec of `field` must have `components` per point; otherwise an error saying
// which [[coupling.exchange]] to change.
void check_components(const std::vector<wire::FieldSpec>& specs, const std::string& field,
                      std::uint32_t components, const char* direction) {
  for (const auto& s : specs) {
    if (s.name != field) continue;
    if (s.components != components)
      throw Error("field `" + field + "` (" + direction + " by the solid) has " +
                  std::to_string(s.components) + " component(s) per point in the case, the solid " +
                  (std::string(direction) == "read" ? "needs " : "writes ") +
                  std::to_string(components) + ": set components = " + std::to_string(components) +
                  " in its [[coupling.exchange]]");
  }
}

// The accepted windows' output in the run folder (PARTITA_RUN_DIR, else the working folder):
// `<name>.<points_csv>` (window, time, u of each [[output.points]] probe) and, with
// output.fields, `<name>.<fields>.h5/.xmf` every fields_every windows. A restart keeps the CSV
// rows of the windows before it and writes its fields to `<name>.<fields>_from_w<N>`.
class WindowOutput {
 public:
  WindowOutput(const SolidCase& sc, bool restarted, std::uint64_t window) : sc_(sc) {
    std::string header = "window,time";
    for (const auto& p : sc.probes)
      for (const char* c : {"ux", "uy"}) header += "," + p.name + "_" + c;
    open_window_csv(csv_, run_file(sc.points_csv), header, restarted, window, 12);
    if (!sc.fields.empty()) {
      std::string stem = sc.fields;
      if (restarted) stem += "_from_w" + std::to_string(window);
      fields_ = std::make_unique<FieldWriter>(*sc.model, run_file(stem));
    }
  }
  void write(std::uint64_t window, double t, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
    csv_ << window << "," << t;
    for (const auto& p : sc_.probes)
      for (int k = 0; k < 2; ++k) csv_ << "," << p.value(u, 2, k);
    csv_ << "\n";
    csv_.flush();
    if (!csv_) throw Error("writing the solid's points CSV failed (disk full?)");
    if (fields_ && (window + 1) % static_cast<std::uint64_t>(sc_.fields_every) == 0)
      fields_->write(t, {{"displacement", &u}, {"velocity", &v}});
  }

 private:
  const SolidCase& sc_;
  std::ofstream csv_;
  std::unique_ptr<FieldWriter> fields_;
};

// The declared points, in the order of the mesh the solid declares, for a partner that must
// declare identical points (the coupler has no mapping yet): `<name>.interface.csv` in the run
// folder, x, y, weight and (Dirichlet-Neumann) the outward normal.
void write_points(const std::vector<double>& xy, const std::vector<double>& weights,
                  const std::vector<double>* normals) {
  write_interface_points(run_file("interface.csv"), xy, weights, normals);
}

// initialize() with the fields of this mode named in any error about them; after it, every field
// the case sends the solid must be one it reads.
void initialize(Participant& p, const std::string& mode, const std::string& read,
                const std::string& writes) {
  const std::string fields = "partita-solid in participant.mode = \"" + mode + "\" reads `" + read +
                             "` and writes " + writes +
                             "; change the case's [[coupling.exchange]] entries to match";
  try {
    p.initialize();
  } catch (const CommunicationError&) {
    throw;
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + ". " + fields);
  }
  for (const auto& s : p.reads())
    if (s.name != read)
      throw Error("the case sends the solid field `" + s.name + "`, which it does not read. " +
                  fields);
  bool found = false;
  for (const auto& s : p.reads()) found = found || s.name == read;
  if (!found) throw Error("the case sends the solid no `" + read + "`. " + fields);
}

// After initialize(): a restarted run continues from the state the coupler handed back.
template <class Solid>
void restore_if_restarted(const Participant& p, Solid& solid) {
  if (!p.restarted()) return;
  solid.restore_state(p.restored_state(), p.window());
  std::cout << "partita-solid: restarted at window " << p.window() << ", t = " << p.time() << " s"
            << std::endl;
}

int run_dirichlet_neumann(Participant& p, SolidCase& sc, const ParticipantSettings& ps,
                          const Config& settings) {
  DirichletNeumannSolid solid(sc, ps, settings);
  std::cout << "partita-solid: Dirichlet-Neumann participant, " << solid.points()
            << " interface nodes on `" << ps.interface_group << "`, " << sc.model->num_free()
            << " free DOFs" << std::endl;
  const std::vector<double> normals = solid.normals();
  write_points(solid.coordinates(), solid.weights(), &normals);
  p.add_mesh("interface", 2, span_of(solid.coordinates()));
  // The wetted boundary's segments, so the coupler can project onto them (docs/mapping.md).
  const std::vector<std::uint32_t> segments = solid.segments();
  if (!segments.empty()) p.set_mesh_cells("interface", 2, segments);
  p.write("displacement", span_of(solid.displacement()));
  p.write("velocity", span_of(solid.velocity()));
  if (ps.geometry_fields) {
    p.write("normal", span_of(solid.normals()));
    p.write("weight", span_of(solid.weights()));
  }
  p.declare_restartable();
  const std::string read = solid.reads_field();
  initialize(p, "dirichlet-neumann", read,
             ps.geometry_fields ? "`displacement`, `velocity`, `normal` and `weight`"
                                : "`displacement` and `velocity` (`normal` and `weight` too with "
                                  "participant.geometry_fields = true)");
  check_components(p.reads(), read, 2, "read");
  for (const char* f : {"displacement", "velocity", "normal"})
    check_components(p.writes(), f, 2, "written");
  check_components(p.writes(), "weight", 1, "written");
  solid.start(p.window_size());
  restore_if_restarted(p, solid);
  WindowOutput output(sc, p.restarted(), p.window());
  while (p.ongoing()) {
    if (p.requires_saving_state()) p.save_state(solid.save_state(p.window()));
    if (p.requires_writing_checkpoint()) solid.save_checkpoint();
    const std::uint64_t window = p.window();
    solid.solve_window(p.read(read));
    p.write("displacement", span_of(solid.displacement()));
    p.write("velocity", span_of(solid.velocity()));
    p.advance(p.window_size());
    if (p.requires_reading_checkpoint()) {
      solid.restore_checkpoint();
    } else if (p.window_complete()) {
      const auto& ga = solid.integrator();
      output.write(window, ga.time(), ga.u(), ga.v());
    }
  }
  p.finalize();
  std::cout << "partita-solid: done at t = " << solid.integrator().time() << " s" << std::endl;
  return 0;
}

int run_immersed(Participant& p, SolidCase& sc, const ParticipantSettings& ps,
                 const Config& settings) {
  ImmersedSolid solid(sc, ps, settings);
  std::cout << "partita-solid: IFEM participant ("
            << (ps.mode == CouplingMode::ifem ? "interaction force" : "internal force only")
            << "), " << solid.points() << " nodes" << std::endl;
  write_points(solid.coordinates(), solid.weights(), nullptr);
  p.add_mesh("solid", 2, span_of(solid.coordinates()));
  p.write("force", span_of(solid.force()));
  if (ps.geometry_fields) p.write("weight", span_of(solid.weights()));
  p.declare_restartable();
  initialize(p, ps.mode == CouplingMode::ifem ? "ifem" : "ifem-semi-implicit", "velocity",
             ps.geometry_fields ? "`force` and `weight`"
                                : "`force` (`weight` too with participant.geometry_fields = true)");
  check_components(p.reads(), "velocity", 2, "read");
  check_components(p.writes(), "force", 2, "written");
  check_components(p.writes(), "weight", 1, "written");
  restore_if_restarted(p, solid);
  WindowOutput output(sc, p.restarted(), p.window());
  while (p.ongoing()) {
    if (p.requires_saving_state()) p.save_state(solid.save_state(p.window()));
    if (p.requires_writing_checkpoint()) solid.save_checkpoint();
    const std::uint64_t window = p.window();
    solid.solve_window(p.read("velocity"), p.window_size());
    p.write("force", span_of(solid.force()));
    p.advance(p.window_size());
    if (p.requires_reading_checkpoint()) {
      solid.restore_checkpoint();
    } else if (p.window_complete()) {
      output.write(window, solid.time(), solid.u(), solid.v());
    }
  }
  p.finalize();
  std::cout << "partita-solid: done at t = " << solid.time() << " s" << std::endl;
  return 0;
}

}  // namespace

int run_solid_participant(Participant& participant, const Config& settings) {
  const ParticipantSettings ps = read_participant_settings(settings);
  SolidCase sc = setup_participant_case(settings, ps);
  if (ps.mode == CouplingMode::dirichlet_neumann)
    return run_dirichlet_neumann(participant, sc, ps, settings);
  return run_immersed(participant, sc, ps, settings);
}

}  // namespace partita::fem

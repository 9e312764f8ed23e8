// partita-fluid2d's coupled loop (partita/ns2d/participant.hpp): declares the coupled body's
// points, exchanges the fields of its mode window by window, saves and restores its state when
// the coupler asks, and writes the accepted windows to the run folder.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/interfaces/run_folder.hpp"
#include "partita/ns2d/output.hpp"
#include "partita/ns2d/participant.hpp"

namespace partita::ns2d {

namespace {

std::span<const double> span_of(const std::vector<double>& v) { return {v.data(), v.size()}; }

// A file of this participant in the run folder.
std::filesystem::path run_file(const std::string& suffix) {
  return participant_file("fluid", suffix);
}

// `<name>.forces.csv` header: window, time (s, the window's end), per [[body]] in case order
// `body<k>_fx,body<k>_fy` (k from 1; the fluid's force on it, N/m, window average), the total
// over all bodies `fx,fy` (Turek-Hron's drag and lift: cylinder + flag), then the fluid's
// momentum (N s/m), Courant number, slip (m/s), substeps.
std::string forces_header(std::size_t bodies) {
  std::string h = "window,time";
  for (std::size_t b = 1; b <= bodies; ++b)
    h += ",body" + std::to_string(b) + "_fx,body" + std::to_string(b) + "_fy";
  return h + ",fx,fy,momentum_x,momentum_y,courant,slip,substeps";
}

// `<name>.forces.csv`: one row per accepted window (written after the coupler accepted it, so an
// iteration it repeats leaves none), flushed; a restart keeps the rows of the windows before it.
// Fields every `fields_every` windows in `<name>.fields/` (a restart: `_from_w<N>`).
class WindowOutput {
 public:
  WindowOutput(const ParticipantSettings& ps, const CaseSpec& spec, bool restarted,
               std::uint64_t window)
      : every_(ps.fields_every) {
    open_window_csv(csv_, run_file("forces.csv"), forces_header(spec.bodies.size()), restarted,
                    window, 17);
    const double density = spec.density;
    if (every_ > 0) {
      std::string stem = "fields";
      if (restarted) stem += "_from_w" + std::to_string(window);
      const auto folder = run_file(stem);
      std::filesystem::create_directories(folder);
      fields_ = std::make_unique<FieldWriter>(folder, density);
    }
  }
  void write(std::uint64_t window, const CoupledFluid& f) {
    const auto total = f.total_body_force();
    const auto mom = f.momentum();
    csv_ << window << "," << f.solver().time();
    for (const auto& b : f.body_forces()) csv_ << "," << b[0] << "," << b[1];
    csv_ << "," << total[0] << "," << total[1] << "," << mom[0] << "," << mom[1] << ","
         << f.courant() << "," << f.slip() << "," << f.substeps() << "\n";
    csv_.flush();
    if (!csv_) throw Error("writing the fluid's forces.csv failed (disk full?)");
    if (fields_ && (window + 1) % static_cast<std::uint64_t>(every_) == 0) fields_->write(f.solver());
  }

 private:
  int every_;
  std::ofstream csv_;
  std::unique_ptr<FieldWriter> fields_;
};

// Every field is a 2D vector but `weight` (one arc length per point).
void check_components(const std::vector<wire::FieldSpec>& specs, const char* direction) {
  for (const auto& s : specs) {
    const std::uint32_t want = s.name == "weight" ? 1 : 2;
    if (s.components != want)
      throw Error("field `" + s.name + "` (" + direction + " by the fluid) has " +
                  std::to_string(s.components) + " component(s) per point in the case; " +
                  (want == 2 ? "the fluid's fields are 2D vectors: set components = 2"
                             : "`weight` is one arc length per point: set components = 1") +
                  " in its [[coupling.exchange]]");
  }
}

// A field the fluid writes, at the current state.
std::vector<double> written(const std::string& w, const CoupledFluid& f) {
  if (w == "force") return f.force();
  if (w == "traction") return f.traction();
  if (w == "normal") return f.current_normals();
  if (w == "weight") return f.current_weights();
  return f.velocity();
}

}  // namespace

int run_fluid_participant(Participant& p, const Config& settings) {
  ParticipantSettings ps = read_participant_settings(settings);
  const CaseSpec spec = read_case(settings, true);
  CoupledFluid fluid(spec, ps);
  const bool vel = fluid.mode() == BodyCoupling::velocity;
  if (ps.writes.empty()) ps.writes = {vel ? "force" : "velocity"};
  for (const auto& w : ps.writes) {
    if (vel ? w == "velocity" : w != "velocity")
      throw ConfigError(settings.file().string() + ": `participant.writes` names `" + w +
                        "`, which a body with coupling = \"" + (vel ? "velocity" : "force") +
                        "\" does not write; it writes " +
                        (vel ? "\"force\", \"traction\", \"normal\", \"weight\"" : "\"velocity\""));
  }
  const std::string read_main = vel ? "velocity" : "force";
  const std::string fields =
      std::string("partita-fluid2d with a body of coupling = \"") + (vel ? "velocity" : "force") +
      "\" reads `" + read_main + "` (and optionally `displacement`) and writes " +
      (vel ? "`force`, `traction`, `normal`, `weight` as participant.writes names them"
           : "`velocity`") +
      "; change the case's [[coupling.exchange]] entries or participant.writes to match";
  std::cout << "partita-fluid2d: participant, " << spec.nx << " x " << spec.ny << " cells, body of "
            << fluid.points() << " points, coupling = " << (vel ? "velocity" : "force")
            << ", mesh `" << ps.mesh << "`" << std::endl;
  write_interface_points(run_file("interface.csv"), fluid.reference_coordinates(), fluid.weights());
  p.add_mesh(ps.mesh, 2, span_of(fluid.reference_coordinates()));
  // The outline's segments (none for IFEM volume points), for a projection mapping.
  const std::vector<std::uint32_t> segments = fluid.interface_segments();
  if (!segments.empty()) p.set_mesh_cells(ps.mesh, 2, segments);
  // Before the first window: zero forces, and the reference outline's normals and weights.
  const std::vector<double> zero(2 * fluid.points(), 0.0);
  for (const auto& w : ps.writes) {
    if (w == "normal" || w == "weight") {
      p.write(w, span_of(written(w, fluid)));
    } else {
      p.write(w, span_of(zero));
    }
  }
  p.declare_restartable();
  try {
    p.initialize();
  } catch (const CommunicationError&) {
    throw;
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + ". " + fields);
  }
  bool have_main = false, have_disp = false;
  for (const auto& s : p.reads()) {
    if (s.name == read_main) {
      have_main = true;
    } else if (s.name == "displacement") {
      have_disp = true;
    } else {
      throw Error("the case sends the fluid field `" + s.name + "`, which it does not read. " + fields);
    }
  }
  if (!have_main) throw Error("the case sends the fluid no `" + read_main + "`. " + fields);
  check_components(p.reads(), "read");
  check_components(p.writes(), "written");
  if (p.restarted()) {
    fluid.restore_state(p.restored_state(), p.window());
    std::cout << "partita-fluid2d: restarted at window " << p.window() << ", t = " << p.time()
              << " s" << std::endl;
  }
  WindowOutput output(ps, spec, p.restarted(), p.window());
  while (p.ongoing()) {
    if (p.requires_saving_state()) p.save_state(fluid.save_state(p.window()));
    if (p.requires_writing_checkpoint()) fluid.save_checkpoint();
    const std::uint64_t window = p.window();
    const std::span<const double> main_in = p.read(read_main);
    const std::span<const double> disp = have_disp ? p.read("displacement") : std::span<const double>{};
    fluid.solve_window(p.window_size(), vel ? main_in : std::span<const double>{}, disp,
                       vel ? std::span<const double>{} : main_in);
    for (const auto& w : ps.writes) p.write(w, span_of(written(w, fluid)));
    p.advance(p.window_size());
    if (p.requires_reading_checkpoint()) {
      fluid.restore_checkpoint();
    } else if (p.window_complete()) {
      output.write(window, fluid);
    }
  }
  p.finalize();
  const auto& tm = fluid.solver().times();
  std::cout << "partita-fluid2d: done at t = " << fluid.solver().time() << " s, "
            << fluid.solver().steps() << " fluid steps";
  if (tm.momentum_solves > 0) {  // every step taken, rejected coupling iterations included
    std::cout << "; semi-implicit convection: " << tm.solved_steps << " steps solved, "
              << static_cast<double>(tm.momentum_iterations) / static_cast<double>(tm.momentum_solves)
              << " BiCGSTAB iterations per momentum system";
  }
  std::cout << std::endl;
  return 0;
}

}  // namespace partita::ns2d

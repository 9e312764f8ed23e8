// partita-tube-fluid: the 1D tube fluid as a coupled participant. Receives "area" and returns
// "pressure" (kinematic, m^2/s^2) at the cell centres of mesh "tube". Settings: the TOML file
// named by PARTITA_SETTINGS (keys in fluid/tube/README.md). `--check SETTINGS` reads a settings
// file and exits (partita/common/settings_check.hpp).
#include <cstdlib>
#include <iostream>
#include <memory>
#include <span>
#include <string>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/settings_check.hpp"
#include "partita/common/version.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/tube/fluid.hpp"

namespace {

int run(partita::Participant& participant, const partita::tube::FluidOptions& options) {
  using Eigen::VectorXd;
  partita::tube::TubeFluid fluid(options);
  const std::vector<double> coords = fluid.cell_centres();
  participant.add_mesh("tube", 1, coords);
  auto span_of = [](const VectorXd& v) {
    return std::span<const double>(v.data(), static_cast<std::size_t>(v.size()));
  };
  participant.write("pressure", span_of(fluid.state().pressure));
  participant.declare_restartable();
  participant.initialize();
  // A restart continues from the state saved at the start of the checkpoint's window (the Step
  // that initialize() received is for that window).
  if (participant.restarted()) fluid.load_state(participant.restored_state(), participant.window());

  partita::tube::TubeFluid::State checkpoint = fluid.state();
  VectorXd area(fluid.cells());
  while (participant.ongoing()) {
    if (participant.requires_saving_state())
      participant.save_state(fluid.save_state(participant.window()));
    if (participant.requires_writing_checkpoint()) checkpoint = fluid.state();
    participant.read("area", std::span<double>(area.data(), static_cast<std::size_t>(area.size())));
    const double dt = participant.window_size();
    const VectorXd& pressure = fluid.solve_window(area, dt);
    participant.write("pressure", span_of(pressure));
    participant.advance(dt);
    if (participant.requires_reading_checkpoint()) {
      fluid.restore(checkpoint);
    } else if (participant.window_complete()) {
      fluid.commit();
    }
  }
  participant.finalize();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (partita::print_version_if_asked(argc, argv, "partita-tube-fluid")) return 0;
  if (auto s = partita::check_settings_if_asked(
          argc, argv, "partita-tube-fluid",
          [](const partita::Config& c) { partita::tube::read_fluid_options(c); }))
    return *s;
  return partita::run_participant(
      "fluid", "partita-tube-fluid", [](partita::Participant& participant) {
        return run(participant,
                   partita::tube::read_fluid_options(partita::Config::load_settings()));
      });
}

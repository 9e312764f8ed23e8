// partita-tube-solid: the 1D tube wall as a coupled participant. Receives "pressure" (kinematic,
// m^2/s^2) and returns "area" (m^2) at the cell centres of mesh "tube". Settings: the TOML file
// named by PARTITA_SETTINGS; `model = "tube-law"` or `model = "ring"` picks the wall (keys in
// solid/tube/README.md). `--check SETTINGS` reads a settings file and exits
// (partita/common/settings_check.hpp).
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
#include "partita/tube/wall.hpp"

namespace {

int run(partita::Participant& participant, const partita::tube::WallSettings& settings) {
  using Eigen::VectorXd;
  auto wall = partita::tube::make_wall(settings);
  // Interface points: the fluid's cell centres x_i = (i + 1/2) L / N.
  std::vector<double> coords(static_cast<std::size_t>(settings.cells));
  for (int i = 0; i < settings.cells; ++i) {
    coords[static_cast<std::size_t>(i)] = (i + 0.5) * settings.length / settings.cells;
  }
  participant.add_mesh("tube", 1, coords);
  auto span_of = [](const VectorXd& v) {
    return std::span<const double>(v.data(), static_cast<std::size_t>(v.size()));
  };
  participant.write("area", span_of(wall->area()));
  participant.declare_restartable();
  participant.initialize();
  // A restart continues from the state saved at the start of the checkpoint's window (the Step
  // that initialize() received is for that window).
  if (participant.restarted()) wall->load_state(participant.restored_state(), participant.window());

  VectorXd pressure(settings.cells);
  while (participant.ongoing()) {
    if (participant.requires_saving_state())
      participant.save_state(wall->save_state(participant.window()));
    if (participant.requires_writing_checkpoint()) wall->save_checkpoint();
    participant.read("pressure",
                     std::span<double>(pressure.data(), static_cast<std::size_t>(pressure.size())));
    const double dt = participant.window_size();
    const VectorXd& area = wall->solve_window(pressure, dt);
    participant.write("area", span_of(area));
    participant.advance(dt);
    if (participant.requires_reading_checkpoint()) {
      wall->restore_checkpoint();
    } else if (participant.window_complete()) {
      wall->commit();
    }
  }
  participant.finalize();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (partita::print_version_if_asked(argc, argv, "partita-tube-solid")) return 0;
  if (auto s = partita::check_settings_if_asked(
          argc, argv, "partita-tube-solid",
          [](const partita::Config& c) { partita::tube::make_wall(partita::tube::read_wall_settings(c)); }))
    return *s;
  return partita::run_participant(
      "solid", "partita-tube-solid", [](partita::Participant& participant) {
        return run(participant,
                   partita::tube::read_wall_settings(partita::Config::load_settings()));
      });
}

// partita-tube-fluid: the 1D tube fluid as a coupled participant. Receives "area" and returns
// "pressure" (kinematic, m^2/s^2) at the cell centres of mesh "tube". Settings: the TOML file
// named by PARTITA_SETTINGS (keys in fluid/tube/README.md).
#include <cstdlib>
#include <iostream>
#include <memory>
#include <span>
#include <string>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/tube/fluid.hpp"

namespace {

std::string settings_path() {
  const char* path = std::getenv("PARTITA_SETTINGS");
  if (!path || !*path) {
    throw partita::ConfigError(
        "partita-tube-fluid: the environment variable PARTITA_SETTINGS is not set; it names the "
        "fluid's settings file (set by `fsi run`).");
  }
  return path;
}

int run(partita::Participant& participant, const partita::tube::FluidOptions& options) {
  using Eigen::VectorXd;
  partita::tube::TubeFluid fluid(options);
  const std::vector<double> coords = fluid.cell_centres();
  participant.add_mesh("tube", 1, coords);
  auto span_of = [](const VectorXd& v) {
    return std::span<const double>(v.data(), static_cast<std::size_t>(v.size()));
  };
  participant.write("pressure", span_of(fluid.state().pressure));
  participant.initialize();

  partita::tube::TubeFluid::State checkpoint = fluid.state();
  VectorXd area(fluid.cells());
  while (participant.ongoing()) {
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

int main() {
  std::unique_ptr<partita::Participant> participant;
  try {
    // The participant first, so that a bad settings file is reported to the coupler too.
    participant =
        std::make_unique<partita::Participant>(partita::Participant::from_environment("fluid"));
    const auto options = partita::tube::read_fluid_options(partita::Config::load(settings_path()));
    return run(*participant, options);
  } catch (const partita::Error& e) {
    std::cerr << "partita-tube-fluid: " << e.what() << "\n";
    if (participant) participant->report_error(e.what());
    return 1;
  } catch (const std::exception& e) {  // a bug, not a user error: still stop the run cleanly
    const std::string what = std::string("internal error: ") + e.what();
    std::cerr << "partita-tube-fluid: " << what << "\n";
    if (participant) participant->report_error(what);
    return 1;
  }
}

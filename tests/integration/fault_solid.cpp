// partita-test-fault-solid: the tube-law wall as a participant that misbehaves on purpose, for
// the launcher's fault tests. Its settings are the tube solid's plus
//   fault = "crash" | "exit-early" | "hang" | "error" | "none",  fault_window = N
// crash: SIGSEGV at window N; exit-early: exit(0) at window N without finalize; hang: stops
// answering at window N; error: reports an error to the coupler and exits 1;
// error-before-hello: reports a configuration error before its handshake (as partita-solid does
// on bad settings) and exits 1.
// restartable = true (default false): declares itself restartable and saves/restores the same
// state blob as partita-tube-solid; false keeps it a participant that cannot save its state, for
// the coupler's refusal of checkpoints (tests/restart).
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <span>
#include <toml++/toml.h>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/interfaces/participant.hpp"
#include "partita/tube/wall.hpp"

int main() {
  try {
    partita::Participant participant(partita::Participant::from_environment("solid"));
    // Split the fault keys off, hand the rest to the real settings reader.
    const char* file = std::getenv("PARTITA_SETTINGS");
    toml::table t = toml::parse_file(file);
    const std::string fault = t["fault"].value_or(std::string("none"));
    const long window = t["fault_window"].value_or(3L);
    const bool restartable = t["restartable"].value_or(false);
    t.erase("fault");
    t.erase("fault_window");
    t.erase("restartable");
    if (fault == "error-before-hello") {
      const std::string what = "fault_solid: injected configuration error before the handshake";
      std::cerr << what << std::endl;
      participant.report_error(what);
      return 1;
    }
    std::ostringstream os;
    os << t;
    const auto settings =
        partita::tube::read_wall_settings(partita::Config::parse(os.str(), file));
    auto wall = partita::tube::make_wall(settings);
    std::vector<double> coords(static_cast<std::size_t>(settings.cells));
    for (int i = 0; i < settings.cells; ++i) coords[i] = (i + 0.5) * settings.length / settings.cells;
    participant.add_mesh("tube", 1, coords);
    participant.write("area", std::span<const double>(wall->area().data(), coords.size()));
    if (restartable) participant.declare_restartable();
    participant.initialize();
    if (participant.restarted()) wall->load_state(participant.restored_state(), participant.window());
    Eigen::VectorXd p(settings.cells);
    while (participant.ongoing()) {
      if (static_cast<long>(participant.window()) == window) {
        std::cerr << "fault_solid: injecting fault `" << fault << "` at window " << window
                  << std::endl;
        if (fault == "crash") raise(SIGSEGV);
        if (fault == "exit-early") std::exit(0);
        if (fault == "hang") {
          while (true) pause();
        }
        if (fault == "error") {
          participant.report_error("fault_solid: injected failure at window " +
                                   std::to_string(window));
          return 1;
        }
      }
      if (participant.requires_saving_state())
        participant.save_state(wall->save_state(participant.window()));
      if (participant.requires_writing_checkpoint()) wall->save_checkpoint();
      participant.read("pressure", std::span<double>(p.data(), coords.size()));
      const Eigen::VectorXd& a = wall->solve_window(p, participant.window_size());
      participant.write("area", std::span<const double>(a.data(), coords.size()));
      participant.advance(participant.window_size());
      if (participant.requires_reading_checkpoint()) {
        wall->restore_checkpoint();
      } else if (participant.window_complete()) {
        wall->commit();
      }
    }
    participant.finalize();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fault_solid: " << e.what() << std::endl;
    return 1;
  }
}

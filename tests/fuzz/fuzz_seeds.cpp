// Writes one valid frame of every message type into the folder given, as a fuzz seed corpus.
#include <fstream>
#include <iostream>

#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds <folder>\n";
    return 2;
  }
  const std::vector<w::Message> seeds = {
      w::Hello{"fluid", "the-right-token", {{"tube", 1, {0.0, 0.5, 1.0}}}},
      w::Hello{"solid", "wrong", {}},
      w::Welcome{0.01, 1.0, 100, 1, {{"area", "tube", 1}}, {{"pressure", "tube", 1}}},
      w::Initial{{{"pressure", 1, {1.0, 2.0, 3.0}}}},
      w::Advance{0.01, 0.001, {{"pressure", 1, {1.0, 2.0, 3.0}}}},
      w::Step{w::kOngoing | w::kWriteCheckpoint, 3, 1, 0.03, {{"area", 1, {1.0, 1.0, 1.0}}}},
      w::Finalize{},
      w::Bye{},
      w::ErrorMsg{w::ErrorCode::ParticipantFailed, "solver failed"},
      // Protocol 2: a restartable Hello, a restart Welcome with its state, an Advance answering
      // SaveState with a state blob (in state.hpp's format), and the Step asking for it.
      w::Hello{"solid", "the-right-token", {{"tube", 1, {0.0, 0.5, 1.0}}}, w::kCanSaveState},
      w::Welcome{0.01, 1.0, 100, 1, {{"pressure", "tube", 1}}, {{"area", "tube", 1}}, 1,
                 {'P', 'S', 'B', '1', 'u', 3, 0, 0, 0, 0, 0, 0, 0}},
      w::Advance{0.01, 0.001, {{"area", 1, {1.0, 1.0, 1.0}}}, 1,
                 {'P', 'S', 'B', '1', 'd', 0, 0, 0, 0, 0, 0, 0xf0, 0x3f}},
      w::Step{w::kOngoing | w::kWindowComplete | w::kWriteCheckpoint | w::kSaveState, 10, 0, 0.1,
              {{"pressure", 1, {1.0, 1.0, 1.0}}}},
  };
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto bytes = w::encode(seeds[i]);
    std::ofstream(std::string(argv[1]) + "/seed-" + std::to_string(i), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  return 0;
}

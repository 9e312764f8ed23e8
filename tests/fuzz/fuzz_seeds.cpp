// Writes one valid frame of every message type into the folder given, as a fuzz seed corpus.
// With --hub-sequence, writes instead the ordered inputs of fuzz.hub_sequence (see main).
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

namespace {
void write(const std::string& path, const std::vector<std::byte>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

// The inputs that once stopped fuzz_hub's hub, in the order fuzz_hub is to run them (file names
// sort in that order), then 64 inputs in all for the liveness check:
//   in-000  bit 7: a fresh connection joins `fluid` with the harness's token and sends an Error:
//           the hub's run ends, as it should (the harness starts a fresh Hub; before this, the
//           hub was gone for good);
//   in-001  bit 7: `fluid` joins the fresh hub;
//   in-002  bit 7: another connection (its `fluid` Hello refused as a duplicate) sends a seed's
//           Hello as `solid` with the seeds' token. While the harness's token was the seeds',
//           `solid` joined and join() returned; now it gets BadToken;
//   in-003.. junk frames.
void hub_sequence(const std::string& folder) {
  auto with = [](std::byte first, const std::vector<std::byte>& body) {
    std::vector<std::byte> in{first};
    in.insert(in.end(), body.begin(), body.end());
    return in;
  };
  const auto error = w::encode(w::ErrorMsg{w::ErrorCode::ParticipantFailed, "solver failed"});
  write(folder + "/in-000", with(std::byte{0x80}, error));
  write(folder + "/in-001", with(std::byte{0x80}, {std::byte{'x'}}));
  const auto solid = w::encode(w::Hello{"solid", "the-right-token", {{"tube", 1, {0.0, 0.5, 1.0}}},
                                        w::kCanSaveState});
  write(folder + "/in-002", with(std::byte{0x80}, solid));
  for (int i = 3; i < 64; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "/in-%03d", i);
    write(folder + name, {std::byte{0}, std::byte{'j'}, static_cast<std::byte>(i)});
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--hub-sequence") == 0) {
    hub_sequence(argv[2]);
    return 0;
  }
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds <folder> | fuzz_seeds --hub-sequence <folder>\n";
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
      // Protocol 3: a mesh with its segments.
      w::Hello{"fluid", "the-right-token", {{"flag", 2, {0, 0, 1, 0, 1, 1}, 2, {0, 1, 1, 2}}}},
  };
  for (std::size_t i = 0; i < seeds.size(); ++i)
    write(std::string(argv[1]) + "/seed-" + std::to_string(i), w::encode(seeds[i]));
  return 0;
}

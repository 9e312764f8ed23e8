#pragma once
// Files a participant program writes into the run folder of `fsi run` (PARTITA_RUN_DIR, else the
// working folder), named after the participant (PARTITA_NAME, else `fallback_name`). Shared by
// partita-solid and partita-fluid2d, so both write their declared points and their per-window
// output the same way, and both continue that output the same way on a restart.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace partita {

// `<run folder>/<name>.<suffix>`.
std::filesystem::path participant_file(const std::string& fallback_name, const std::string& suffix);

// The declared interface points for a partner that must declare identical ones (the coupler has
// no mapping yet): CSV `x,y,weight` (and `nx,ny` when `normals` is given), point-major inputs,
// full precision; written under `<file>.tmp` and renamed, so a partner waiting for the file
// never reads half of it. Throws partita::Error when it cannot write or rename.
void write_interface_points(const std::filesystem::path& file, const std::vector<double>& xy,
                            const std::vector<double>& weights,
                            const std::vector<double>* normals = nullptr);

// Opens `csv` (truncating it) for one row per accepted window, the window number in the first
// column. On a restart from window `window` it keeps the header and the rows of the windows
// before it; otherwise, or when there was nothing to keep, it writes `header` (one line, without
// its newline). Sets `precision` on the stream. Throws partita::Error when it cannot write.
void open_window_csv(std::ofstream& out, const std::filesystem::path& csv,
                     const std::string& header, bool restarted, std::uint64_t window,
                     int precision);

}  // namespace partita

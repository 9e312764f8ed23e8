#pragma once
// A CSV with one row per coupling window, the window number in its first column (coupling.csv,
// iterations.csv, a participant's forces.csv), continued by a restart from window `window`: the
// header and the rows of the windows before it stay, everything from the first row of a later
// window on goes, and so does a last line without its newline (cut by a kill). The file is
// replaced atomically (written beside it, then renamed), so a failure leaves it as it was.
// Used by the coupler (coupler/output/run_output.cpp) and the participant library
// (partita/interfaces/run_folder.hpp).
#include <cstdint>
#include <filesystem>

namespace partita {

// Returns the number of rows kept (header excluded). Throws FileError when `file` cannot be
// read or the shortened copy cannot be written (naming the file, and a full disk as such).
std::uint64_t keep_window_rows_before(const std::filesystem::path& file, std::uint64_t window);

}  // namespace partita

#include "partita/common/window_csv.hpp"

#include <fstream>
#include <string>

#include "partita/common/error.hpp"

namespace partita {

std::uint64_t keep_window_rows_before(const std::filesystem::path& file, std::uint64_t window) {
  std::ifstream in(file);
  if (!in) throw FileError("cannot continue " + file.string() + ": it cannot be read");
  std::string line, kept;
  std::getline(in, line);
  kept = line + "\n";
  std::uint64_t rows = 0;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline: cut by the kill
    const std::string first = line.substr(0, line.find(','));
    std::uint64_t w = 0;
    try {
      std::size_t used = 0;
      w = std::stoull(first, &used);
      if (used != first.size()) break;
    } catch (...) {
      break;
    }
    if (w >= window) break;
    kept += line + "\n";
    ++rows;
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << kept;
    out.flush();
    if (!out) {
      std::error_code ec;
      const auto space = std::filesystem::space(tmp.parent_path(), ec);
      throw FileError("cannot write " + tmp.string() +
                      (!ec && space.available < (std::uintmax_t{1} << 20)
                           ? ": no space left on the device (" + std::to_string(space.available) +
                                 " bytes free)"
                           : std::string()));
    }
  }
  std::filesystem::rename(tmp, file);
  return rows;
}

}  // namespace partita

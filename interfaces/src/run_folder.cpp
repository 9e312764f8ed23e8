// Run-folder files of participant programs (partita/interfaces/run_folder.hpp).
#include "partita/interfaces/run_folder.hpp"

#include <cstdlib>
#include <iomanip>
#include <system_error>

#include "partita/common/error.hpp"
#include "partita/common/names.hpp"
#include "partita/common/printable.hpp"

namespace partita {

std::filesystem::path participant_file(const std::string& fallback_name,
                                       const std::string& suffix) {
  const char* env = std::getenv("PARTITA_NAME");
  const char* run = std::getenv("PARTITA_RUN_DIR");
  const std::string name = env && *env ? env : fallback_name;
  // fsi sets a checked name; one started by hand may have any: it must not leave the folder.
  if (const std::string why = name_problem(name); !why.empty()) {
    throw ConfigError("PARTITA_NAME " + printable(name, Quote::backticks) + " " + why + ": " +
                      name_rule() + ".");
  }
  return std::filesystem::path(run && *run ? run : ".") / (name + "." + suffix);
}

void write_interface_points(const std::filesystem::path& file, const std::vector<double>& xy,
                            const std::vector<double>& weights,
                            const std::vector<double>* normals) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  std::ofstream os(tmp);
  os << std::setprecision(17) << "x,y,weight" << (normals ? ",nx,ny" : "") << "\n";
  for (std::size_t i = 0; i < weights.size(); ++i) {
    os << xy[2 * i] << "," << xy[2 * i + 1] << "," << weights[i];
    if (normals) os << "," << (*normals)[2 * i] << "," << (*normals)[2 * i + 1];
    os << "\n";
  }
  os.close();
  if (!os) throw Error("cannot write " + tmp.string());
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec)
    throw Error("cannot rename " + tmp.string() + " to " + file.string() + ": " + ec.message());
}

void open_window_csv(std::ofstream& out, const std::filesystem::path& csv,
                     const std::string& header, bool restarted, std::uint64_t window,
                     int precision) {
  std::vector<std::string> kept;
  if (restarted) {  // the header and the rows of windows before the restart window
    std::ifstream in(csv);
    std::string line;
    while (std::getline(in, line))
      if (kept.empty() || std::strtoull(line.c_str(), nullptr, 10) < window) kept.push_back(line);
  }
  out.open(csv, std::ios::trunc);
  if (!out) throw Error("cannot write " + csv.string());
  out << std::setprecision(precision);
  if (kept.empty()) out << header << "\n";
  for (const auto& l : kept) out << l << "\n";
  out.flush();
}

}  // namespace partita

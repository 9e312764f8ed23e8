// Run-folder files of participant programs (partita/interfaces/run_folder.hpp).
#include "partita/interfaces/run_folder.hpp"

#include <cstdlib>
#include <iomanip>
#include <system_error>

#include "partita/common/error.hpp"
#include "partita/common/window_csv.hpp"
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
  // A restart keeps the rows of the windows before it (partita/common/window_csv.hpp).
  std::error_code ec;
  const bool kept = restarted && std::filesystem::file_size(csv, ec) > 0 && !ec;
  if (kept) keep_window_rows_before(csv, window);
  out.open(csv, kept ? std::ios::app : std::ios::trunc);
  if (!out) throw FileError("cannot write " + csv.string());
  out << std::setprecision(precision);
  if (!kept) out << header << "\n";
  out.flush();
}

}  // namespace partita

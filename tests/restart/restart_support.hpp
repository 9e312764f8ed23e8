#pragma once
// Helpers shared by the restart and branch tests (test_restart.cpp, test_branch.cpp): shell
// commands with their output, the run folder's outputs read back, and a fingerprint of a folder
// (names, sizes, modification times, contents) that shows whether anything in it was written.
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <functional>

#include "integration/run_support.hpp"

namespace partita::testing {

struct Shell {
  int code = -1;
  std::string output;
};
inline Shell shell(const std::string& cmd, const fs::path& out_file) {
  Shell r;
  const int status = std::system((cmd + " > '" + out_file.string() + "' 2>&1").c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = slurp(out_file);
  return r;
}

inline std::vector<std::string> lines(const fs::path& file, bool drop_last_column) {
  std::ifstream in(file);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (drop_last_column) line = line.substr(0, line.rfind(','));
    out.push_back(line);
  }
  return out;
}

inline Eigen::MatrixXd dataset(const fs::path& run_dir, const std::string& path) {
  H5::H5File f((run_dir / "interface.h5").string(), H5F_ACC_RDONLY);
  H5::DataSet ds = f.openDataSet(path);
  hsize_t dims[2] = {0, 1};
  ds.getSpace().getSimpleExtentDims(dims);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(dims[0], dims[1]);
  if (dims[0] > 0) ds.read(m.data(), H5::PredType::NATIVE_DOUBLE);
  return m;
}

// The highest N of checkpoints/w<N>.h5 (.tmp files ignored), -1 if none.
inline long newest_checkpoint(const fs::path& run_dir) {
  long best = -1;
  for (const auto& e : fs::directory_iterator(run_dir / "checkpoints")) {
    const std::string n = e.path().filename().string();
    if (n.size() < 5 || n[0] != 'w' || n.substr(n.size() - 3) != ".h5") continue;
    const std::string digits = n.substr(1, n.size() - 4);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    best = std::max(best, std::stol(digits));
  }
  return best;
}

// Every file under `dir`: relative path, size, modification time (ns) and contents.
inline std::string folder_state(const fs::path& dir) {
  std::vector<std::string> entries;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    struct stat st {};
    ::lstat(e.path().c_str(), &st);
    std::string s = fs::relative(e.path(), dir).string() + " " + std::to_string(st.st_size) + " " +
                    std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec);
    if (e.is_regular_file()) s += " " + std::to_string(std::hash<std::string>{}(slurp(e.path())));
    entries.push_back(s);
  }
  std::sort(entries.begin(), entries.end());
  std::string all;
  for (const auto& e : entries) all += e + "\n";
  return all;
}

// 64-bit FNV-1a, as coupler/output/checkpoint.cpp stores it (16 lowercase hex digits).
inline std::string fnv1a64(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const auto b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

inline std::vector<std::uint8_t> read_blob(H5::DataSet& ds) {
  hsize_t n = 0;
  ds.getSpace().getSimpleExtentDims(&n);
  std::vector<std::uint8_t> blob(n);
  ds.read(blob.data(), H5::PredType::NATIVE_UINT8);
  return blob;
}

}  // namespace partita::testing

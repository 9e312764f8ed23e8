#include "coupler/output/checkpoint.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "coupler/output/branch.hpp"
#include "partita/interfaces/wire.hpp"

namespace partita::coupler {

namespace fs = std::filesystem;

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;  // FNV 64-bit prime
  }
  return h;
}

std::string checksum_text(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::uint64_t scheme_checksum(const SchemeState& s) {
  std::uint64_t h = fnv1a64(nullptr, 0);
  auto text = [&](const std::string& t) {
    const std::uint64_t n = t.size();
    h = fnv1a64(&n, sizeof n, h);
    h = fnv1a64(t.data(), t.size(), h);
  };
  auto doubles = [&](const double* v, std::size_t n) {
    const std::uint64_t len = n;
    h = fnv1a64(&len, sizeof len, h);
    if (n) h = fnv1a64(v, n * sizeof(double), h);
  };
  text(s.acceleration_kind);
  for (const auto& [name, v] : s.values) {
    text(name);
    doubles(v.data(), static_cast<std::size_t>(v.size()));
  }
  for (const auto& v : s.predictor) doubles(v.data(), static_cast<std::size_t>(v.size()));
  doubles(s.scale.data(), static_cast<std::size_t>(s.scale.size()));
  const double counters[5] = {static_cast<double>(s.windows), static_cast<double>(s.iterations),
                              static_cast<double>(s.windows_not_converged),
                              static_cast<double>(s.max_iterations_in_a_window),
                              s.probe_amplification};
  doubles(counters, 5);
  for (const auto& [name, v] : s.acceleration) {
    text(name);
    doubles(v.data(), v.size());
  }
  return h;
}

namespace {

std::uint64_t hash_text(const std::string& t, std::uint64_t h) {
  const std::uint64_t n = t.size();
  h = fnv1a64(&n, sizeof n, h);
  return fnv1a64(t.data(), t.size(), h);
}

}  // namespace

std::uint64_t checkpoint_checksum(const CheckpointHeader& header, const SchemeState& s) {
  std::uint64_t h = scheme_checksum(s);
  if (header.format < 3) return h;
  for (const std::string* t :
       {&header.state_hash, &header.coupling_toml, &header.participants_toml})
    h = hash_text(*t, h);
  if (header.format < 4) return h;
  h = hash_text(header.case_hash, h);
  h = hash_text(header.case_name, h);
  const std::uint64_t window = header.window;
  h = fnv1a64(&window, sizeof window, h);
  return fnv1a64(&header.time, sizeof header.time, h);
}

std::uint64_t participant_checksum(const CheckpointHeader& header, const std::string& name,
                                   const std::vector<std::uint8_t>& blob) {
  if (header.format < 4) return fnv1a64(blob.data(), blob.size());
  std::uint64_t h = hash_text(header.case_hash, fnv1a64(nullptr, 0));
  const std::uint64_t window = header.window;
  h = fnv1a64(&window, sizeof window, h);
  h = hash_text(name, h);
  return fnv1a64(blob.data(), blob.size(), h);
}

namespace {

void put_attr(H5::H5Object& o, const std::string& name, long long v) {
  o.createAttribute(name, H5::PredType::NATIVE_LLONG, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_LLONG, &v);
}
void put_attr(H5::H5Object& o, const std::string& name, double v) {
  o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_DOUBLE, &v);
}
void put_attr(H5::H5Object& o, const std::string& name, const std::string& v) {
  H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(1, v.size()));
  o.createAttribute(name, t, H5::DataSpace(H5S_SCALAR)).write(t, v.c_str());
}

void put_doubles(H5::Group& g, const std::string& name, const double* v, std::size_t n) {
  const hsize_t dims[1] = {n};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  if (n) ds.write(v, H5::PredType::NATIVE_DOUBLE);
}
void put_doubles(H5::Group& g, const std::string& name, const Eigen::VectorXd& v) {
  put_doubles(g, name, v.data(), static_cast<std::size_t>(v.size()));
}

// Reading: every missing or malformed piece is a CheckpointError naming the file.
struct Reader {
  fs::path file;
  H5::H5File h5;

  [[noreturn]] void fail(const std::string& why) const {
    throw CheckpointError("checkpoint " + file.string() + " cannot be used: " + why +
                          " (truncated or damaged, or not written by Partita).");
  }
  H5::Attribute attr(const std::string& name) {
    H5::Group root = h5.openGroup("/");
    if (!root.attrExists(name)) fail("attribute `" + name + "` is missing");
    return root.openAttribute(name);
  }
  long long integer(const std::string& name) {
    H5::Attribute a = attr(name);
    if (a.getTypeClass() != H5T_INTEGER) fail("attribute `" + name + "` is not an integer");
    long long v = 0;
    a.read(H5::PredType::NATIVE_LLONG, &v);
    return v;
  }
  double number(const std::string& name) {
    H5::Attribute a = attr(name);
    if (a.getTypeClass() != H5T_FLOAT) fail("attribute `" + name + "` is not a number");
    double v = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  }
  std::string text(const std::string& name) {
    H5::Attribute a = attr(name);
    if (a.getTypeClass() != H5T_STRING) fail("attribute `" + name + "` is not a string");
    std::string v;
    a.read(a.getStrType(), v);
    return v;
  }
  H5::Group group(const std::string& name) {
    if (!h5.nameExists(name)) fail("group `" + name + "` is missing");
    return h5.openGroup(name);
  }
  std::vector<std::string> members(H5::Group& g) {
    std::vector<std::string> out;
    for (hsize_t i = 0; i < g.getNumObjs(); ++i) out.push_back(g.getObjnameByIdx(i));
    return out;
  }
  template <class T>
  std::vector<T> array(H5::Group& g, const std::string& where, const std::string& name,
                       const H5::PredType& type, H5T_class_t cls) {
    if (!g.nameExists(name)) fail("dataset `" + where + "/" + name + "` is missing");
    H5::DataSet ds = g.openDataSet(name);
    if (ds.getTypeClass() != cls) fail("dataset `" + where + "/" + name + "` has the wrong type");
    H5::DataSpace space = ds.getSpace();
    if (space.getSimpleExtentNdims() != 1) fail("dataset `" + where + "/" + name + "` is not 1-D");
    hsize_t n = 0;
    space.getSimpleExtentDims(&n);
    std::vector<T> v(n);
    if (n) ds.read(v.data(), type);
    return v;
  }
  std::vector<double> doubles(H5::Group& g, const std::string& where, const std::string& name) {
    return array<double>(g, where, name, H5::PredType::NATIVE_DOUBLE, H5T_FLOAT);
  }
  Eigen::VectorXd vector(H5::Group& g, const std::string& where, const std::string& name) {
    const auto v = doubles(g, where, name);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  double scalar(H5::Group& g, const std::string& where, const std::string& name) {
    const auto v = doubles(g, where, name);
    if (v.size() != 1) fail("dataset `" + where + "/" + name + "` must hold one value");
    return v[0];
  }
};

// fsync of a file or folder; the errno text of a failure, "" on success.
std::string sync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  const bool ok = ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  return ok ? "" : std::strerror(err);
}

// Writes `bytes` to a new file `p` and fsyncs it; the errno text of a failure, "" on success.
std::string write_synced(const fs::path& p, const std::vector<unsigned char>& bytes) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return std::string("open failed (") + std::strerror(errno) + ")";
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::string("write failed after ") + std::to_string(done) + " of " +
                              std::to_string(bytes.size()) + " bytes (" +
                              std::strerror(n < 0 ? errno : ENOSPC) + ")";
      ::close(fd);
      return why;
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const int err = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced) return std::string("fsync failed (") + std::strerror(err) + ")";
  if (!closed) return std::string("close failed (") + std::strerror(errno) + ")";
  return "";
}

// "w40.h5" -> 40; anything else -> nothing.
std::optional<std::uint64_t> window_of(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.size() < 5 || name[0] != 'w' || name.substr(name.size() - 3) != ".h5") return {};
  const std::string digits = name.substr(1, name.size() - 4);
  if (digits.empty() || digits.size() > 18 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return {};
  return std::stoull(digits);
}

// ", the disk is full (N bytes free)" when the folder's file system has no room left, else "".
std::string space_note(const fs::path& dir) {
  std::error_code ec;
  const auto space = fs::space(dir, ec);
  if (ec || space.available > (1u << 20)) return "";
  return " (the disk is full: " + std::to_string(space.available) + " bytes free on the file " +
         "system of " + dir.string() + ")";
}

[[noreturn]] void fail_checksum_missing(const Reader& r, const std::string& name) {
  r.fail("dataset `/participants/" + name + "` has no string attribute `fnv1a64`");
}

}  // namespace

fs::path write_checkpoint(const fs::path& dir, const CheckpointHeader& header,
                          const Checkpoint& cp) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the checkpoint folder " + dir.string() + ": " + ec.message());
  const fs::path final_path = dir / ("w" + std::to_string(header.window) + ".h5");
  const fs::path tmp = dir / ("w" + std::to_string(header.window) + ".h5.tmp");
  // HDF5 builds the file in memory (the core driver, no backing store) and the bytes go to disk
  // by plain write() and fsync(): a full disk is an error of ours to report, never a half-closed
  // HDF5 file left in the library (it crashed in H5close at exit, after ENOSPC in a flush).
  std::vector<unsigned char> image;
  const std::string none_made =
      "no checkpoint of window " + std::to_string(header.window) + " was made";
  try {
    H5::Exception::dontPrint();
    H5::FileAccPropList in_memory;
    in_memory.setCore(std::size_t{1} << 20, false);
    {
      H5::H5File f(tmp.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, in_memory);
      H5::Group root = f.openGroup("/");
      put_attr(root, "format", static_cast<long long>(header.format));
      put_attr(root, "protocol", static_cast<long long>(header.protocol));
      put_attr(root, "case_hash", header.case_hash);
      put_attr(root, "case_name", header.case_name);
      put_attr(root, "window", static_cast<long long>(header.window));
      put_attr(root, "time", header.time);
      put_attr(root, "acceleration", cp.scheme.acceleration_kind);
      if (header.format >= 3) {
        put_attr(root, "state_hash", header.state_hash);
        put_attr(root, "coupling_toml", header.coupling_toml);
        put_attr(root, "participants_toml", header.participants_toml);
      }
      put_attr(root, "scheme_fnv1a64", checksum_text(checkpoint_checksum(header, cp.scheme)));
      H5::Group values = f.createGroup("/values");
      for (const auto& [name, v] : cp.scheme.values) put_doubles(values, name, v);
      H5::Group pred = f.createGroup("/predictor");
      for (std::size_t i = 0; i < cp.scheme.predictor.size(); ++i)
        put_doubles(pred, std::to_string(i), cp.scheme.predictor[i]);
      H5::Group scheme = f.createGroup("/scheme");
      put_doubles(scheme, "scale", cp.scheme.scale);
      H5::Group totals = f.createGroup("/totals");
      const auto& s = cp.scheme;
      const std::vector<std::pair<std::string, double>> counters{
          {"windows", static_cast<double>(s.windows)},
          {"iterations", static_cast<double>(s.iterations)},
          {"windows_not_converged", static_cast<double>(s.windows_not_converged)},
          {"max_iterations_in_a_window", static_cast<double>(s.max_iterations_in_a_window)},
          {"probe_amplification", s.probe_amplification}};
      for (const auto& [name, v] : counters) put_doubles(totals, name, &v, 1);
      H5::Group acc = f.createGroup("/acceleration");
      for (const auto& [name, v] : cp.scheme.acceleration) put_doubles(acc, name, v.data(), v.size());
      H5::Group parts = f.createGroup("/participants");
      for (const auto& [name, blob] : cp.participants) {
        const hsize_t dims[1] = {blob.size()};
        H5::DataSet ds =
            parts.createDataSet(name, H5::PredType::NATIVE_UINT8, H5::DataSpace(1, dims));
        if (!blob.empty()) ds.write(blob.data(), H5::PredType::NATIVE_UINT8);
        put_attr(ds, "fnv1a64", checksum_text(participant_checksum(header, name, blob)));
      }
      f.flush(H5F_SCOPE_LOCAL);
      const ssize_t n = H5Fget_file_image(f.getId(), nullptr, 0);
      if (n > 0) {
        image.resize(static_cast<std::size_t>(n));
        if (H5Fget_file_image(f.getId(), image.data(), image.size()) != n) image.clear();
      }
      f.close();
    }
  } catch (const H5::Exception& e) {
    throw FileError("cannot build checkpoint " + tmp.string() + " in memory: " +
                    e.getDetailMsg() + "; " + none_made);
  }
  if (image.empty())
    throw FileError("cannot build checkpoint " + tmp.string() + ": HDF5 gave no file image; " +
                    none_made);
  // Only a file that reached the disk and reads back as written gets the final name.
  const std::string written = write_synced(tmp, image);
  if (!written.empty()) {
    fs::remove(tmp, ec);
    throw FileError("cannot write checkpoint " + tmp.string() + ": " + written +
                    space_note(dir) + "; it was removed, and " + none_made);
  }
  try {
    CheckpointHeader back;
    const Checkpoint read = read_checkpoint(tmp, back);
    if (back.window != header.window || back.case_hash != header.case_hash ||
        read.participants != cp.participants)
      throw CheckpointError("it reads back with other contents than were written");
  } catch (const CheckpointError& e) {
    fs::remove(tmp, ec);
    throw FileError("checkpoint " + tmp.string() + " does not verify after writing (" +
                    e.what() + "); it was removed, and " + none_made);
  }
  fs::rename(tmp, final_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw FileError("cannot rename " + tmp.string() + " to " + final_path.string() + ": " +
                    ec.message());
  }
  sync_path(dir, true);
  return final_path;
}

Checkpoint read_checkpoint(const fs::path& file, CheckpointHeader& header) {
  H5::Exception::dontPrint();
  Reader r{file, {}};
  try {
    if (!fs::is_regular_file(file)) r.fail("it does not exist or is not a file");
    try {
      r.h5 = H5::H5File(file.string(), H5F_ACC_RDONLY);
    } catch (const H5::Exception& e) {
      r.fail("HDF5 cannot open it (" + e.getDetailMsg() + ")");
    }
    header.format = static_cast<int>(r.integer("format"));
    if (header.format < kOldestCheckpointFormat || header.format > kCheckpointFormat) {
      throw CheckpointError("checkpoint " + file.string() + " has checkpoint format " +
                            std::to_string(header.format) + "; this Partita reads formats " +
                            std::to_string(kOldestCheckpointFormat) + " to " +
                            std::to_string(kCheckpointFormat) +
                            ". Restart it with the Partita version that wrote it, or start a "
                            "fresh run.");
    }
    header.protocol = static_cast<int>(r.integer("protocol"));
    header.case_hash = r.text("case_hash");
    header.case_name = r.text("case_name");
    const long long window = r.integer("window");
    if (window < 1) r.fail("attribute `window` = " + std::to_string(window) + " is not >= 1");
    header.window = static_cast<std::uint64_t>(window);
    // A checkpoint renamed (w10.h5 -> w95.h5) would restart at the wrong window and cut the
    // outputs there: the name must be its window (any format; from format 4 the window is
    // also under the checksum).
    if (const auto named = window_of(file); named && *named != header.window)
      throw CheckpointError("checkpoint " + file.string() + " cannot be used: its name says " +
                            "window " + std::to_string(*named) + ", but it holds the state at " +
                            "the start of window " + std::to_string(header.window) +
                            " (renamed?). Give it its name back (w" +
                            std::to_string(header.window) + ".h5) or move it away.");
    header.time = r.number("time");
    if (header.format >= 3) {
      header.state_hash = r.text("state_hash");
      header.coupling_toml = r.text("coupling_toml");
      header.participants_toml = r.text("participants_toml");
    }

    Checkpoint cp;
    SchemeState& s = cp.scheme;
    s.window = header.window;
    s.acceleration_kind = r.text("acceleration");
    H5::Group values = r.group("/values");
    for (const auto& name : r.members(values)) s.values[name] = r.vector(values, "/values", name);
    H5::Group pred = r.group("/predictor");
    const auto npred = r.members(pred).size();
    if (npred < 1 || npred > 2) r.fail("group `/predictor` must hold 1 or 2 vectors");
    for (std::size_t i = 0; i < npred; ++i)
      s.predictor.push_back(r.vector(pred, "/predictor", std::to_string(i)));
    H5::Group scheme = r.group("/scheme");
    s.scale = r.vector(scheme, "/scheme", "scale");
    H5::Group totals = r.group("/totals");
    auto count = [&](const std::string& name) {
      const double v = r.scalar(totals, "/totals", name);
      if (!(v >= 0 && v < 9.0e15) || v != std::floor(v))
        r.fail("`/totals/" + name + "` is not a count");
      return v;
    };
    s.windows = static_cast<std::uint64_t>(count("windows"));
    s.iterations = static_cast<std::uint64_t>(count("iterations"));
    s.windows_not_converged = static_cast<std::uint64_t>(count("windows_not_converged"));
    s.max_iterations_in_a_window = static_cast<int>(count("max_iterations_in_a_window"));
    s.probe_amplification = r.scalar(totals, "/totals", "probe_amplification");
    H5::Group acc = r.group("/acceleration");
    for (const auto& name : r.members(acc)) s.acceleration[name] = r.doubles(acc, "/acceleration", name);
    const std::string stored_scheme = r.text("scheme_fnv1a64");
    const std::string computed_scheme = checksum_text(checkpoint_checksum(header, s));
    if (stored_scheme != computed_scheme) {
      throw CheckpointError("checkpoint " + file.string() +
                            " cannot be used: the coupler's state in it (/values, /predictor, "
                            "/scheme, /totals, /acceleration, the case it was written by) does "
                            "not match its checksum "
                            "(FNV-1a 64: stored " + stored_scheme + ", computed " +
                            computed_scheme + "); the file was changed or damaged after it "
                            "was written.");
    }
    H5::Group parts = r.group("/participants");
    for (const auto& name : r.members(parts)) {
      auto blob = r.array<std::uint8_t>(parts, "/participants", name, H5::PredType::NATIVE_UINT8,
                                        H5T_INTEGER);
      H5::DataSet ds = parts.openDataSet(name);
      if (!ds.attrExists("fnv1a64")) fail_checksum_missing(r, name);
      H5::Attribute a = ds.openAttribute("fnv1a64");
      if (a.getTypeClass() != H5T_STRING) fail_checksum_missing(r, name);
      std::string stored;
      a.read(a.getStrType(), stored);
      const std::string computed = checksum_text(participant_checksum(header, name, blob));
      if (stored != computed) {
        throw CheckpointError(
            "checkpoint " + file.string() + " cannot be used: the state of " + "participant `" +
            name + "` (/participants/" + name + ", " + std::to_string(blob.size()) +
            " bytes) does not match its checksum (FNV-1a 64: stored " + stored + ", computed " +
            computed + (header.format >= 4 ? ", of the blob, its participant, case and window" : "") +
            "); the file was changed or damaged after it was written" +
            (header.format >= 4 ? ", or the state was moved in from another checkpoint" : "") +
            ".");
      }
      cp.participants[name] = std::move(blob);
    }
    return cp;
  } catch (const H5::Exception& e) {
    r.fail("HDF5 cannot read it (" + e.getDetailMsg() + ")");
  }
}

std::optional<fs::path> latest_checkpoint(const fs::path& run_dir) {
  const fs::path dir = run_dir / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {};
  std::optional<fs::path> best;
  std::uint64_t best_window = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto w = window_of(e.path());
    if (w && (!best || *w > best_window)) {
      best = e.path();
      best_window = *w;
    }
  }
  return best;
}

std::uint64_t interface_rows_before(const CaseSpec& spec, std::uint64_t window,
                                    std::uint64_t first_window) {
  // Windows w with (w + 1) % output_interval == 0 write a row: window / interval of them are
  // below `window`, first_window / interval below the run's first window.
  std::uint64_t rows = window / spec.output_interval - first_window / spec.output_interval;
  // The last window always writes a row; it is before `window` only for a finished run.
  if (window >= spec.windows && spec.windows % spec.output_interval != 0) rows += 1;
  return rows;
}

namespace {

// Rows of a CSV written by RunRecorder whose first column (the window) is below `window`, and
// whether they are exactly 0, 1, ... (one per window, none missing).
std::uint64_t csv_rows_before(const fs::path& file, std::uint64_t window, bool one_per_window,
                              std::uint64_t first_window, const fs::path& checkpoint) {
  std::ifstream in(file);
  if (!in) {
    throw CheckpointError("cannot restart from " + checkpoint.string() + ": " + file.string() +
                          " is missing; the run folder must hold the outputs the checkpoint "
                          "continues.");
  }
  std::string line;
  std::getline(in, line);  // header
  std::uint64_t rows = 0, expected = first_window;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) break;  // a line cut by the kill: after the checkpoint
    std::uint64_t w = 0;
    try {
      w = std::stoull(line.substr(0, comma));
    } catch (...) {
      break;
    }
    if (w >= window) break;
    if (one_per_window && w != expected) break;
    expected = w + 1;
    ++rows;
  }
  return rows;
}

}  // namespace

Checkpoint verified_checkpoint(const fs::path& file, CheckpointHeader& h, CheckpointUse use) {
  const bool restart = use == CheckpointUse::Restart;
  Checkpoint cp = [&] {
    try {
      return read_checkpoint(file, h);
    } catch (const CheckpointError& e) {
      // Say what else there is: an older checkpoint the user may choose by removing this one.
      std::optional<std::uint64_t> older;
      std::error_code ec;
      for (const auto& x : fs::directory_iterator(file.parent_path(), ec)) {
        const auto w = window_of(x.path());
        const auto own = window_of(file);
        if (w && x.path() != file && (!own || *w < *own) && (!older || *w > *older)) older = w;
      }
      if (!older) throw;
      const fs::path other = file.parent_path() / ("w" + std::to_string(*older) + ".h5");
      throw CheckpointError(std::string(e.what()) +
                            (restart ? " To restart from the next older checkpoint, " +
                                           other.filename().string() + ", move this file away."
                                     : " To branch from the next older checkpoint, give --from " +
                                           other.string() + "."));
    }
  }();
  if (h.protocol != wire::kVersion) {
    throw CheckpointError(std::string(restart ? "cannot restart from" : "cannot branch from") +
                          " checkpoint " + file.string() +
                          ": it was written with protocol version " + std::to_string(h.protocol) +
                          ", this Partita speaks version " + std::to_string(wire::kVersion) +
                          " (participants' state blobs may not fit). Restart it with the Partita "
                          "version that wrote it, or start a fresh run.");
  }
  return cp;
}

fs::path check_restart(const fs::path& run_dir, const CaseSpec& spec) {
  const auto latest = latest_checkpoint(run_dir);
  if (!latest) {
    throw CheckpointError(
        "cannot restart " + run_dir.string() + ": it holds no checkpoint (no file " +
        (run_dir / "checkpoints" / "w<N>.h5").string() + "). Checkpoints are written every " +
        "run.checkpoint_interval windows" +
        (spec.checkpoint_interval == 0
             ? std::string(", and this case has checkpoint_interval = 0 (none): set it, e.g. "
                           "--set run.checkpoint_interval=10, and start a fresh run")
             : " (here " + std::to_string(spec.checkpoint_interval) +
                   "): the run stopped before its first one") +
        ".");
  }
  const fs::path file = *latest;
  CheckpointHeader h;
  const Checkpoint cp = verified_checkpoint(file, h, CheckpointUse::Restart);
  const std::string refuse = "cannot restart from checkpoint " + file.string() + ": ";
  const std::string hash = coupling_hash(spec);
  if (h.case_hash != hash) {
    throw CheckpointError(
        refuse + "it was written by another case (case hash " + h.case_hash + ", case `" +
        h.case_name + "`), not by " + spec.file.string() + " (hash " + hash +
        "): run.window_size, end_time, output_interval, [coupling] or [participants] differ. "
        "Restore the case as it was, or start a fresh run.");
  }
  if (h.window > spec.windows) {
    throw CheckpointError(refuse + "its window " + std::to_string(h.window) +
                          " is beyond the case's " + std::to_string(spec.windows) + " windows.");
  }
  for (const auto& [name, p] : spec.participants) {
    if (!cp.participants.count(name))
      throw CheckpointError(refuse + "it holds no state for participant `" + name + "`.");
  }
  for (const auto& x : spec.exchanges) {
    if (!cp.scheme.values.count(x.field))
      throw CheckpointError(refuse + "it holds no values of field `" + x.field + "`.");
  }
  // The outputs it continues: rows of every window before it (from the run's first window).
  const std::uint64_t first = first_window_of(run_dir);
  if (h.window <= first) {
    throw CheckpointError(refuse + "its window " + std::to_string(h.window) + " is not after " +
                          "window " + std::to_string(first) + ", where this run was branched " +
                          "(branched_from.toml): it is not a checkpoint of this run.");
  }
  const auto csv = csv_rows_before(run_dir / "coupling.csv", h.window, true, first, file);
  if (csv < h.window - first) {
    throw CheckpointError(refuse + (run_dir / "coupling.csv").string() + " has rows for " +
                          std::to_string(csv) + " windows, fewer than the " +
                          std::to_string(h.window - first) + " before the checkpoint (damaged).");
  }
  csv_rows_before(run_dir / "iterations.csv", h.window, false, first, file);
  const fs::path ih = run_dir / "interface.h5";
  const std::uint64_t need = interface_rows_before(spec, h.window, first);
  try {
    H5::Exception::dontPrint();
    H5::H5File f(ih.string(), H5F_ACC_RDONLY);
    hsize_t dims[2] = {0, 0};
    f.openDataSet("/time").getSpace().getSimpleExtentDims(dims);
    std::uint64_t rows = dims[0];
    for (const auto& x : spec.exchanges) {
      f.openDataSet("/fields/" + x.field).getSpace().getSimpleExtentDims(dims);
      rows = std::min<std::uint64_t>(rows, dims[0]);
    }
    if (rows < need) {
      throw CheckpointError(refuse + ih.string() + " has " + std::to_string(rows) +
                            " rows, fewer than the " + std::to_string(need) +
                            " written before the checkpoint's window (damaged).");
    }
  } catch (const H5::Exception& e) {
    throw CheckpointError(refuse + ih.string() + " cannot be read (" + e.getDetailMsg() +
                          "): the run's interface history must be intact to continue it.");
  }
  return file;
}

}  // namespace partita::coupler

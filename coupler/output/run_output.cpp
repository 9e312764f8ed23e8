#include "coupler/output/run_output.hpp"

#include <H5Cpp.h>
#include <unistd.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "coupler/output/checkpoint.hpp"
#include "partita/common/error.hpp"
#include "partita/common/window_csv.hpp"
#include "partita/interfaces/wire.hpp"

namespace partita::coupler {

struct InterfaceHistory::Impl {
  H5::H5File file;
  H5::DataSet time;
  std::map<std::string, H5::DataSet> fields;
  hsize_t rows = 0;
  // A continued file not opened yet (resume()).
  std::filesystem::path pending_file;
  std::map<std::string, Eigen::Index> pending_sizes;
  std::uint64_t keep_rows = 0;
  bool pending = false;
  std::filesystem::path path;
  // (chunk rows, chunk bytes) of the time and every field dataset: a row that starts a new chunk
  // takes that chunk's bytes on disk (chunks are allocated when first written).
  std::vector<std::pair<hsize_t, std::uintmax_t>> chunks;
  bool failed = false;  // a write failed: the file was moved aside, nothing more is written
};

namespace {
// ": no space left on the device (N bytes free)" when the folder's file system is (nearly) full.
std::string space_note(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto space = std::filesystem::space(dir, ec);
  if (ec || space.available > (std::uintmax_t{1} << 20)) return "";
  return ": no space left on the device (" + std::to_string(space.available) + " bytes free)";
}

std::string format_time(double t) {
  std::ostringstream os;
  os << std::setprecision(10) << t;
  return os.str();
}

H5::DataSet extendable(H5::Group& g, const std::string& name, hsize_t cols) {
  const hsize_t dims[2] = {0, cols};
  const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
  H5::DataSpace space(2, dims, maxdims);
  H5::DSetCreatPropList props;
  const hsize_t chunk[2] = {std::max<hsize_t>(1, std::min<hsize_t>(64, (1 << 16) / cols + 1)), cols};
  props.setChunk(2, chunk);
  return g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, space, props);
}

// (rows, bytes) of an extendable dataset's chunk.
std::pair<hsize_t, std::uintmax_t> chunk_of(const H5::DataSet& ds) {
  hsize_t chunk[2] = {0, 0};
  ds.getCreatePlist().getChunk(2, chunk);
  return {std::max<hsize_t>(1, chunk[0]), static_cast<std::uintmax_t>(chunk[0] * chunk[1] * sizeof(double))};
}

std::vector<std::pair<hsize_t, std::uintmax_t>> chunks_of(
    const H5::DataSet& time, const std::map<std::string, H5::DataSet>& fields) {
  std::vector<std::pair<hsize_t, std::uintmax_t>> out{chunk_of(time)};
  for (const auto& [name, ds] : fields) out.push_back(chunk_of(ds));
  return out;
}

// The bytes row `row` may take: the chunks it starts, and 64 KiB for metadata (B-tree nodes,
// the object headers the flush rewrites).
std::uintmax_t room_for_row(const std::vector<std::pair<hsize_t, std::uintmax_t>>& chunks,
                            hsize_t row) {
  std::uintmax_t room = std::uintmax_t{64} << 10;
  for (const auto& [rows, bytes] : chunks)
    if (row % rows == 0) room += bytes;
  return room;
}

void append_row(H5::DataSet& ds, hsize_t row, const double* data, hsize_t cols) {
  const hsize_t size[2] = {row + 1, cols};
  ds.extend(size);
  H5::DataSpace file_space = ds.getSpace();
  const hsize_t start[2] = {row, 0};
  const hsize_t count[2] = {1, cols};
  file_space.selectHyperslab(H5S_SELECT_SET, count, start);
  H5::DataSpace mem(2, count);
  ds.write(data, H5::PredType::NATIVE_DOUBLE, mem, file_space);
}
}  // namespace

InterfaceHistory::InterfaceHistory(
    const std::filesystem::path& file,
    const std::map<std::string, std::pair<int, std::vector<double>>>& meshes,
    const std::map<std::string, Eigen::Index>& field_sizes)
    : impl_(std::make_unique<Impl>()) {
  try {
    H5::Exception::dontPrint();
    impl_->file = H5::H5File(file.string(), H5F_ACC_TRUNC);
    H5::Group root = impl_->file.openGroup("/");
    H5::Group mesh_group = impl_->file.createGroup("/mesh");
    for (const auto& [name, m] : meshes) {
      const hsize_t n = m.second.size() / static_cast<std::size_t>(m.first);
      const hsize_t dims[2] = {n, static_cast<hsize_t>(m.first)};
      H5::DataSpace space(2, dims);
      mesh_group.createDataSet(name, H5::PredType::NATIVE_DOUBLE, space)
          .write(m.second.data(), H5::PredType::NATIVE_DOUBLE);
    }
    impl_->time = extendable(root, "time", 1);
    H5::Group fields = impl_->file.createGroup("/fields");
    for (const auto& [name, size] : field_sizes) {
      impl_->fields[name] = extendable(fields, name, static_cast<hsize_t>(size));
    }
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    impl_->path = file;
    impl_->chunks = chunks_of(impl_->time, impl_->fields);
  } catch (const H5::Exception& e) {
    throw FileError("cannot create " + file.string() + ": " + e.getDetailMsg() +
                    space_note(file.parent_path()));
  }
}

InterfaceHistory::InterfaceHistory(const std::filesystem::path& file,
                                   const std::map<std::string, Eigen::Index>& field_sizes,
                                   std::uint64_t keep_rows)
    : impl_(std::make_unique<Impl>()) {
  impl_->pending_file = file;
  impl_->pending_sizes = field_sizes;
  impl_->keep_rows = keep_rows;
  impl_->pending = true;
}

void InterfaceHistory::resume() {
  if (!impl_->pending) return;
  impl_->pending = false;
  const auto& file = impl_->pending_file;
  const std::uint64_t keep_rows = impl_->keep_rows;
  try {
    H5::Exception::dontPrint();
    impl_->file = H5::H5File(file.string(), H5F_ACC_RDWR);
    impl_->time = impl_->file.openDataSet("/time");
    for (const auto& [name, size] : impl_->pending_sizes) {
      impl_->fields[name] = impl_->file.openDataSet("/fields/" + name);
    }
    auto keep = [&](H5::DataSet& ds) {
      hsize_t dims[2] = {0, 0};
      ds.getSpace().getSimpleExtentDims(dims);
      if (dims[0] < keep_rows) {
        throw Error("cannot continue " + file.string() + ": it has " + std::to_string(dims[0]) +
                    " rows, fewer than the " + std::to_string(keep_rows) + " to keep");
      }
      dims[0] = keep_rows;
      ds.extend(dims);
    };
    keep(impl_->time);
    for (auto& [name, ds] : impl_->fields) keep(ds);
    impl_->rows = keep_rows;
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    impl_->path = file;
    impl_->chunks = chunks_of(impl_->time, impl_->fields);
  } catch (const H5::Exception& e) {
    throw FileError("cannot continue " + file.string() + ": " + e.getDetailMsg() +
                    space_note(file.parent_path()));
  }
}

InterfaceHistory::~InterfaceHistory() = default;

void InterfaceHistory::append(double time, const FieldMap& fields) {
  resume();
  Impl& d = *impl_;
  if (d.failed) return;
  // A full disk is found before the row is written: a write HDF5 cannot finish leaves the file's
  // metadata half flushed (seen: "address of object past end of allocation" in h5py, and a
  // crash in H5close at exit). So the file keeps every row written so far, readable.
  std::error_code ec;
  const auto space = std::filesystem::space(d.path.parent_path(), ec);
  const std::uintmax_t room = room_for_row(d.chunks, d.rows);
  if (!ec && space.available < room) {
    d.failed = true;
    throw FileError("cannot append the row of t = " + format_time(time) + " s to " +
                    d.path.string() + ": no space left on the device (" +
                    std::to_string(space.available) + " bytes free, this row may take " +
                    std::to_string(room) + "); the file keeps its " +
                    std::to_string(d.rows) + " rows before it, readable. Free space, then `fsi " +
                    "run --restart` continues from the last checkpoint.");
  }
  try {
    append_row(d.time, d.rows, &time, 1);
    for (auto& [name, ds] : d.fields) {
      const auto& v = fields.at(name);
      append_row(ds, d.rows, v.data(), static_cast<hsize_t>(v.size()));
    }
    d.rows += 1;
    d.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    // The disk filled under us (another process): the file may be damaged, so it leaves its
    // final name; its datasets stay open (closing them would write into the damaged file).
    d.failed = true;
    const std::filesystem::path aside = d.path.string() + ".damaged";
    std::filesystem::rename(d.path, aside, ec);
    throw FileError("cannot append the row of t = " + format_time(time) + " s to " +
                    d.path.string() + ": " + e.getDetailMsg() + space_note(d.path.parent_path()) +
                    (ec ? "" : "; the file, possibly damaged, is now " + aside.string()));
  }
}


RunRecorder::RunRecorder(Options options, std::unique_ptr<InterfaceHistory> history)
    : options_(std::move(options)), history_(std::move(history)) {
  log_.open(options_.run_dir / "coupler.events", std::ios::app);
  const auto csv_file = options_.run_dir / "coupling.csv";
  const auto it_file = options_.run_dir / "iterations.csv";
  if (options_.resume_window) {
    pending_resume_ = true;  // continue_outputs() at the first accepted window
  } else {
    csv_.open(csv_file);
    if (!csv_) throw Error("cannot write " + csv_file.string());
    csv_ << "window,time,iterations,converged";
    for (const auto& f : options_.residual_fields) csv_ << ",residual_" << f;
    csv_ << ",relaxation,columns,amplification,wall_seconds\n";
    iterations_.open(it_file);
    iterations_ << "window,iteration,relative_residual";
    for (const auto& f : options_.residual_fields) iterations_ << ",residual_" << f;
    iterations_ << "\n";
  }
  csv_ << std::setprecision(10);
  iterations_ << std::setprecision(6);
}

void RunRecorder::on_checkpoint(const Checkpoint& cp) {
  CheckpointHeader h;
  h.protocol = wire::kVersion;
  h.case_hash = options_.case_hash;
  h.case_name = options_.case_name;
  h.state_hash = options_.state_hash;
  h.coupling_toml = options_.coupling_toml;
  h.participants_toml = options_.participants_toml;
  h.window = cp.scheme.window;
  h.time = static_cast<double>(cp.scheme.window) * options_.window_size;
  const auto file = write_checkpoint(options_.run_dir / "checkpoints", h, cp);
  log_ << "checkpoint: " << file.string() << " (start of window " << h.window << ")" << std::endl;
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::continue_outputs() {
  pending_resume_ = false;
  const auto csv_file = options_.run_dir / "coupling.csv";
  const auto it_file = options_.run_dir / "iterations.csv";
  keep_window_rows_before(csv_file, *options_.resume_window);
  keep_window_rows_before(it_file, *options_.resume_window);
  csv_.open(csv_file, std::ios::app);
  iterations_.open(it_file, std::ios::app);
  if (!csv_ || !iterations_) throw Error("cannot append to " + csv_file.string());
  csv_ << std::setprecision(10);
  iterations_ << std::setprecision(6);
  if (history_) history_->resume();
}

void RunRecorder::on_window(const WindowRecord& r, const FieldMap& fields) {
  if (pending_resume_) continue_outputs();
  csv_ << r.window << "," << r.time << "," << r.iterations << "," << (r.converged ? 1 : 0);
  for (const auto& f : options_.residual_fields) {
    double v = std::nan("");
    for (const auto& x : r.residuals) {
      if (x.field == f) v = x.relative;
    }
    csv_ << "," << v;
  }
  csv_ << "," << r.relaxation << "," << r.columns << "," << r.amplification << ","
       << r.wall_seconds << "\n";
  csv_.flush();
  for (std::size_t k = 0; k < r.field_history.size(); ++k) {
    iterations_ << r.window << "," << k << ","
                << (k < r.residual_history.size() ? r.residual_history[k] : std::nan(""));
    for (const auto& f : options_.residual_fields) {
      double v = std::nan("");
      for (const auto& x : r.field_history[k]) {
        if (x.field == f) v = x.relative;
      }
      iterations_ << "," << v;
    }
    iterations_ << "\n";
  }
  iterations_.flush();
  if (!csv_ || !iterations_) {
    const std::string full = space_note(options_.run_dir);
    throw FileError("cannot write coupling.csv or iterations.csv in " + options_.run_dir.string() +
                    (full.empty() ? " (disk full, or the folder removed?)" : full));
  }
  const bool last = r.window + 1 == options_.windows;
  if (history_ && ((r.window + 1) % options_.output_interval == 0 || last)) {
    history_->append(r.time, fields);
  }
  if (options_.progress_fd >= 0) {
    double res = 0;
    for (const auto& x : r.residuals) res = std::max(res, x.relative);
    std::ostringstream os;
    os << std::setprecision(4) << "window " << r.window + 1 << " " << options_.windows << " "
       << r.time << " " << r.iterations << " " << res << " " << (r.converged ? 1 : 0) << "\n";
    const std::string s = os.str();
    // The launcher may be gone (it was killed): losing progress lines is harmless.
    [[maybe_unused]] auto n = ::write(options_.progress_fd, s.data(), s.size());
  }
}

void RunRecorder::log(const std::string& line) {
  std::cerr << line << std::endl;
  log_ << line << std::endl;
  if (options_.progress_fd >= 0) {
    const std::string s = "log " + line + "\n";
    [[maybe_unused]] auto n = ::write(options_.progress_fd, s.data(), s.size());
  }
}

}  // namespace partita::coupler

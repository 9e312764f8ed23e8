// The checkpoint file itself (coupler/output/checkpoint.hpp, format 4): what is moved, renamed
// or edited after it was written is refused by name, and a write that fails (a full disk) leaves
// nothing under the final name. Each tampering below was accepted by format 3 (it restarted
// windows 90-99 from a blob of another case, or at window 95 from the state of window 10).
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <cstdlib>
#include <filesystem>
#include <functional>

#include "coupler/output/checkpoint.hpp"
#include "partita/interfaces/wire.hpp"

namespace fs = std::filesystem;
using namespace partita::coupler;

namespace {

fs::path fresh_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("partita-" + tag + "-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

CheckpointHeader header(const std::string& case_hash, std::uint64_t window) {
  CheckpointHeader h;
  h.protocol = partita::wire::kVersion;
  h.case_hash = case_hash;
  h.case_name = "case-" + case_hash;
  h.window = window;
  h.time = 0.01 * static_cast<double>(window);
  h.state_hash = "state-" + case_hash;
  return h;
}

// A checkpoint whose every part depends on `seed`, so two of them differ everywhere.
Checkpoint checkpoint(std::uint8_t seed, std::uint64_t window, std::size_t blob_bytes = 64) {
  Checkpoint cp;
  cp.scheme.window = window;
  cp.scheme.values["pressure"] = Eigen::VectorXd::Constant(4, seed);
  cp.scheme.predictor.push_back(Eigen::VectorXd::Constant(4, seed + 1.0));
  cp.scheme.scale = Eigen::VectorXd::Ones(4);
  cp.scheme.windows = window;
  cp.scheme.iterations = 3 * window;
  for (const char* name : {"fluid", "solid"}) {
    std::vector<std::uint8_t> blob(blob_bytes);
    for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<std::uint8_t>(seed + i);
    cp.participants[name] = blob;
  }
  return cp;
}

// Replaces /participants/<name> of `to` by the dataset (with its checksum attribute) of `from`.
void move_blob(const fs::path& from, const fs::path& to, const std::string& name) {
  H5::H5File src(from.string(), H5F_ACC_RDONLY);
  H5::H5File dst(to.string(), H5F_ACC_RDWR);
  H5::Group parts = dst.openGroup("/participants");
  parts.unlink(name);
  ASSERT_GE(H5Ocopy(src.getId(), ("/participants/" + name).c_str(), parts.getId(), name.c_str(),
                    H5P_DEFAULT, H5P_DEFAULT),
            0);
}

std::string refusal(const fs::path& file) {
  try {
    CheckpointHeader h;
    read_checkpoint(file, h);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Each row: a checkpoint of case `aaaa` at window 10, tampered with after it was written, and
// what the refusal must say.
TEST(CheckpointFile, MovedRenamedOrEditedPartsAreRefused) {
  struct Row {
    const char* what;
    std::function<fs::path(const fs::path& dir, const fs::path& w10)> tamper;
    std::vector<std::string> expected;
  };
  const std::vector<Row> table{
      {"renamed to another window",
       [](const fs::path& dir, const fs::path& w10) {
         fs::rename(w10, dir / "w95.h5");
         return dir / "w95.h5";
       },
       {"w95.h5 cannot be used", "its name says window 95", "start of window 10", "renamed?"}},
      {"the window attribute edited (and the name to match)",
       [](const fs::path& dir, const fs::path& w10) {
         {
           H5::H5File f(w10.string(), H5F_ACC_RDWR);
           const long long v = 95;
           f.openGroup("/").openAttribute("window").write(H5::PredType::NATIVE_LLONG, &v);
         }
         fs::rename(w10, dir / "w95.h5");
         return dir / "w95.h5";
       },
       {"w95.h5 cannot be used", "the coupler's state", "does not match its checksum"}},
      {"a blob from another case's checkpoint of the same window",
       [](const fs::path& dir, const fs::path& w10) {
         const fs::path other = dir / "other";
         fs::create_directories(other);
         move_blob(write_checkpoint(other, header("bbbb", 10), checkpoint(7, 10)), w10, "solid");
         return w10;
       },
       {"the state of participant `solid`", "does not match its checksum",
        "moved in from another checkpoint"}},
      {"a blob of the same case from another window",
       [](const fs::path& dir, const fs::path& w10) {
         move_blob(write_checkpoint(dir, header("aaaa", 20), checkpoint(1, 20)), w10, "solid");
         return w10;
       },
       {"the state of participant `solid`", "does not match its checksum"}},
      {"one participant's blob under the other's name",
       [](const fs::path&, const fs::path& w10) {
         H5::H5File f(w10.string(), H5F_ACC_RDWR);
         H5::Group parts = f.openGroup("/participants");
         parts.unlink("fluid");
         H5Ocopy(parts.getId(), "solid", parts.getId(), "fluid", H5P_DEFAULT, H5P_DEFAULT);
         return w10;
       },
       {"the state of participant `fluid`", "does not match its checksum"}},
  };
  for (const auto& row : table) {
    const fs::path dir = fresh_dir("checkpoint-tamper");
    const fs::path w10 = write_checkpoint(dir, header("aaaa", 10), checkpoint(1, 10));
    ASSERT_EQ(refusal(w10), "") << "untouched, it must read";
    const fs::path file = row.tamper(dir, w10);
    const std::string why = refusal(file);
    EXPECT_NE(why, "") << row.what << ": accepted";
    for (const auto& piece : row.expected)
      EXPECT_NE(why.find(piece), std::string::npos) << row.what << ": `" << piece << "` in " << why;
    fs::remove_all(dir);
  }
}

// A checkpoint written and read back: the header and every part as given, and the .tmp gone.
TEST(CheckpointFile, WrittenCheckpointReadsBackAndLeavesNoTemporary) {
  const fs::path dir = fresh_dir("checkpoint-roundtrip");
  const Checkpoint cp = checkpoint(3, 40);
  const fs::path file = write_checkpoint(dir, header("cccc", 40), cp);
  EXPECT_EQ(file, dir / "w40.h5");
  EXPECT_FALSE(fs::exists(dir / "w40.h5.tmp"));
  CheckpointHeader h;
  const Checkpoint back = read_checkpoint(file, h);
  EXPECT_EQ(h.format, kCheckpointFormat);
  EXPECT_EQ(h.window, 40u);
  EXPECT_EQ(h.case_hash, "cccc");
  EXPECT_EQ(back.participants, cp.participants);
  EXPECT_EQ(back.scheme.values.at("pressure"), cp.scheme.values.at("pressure"));
  fs::remove_all(dir);
}

// A disk too small for the checkpoint (a 256 KiB tmpfs, a 1 MiB blob): the write fails with a
// FileError saying the disk is full, and neither w10.h5 nor its .tmp is left. Mounting a tmpfs
// needs root: skipped otherwise.
TEST(CheckpointFile, FullDiskLeavesNothingUnderTheFinalName) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const fs::path dir = fresh_dir("checkpoint-full");
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  std::string what;
  try {
    write_checkpoint(dir, header("dddd", 10), checkpoint(5, 10, 1 << 20));
  } catch (const partita::FileError& e) {
    what = e.what();
  }
  const bool final_exists = fs::exists(dir / "w10.h5"), tmp_exists = fs::exists(dir / "w10.h5.tmp");
  ::umount(dir.c_str());
  EXPECT_NE(what, "") << "the write did not fail";
  EXPECT_NE(what.find("the disk is full"), std::string::npos) << what;
  EXPECT_NE(what.find("no checkpoint of window 10 was made"), std::string::npos) << what;
  EXPECT_FALSE(final_exists) << "a broken checkpoint under its final name";
  EXPECT_FALSE(tmp_exists) << "the .tmp of a failed write was left";
  fs::remove_all(dir);
}

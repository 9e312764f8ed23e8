// Restart through `fsi`, with solids that have memory or are not C++: the elastic tube with the
// ring wall (radius and velocity are state) and with the Python tube law, checkpoints every 10
// windows. `fsi run --restart` of the finished run continues from its newest checkpoint (start of
// window 20) and recomputes windows 20-29; every double of interface.h5 must come out as before.
// A participant that restored less than its whole state would change them. (The kill-and-restart
// tests of tests/restart use the memoryless tube-law solid.)
#include <gtest/gtest.h>

#include <cstring>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

bool python_has_zmq() { return std::system("/usr/bin/python3 -c 'import zmq' >/dev/null 2>&1") == 0; }

void expect_restart_repeats_the_tail(const std::vector<std::string>& solid, const std::string& tag) {
  std::vector<std::string> sets = {"run.end_time=0.3", "run.checkpoint_interval=10"};
  sets.insert(sets.end(), solid.begin(), solid.end());
  const RunResult r = fsi("run", source("cases/elastic_tube_1d"), sets, tag);
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd pressure = interface_field(r.dir, "pressure");
  const Eigen::MatrixXd area = interface_field(r.dir, "area");
  ASSERT_EQ(pressure.rows(), 30);
  ASSERT_TRUE(fs::exists(r.dir / "checkpoints" / "w20.h5"));

  const fs::path out = r.dir.parent_path() / "restart.out";
  const int status = std::system(("'" + binary("fsi").string() + "' run --restart '" +
                                  r.dir.string() + "' --quiet > '" + out.string() + "' 2>&1")
                                     .c_str());
  const std::string said = slurp(out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << said;
  EXPECT_NE(said.find("w20.h5 (start of window 20"), std::string::npos) << said;
  for (const auto& [name, before] : {std::pair{"pressure", pressure}, std::pair{"area", area}}) {
    const Eigen::MatrixXd after = interface_field(r.dir, name);
    ASSERT_EQ(after.rows(), before.rows()) << name;
    ASSERT_EQ(after.cols(), before.cols()) << name;
    EXPECT_EQ(std::memcmp(after.data(), before.data(), sizeof(double) * before.size()), 0)
        << name << ": max |difference| " << (after - before).cwiseAbs().maxCoeff();
  }
}

}  // namespace

TEST(TubeFsiRestart, RingWallContinuesBitForBit) {
  expect_restart_repeats_the_tail({"participants.solid.settings.model=\"ring\"",
                                   "participants.solid.settings.wall_density=1.0",
                                   "coupling.acceleration.kind=iqn-ils"},
                                  "restart-ring");
}

TEST(TubeFsiRestart, PythonTubeLawContinuesBitForBit) {
  if (!python_has_zmq()) GTEST_SKIP() << "/usr/bin/python3 cannot import zmq";
  expect_restart_repeats_the_tail(
      {"participants.solid.program=\"" + source("solid/tube/python/tube_law_solid.py").string() +
       "\""},
      "restart-python");
}

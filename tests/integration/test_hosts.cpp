// Participants on different hosts, for real: the test makes two network namespaces joined by a
// veth pair (its own addresses, 10.123.0.1 and 10.123.0.2, inside its own namespaces), runs
// the coupler and the fluid in one and the solid in the other over tcp://, and checks the
// tube gives the same interface history as over ipc. A solid with a wrong token is refused and
// logged while the run waits for the right one. Needs root and iproute2 (CI has both).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");
const std::string kA = "partita-ta-" + std::to_string(getpid());
const std::string kB = "partita-tb-" + std::to_string(getpid());

int sh(const std::string& cmd) {
  const int s = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces";
    const std::string va = "pva" + std::to_string(getpid() % 100000);
    const std::string vb = "pvb" + std::to_string(getpid() % 100000);
    const bool ok = sh("ip netns add " + kA) == 0 && sh("ip netns add " + kB) == 0 &&
                    sh("ip link add " + va + " type veth peer name " + vb) == 0 &&
                    sh("ip link set " + va + " netns " + kA) == 0 &&
                    sh("ip link set " + vb + " netns " + kB) == 0 &&
                    sh("ip -n " + kA + " addr add 10.123.0.1/24 dev " + va) == 0 &&
                    sh("ip -n " + kB + " addr add 10.123.0.2/24 dev " + vb) == 0 &&
                    sh("ip -n " + kA + " link set " + va + " up") == 0 &&
                    sh("ip -n " + kB + " link set " + vb + " up") == 0 &&
                    sh("ip -n " + kA + " link set lo up") == 0 &&
                    sh("ip -n " + kB + " link set lo up") == 0;
    ASSERT_TRUE(ok) << "could not set up the network namespaces (ip netns, veth)";
  }
  void TearDown() override {
    sh("ip netns del " + kA);
    sh("ip netns del " + kB);
  }
};

pid_t start(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execvp(a[0], a.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_F(TwoHosts, TubeOverTcpMatchesIpcAndRefusesAWrongToken) {
  const RunResult ipc = fsi("run", kCase, {}, "hosts-ipc");
  ASSERT_EQ(ipc.code, 0) << ipc.output;

  const fs::path base = fresh_dir("hosts-tcp");
  const fs::path run = base / "run";
  const pid_t launcher = start(
      {"ip", "netns", "exec", kA, binary("fsi").string(), "run", kCase.string(), "--quiet",
       "--run-dir", run.string(), "--set", "transport.kind=\"tcp\"", "--set",
       "transport.address=\"10.123.0.1\"", "--set", "transport.join_timeout=60", "--set",
       "participants.solid.launch=\"external\""},
      base / "fsi.out");
  // fsi writes the solid's environment once the coupler has bound its port.
  const fs::path env_file = run / "solid.env";
  for (int i = 0; i < 400 && !fs::exists(env_file); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_TRUE(fs::exists(env_file)) << slurp(base / "fsi.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // written and closed
  const std::string env = slurp(env_file);
  EXPECT_NE(env.find("PARTITA_ENDPOINT=tcp://10.123.0.1:"), std::string::npos) << env;
  const std::string solid = binary("partita-tube-solid").string();

  // First an impostor: the right address, the wrong token.
  const std::string cmd = "ip netns exec " + kB + " env $(cat '" + env_file.string() + "') ";
  const int bad = std::system((cmd + "PARTITA_TOKEN=not-the-token PARTITA_TIMEOUT=5 '" + solid +
                               "' > '" + (base / "impostor.log").string() + "' 2>&1")
                                  .c_str());
  EXPECT_NE(WEXITSTATUS(bad), 0) << "a participant with a wrong token must be refused";
  EXPECT_NE(slurp(base / "impostor.log").find("BadToken"), std::string::npos)
      << slurp(base / "impostor.log");

  // Then the real solid, from the other namespace.
  const int good = std::system(
      (cmd + "'" + solid + "' > '" + (base / "solid.log").string() + "' 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(good), 0) << slurp(base / "solid.log");
  EXPECT_EQ(wait_exit(launcher), 0) << slurp(base / "fsi.out");
  EXPECT_NE(slurp(run / "coupler.log").find("refused"), std::string::npos)
      << "the refused peer must be logged:\n"
      << slurp(run / "coupler.log");

  // Same computation, different wire: the histories agree to the last bit.
  const Eigen::MatrixXd p_tcp = interface_field(run, "pressure");
  const Eigen::MatrixXd p_ipc = interface_field(ipc.dir, "pressure");
  ASSERT_EQ(p_tcp.rows(), p_ipc.rows());
  EXPECT_EQ((p_tcp - p_ipc).cwiseAbs().maxCoeff(), 0.0);
}

// PROTOCOL.md section 8 states the timeouts a participant writer must expect; this reads the
// document and holds its defaults to the code's: the coupler's join and response timeouts
// (CaseSpec::kDefaultJoinTimeout, kDefaultResponseTimeout, coupler/config/case_spec.hpp, which
// parse_case applies to a case without [transport]), the participant's reply timeout
// (Participant::Options::kDefaultTimeoutSeconds) and the Python participant's.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "coupler/config/case_spec.hpp"
#include "partita/common/config.hpp"
#include "partita/interfaces/participant.hpp"

namespace {

std::string slurp(const std::string& rel) {
  std::ifstream in(std::string(PARTITA_SOURCE_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The seconds in the "default" column of section 8's row that starts with `row`.
double section8_default(const std::string& row) {
  const std::string doc = slurp("interfaces/PROTOCOL.md");
  const auto s8 = doc.find("## 8. Limits and timeouts");
  EXPECT_NE(s8, std::string::npos);
  const auto at = doc.find("| " + row + " |", s8);
  EXPECT_NE(at, std::string::npos) << row;
  if (at == std::string::npos) return -1;
  const std::string line = doc.substr(at, doc.find('\n', at) - at);
  std::smatch m;
  EXPECT_TRUE(std::regex_search(line, m, std::regex(R"(\| ([0-9.]+) s[;| ])"))) << line;
  return m.empty() ? -1 : std::stod(m[1].str());
}

}  // namespace

TEST(ProtocolDefaults, Section8StatesTheTimeoutsTheCodeUses) {
  using partita::coupler::CaseSpec;
  EXPECT_EQ(section8_default("coupler waiting for all Hellos"), CaseSpec::kDefaultJoinTimeout);
  EXPECT_EQ(section8_default("coupler waiting for one request"), CaseSpec::kDefaultResponseTimeout);
  EXPECT_EQ(section8_default("participant waiting for a reply"),
            partita::Participant::Options::kDefaultTimeoutSeconds);
  // A case without [transport] gets those defaults.
  std::string tube = slurp("cases/elastic_tube_1d/case.toml");
  const auto t = tube.find("[transport]");
  if (t != std::string::npos) tube.erase(t, tube.find("\n[", t + 1) - t);
  const CaseSpec spec = partita::coupler::parse_case(partita::Config::parse(
      tube, std::string(PARTITA_SOURCE_DIR) + "/cases/elastic_tube_1d/case.toml"));
  EXPECT_EQ(spec.join_timeout, CaseSpec::kDefaultJoinTimeout);
  EXPECT_EQ(spec.response_timeout, CaseSpec::kDefaultResponseTimeout);
  // The Python participant's default reply timeout, in both places it is written.
  const std::string py = slurp("interfaces/python/partita_participant.py");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(py, m, std::regex(R"(timeout_seconds=([0-9.]+))")));
  EXPECT_EQ(std::stod(m[1].str()), partita::Participant::Options::kDefaultTimeoutSeconds);
  ASSERT_TRUE(std::regex_search(py, m, std::regex(R"(\n +timeout = ([0-9.]+)\n)")));
  EXPECT_EQ(std::stod(m[1].str()), partita::Participant::Options::kDefaultTimeoutSeconds);
}

#pragma once
// Shared by test_fluid_participant.cpp and test_fluid_participant_ifem.cpp: the cases of this
// folder and the small helpers both files use.
#include <filesystem>
#include <numbers>
#include <string>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"

namespace partita::ns2d::fluid_participant_test {

namespace fs = std::filesystem;
using partita::testing::binary;
using partita::testing::fresh_dir;
using partita::testing::fsi;
using partita::testing::interface_field;
using partita::testing::run_and_kill;
using partita::testing::slurp;
using partita::testing::source;

inline const fs::path kDir = source("tests/fluid_participant");
inline const fs::path kCase = kDir / "case_cylinder.toml";
inline const fs::path kForceCase = kDir / "case_force.toml";
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kR = 0.1;              // m, case_cylinder.toml
inline constexpr double kRho = 1.0;            // kg/m^3
inline constexpr double kNu = 1.0e-3;          // m^2/s
inline constexpr double kL = 1.6;              // m, box side
inline const double kMa0 = kRho * kPi * kR * kR;  // rho pi R^2, kg/m

inline Config fluid_settings(const fs::path& file, const std::string& extra = "") {
  std::string text = Config::load(file).table("participants").table("fluid").table("settings").to_toml();
  return Config::parse(text + "\n" + extra, file.string());
}

inline std::string body(const std::string& more, const std::string& center = "[0.0,0.0]") {
  return "participants.fluid.settings.body=[{shape=\"circle\",center=" + center + ",radius=0.1,"
         "coupling=\"velocity\"" + more + "}]";
}
// The spring: rigid_body.py starts at x0 = (0.01, 0) (case_cylinder.toml) and writes the
// displacement x - x0 from there, so the fluid body is centred at x0.
inline constexpr double kX0 = 0.01;  // m
inline std::string spring_body() { return body(",forcing_iterations=0", "[0.01,0.0]"); }

}  // namespace partita::ns2d::fluid_participant_test

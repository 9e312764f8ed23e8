// The wall models alone: tube law, its range guard, the ring's natural frequency and static
// limit, and the settings reader.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/tube/wall.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const partita::Error& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(TubeLaw, ReferenceAreaSlopeAndRangeGuard) {
  const TubeLawOptions o;  // reference set: c^2 = E / (2 r0) = 8862.3 m^2/s^2
  EXPECT_NEAR(o.wave_speed_squared(), 8862.27, 0.01);
  const TubeLaw law(o, 4);
  EXPECT_NEAR(law.area_of(0.0), 1.0, 1e-15);
  EXPECT_NEAR(law.slope_of(0.0), 1.0 / o.wave_speed_squared(), 1e-15);  // A0 / c^2
  const double p = 3000.0, h = 1e-3;
  EXPECT_NEAR(law.slope_of(p), (law.area_of(p + h) - law.area_of(p - h)) / (2 * h), 1e-10);
  const std::string msg = error_of([&] { law.area_of(2.0 * o.wave_speed_squared() + 1.0, 3); });
  EXPECT_NE(msg.find("pressure exceeds the tube law's range"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cell 3"), std::string::npos) << msg;
}

// Free vibration (p = p0): r - r0 = d cos(omega t) with omega = sqrt(E / (rho_s r0^2)).
// Backward Euler turns the phase per step into atan(omega dt), so the measured frequency is
// atan(omega dt)/dt = omega (1 - (omega dt)^2/3 + ...): at omega dt = 0.02 the discretization
// error is 1.3e-4, the tolerance 5e-4 leaves room for locating the zero crossings.
TEST(Ring, NaturalFrequencyMatchesSqrtEOverRhoR0Squared) {
  RingOptions o;
  o.wall_density = 50.0;
  const double omega = o.natural_frequency();
  EXPECT_NEAR(omega, std::sqrt(o.young_modulus / (o.wall_density * o.r0 * o.r0)), 1e-12);
  const double dt = 0.02 / omega;
  Ring ring(o, 1);
  ring.set_state({VectorXd::Constant(1, o.r0 * 1.001), VectorXd::Zero(1)});
  const VectorXd p = VectorXd::Zero(1);
  std::vector<double> crossings;  // times where r - r0 changes sign, linear interpolation
  double t = 0.0, d_old = 0.001 * o.r0;
  while (crossings.size() < 7) {
    ring.solve_window(p, dt);
    ring.commit();
    t += dt;
    const double d = ring.state().radius[0] - o.r0;
    if ((d > 0) != (d_old > 0)) crossings.push_back(t - dt * d / (d - d_old));
    d_old = d;
  }
  const double period = (crossings.back() - crossings.front()) / 3.0;  // 6 half periods
  const double measured = 2 * std::numbers::pi / period;
  EXPECT_NEAR(measured / omega, 1.0, 5e-4);
  EXPECT_NEAR(measured, std::atan(omega * dt) / dt, 1e-4 * omega);
}

// Static limit: with rho_s = 0 the ring gives A = pi r^2, r - r0 = r0^2 rho_f p / (E h_s), which
// to first order is the linearized tube law A0 (1 + p / c^2), c^2 = E h / (2 rho_f r0).
TEST(Ring, StaticLimitIsTheLinearizedTubeLaw) {
  RingOptions o;
  o.wall_density = 0.0;
  Ring ring(o, 2);
  TubeLaw law(TubeLawOptions{}, 2);
  const double p = 1.0;  // small: second-order terms are 1e-8 relative
  const VectorXd a = ring.solve_window(VectorXd::Constant(2, p), 0.01);
  EXPECT_NEAR((a[0] - 1.0) / (law.area_of(p) - 1.0), 1.0, 1e-4);
}

TEST(Ring, CheckpointRestoresTheCommittedState) {
  RingOptions o;
  o.wall_density = 10.0;
  Ring ring(o, 3);
  const VectorXd p = VectorXd::Constant(3, 500.0);
  ring.solve_window(p, 0.01);
  ring.commit();
  ring.save_checkpoint();
  const VectorXd first = ring.solve_window(p, 0.01);
  ring.commit();
  ring.restore_checkpoint();
  EXPECT_LT((ring.solve_window(p, 0.01) - first).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(WallSettings, ModelIsOneLineAndForeignKeysAreErrors) {
  const std::string base =
      "length = 10.0\ncells = 100\nr0 = 0.5641895835477563\nyoung_modulus = 1e4\n";
  auto s =
      read_wall_settings(partita::Config::parse("model = \"tube-law\"\n" + base, "solid.toml"));
  EXPECT_EQ(s.kind, WallKind::tube_law);
  EXPECT_EQ(make_wall(s)->cells(), 100);
  s = read_wall_settings(
      partita::Config::parse("model = \"ring\"\nwall_density = 100.0\n" + base, "solid.toml"));
  EXPECT_EQ(s.kind, WallKind::ring);
  EXPECT_DOUBLE_EQ(s.ring.wall_density, 100.0);

  std::string msg = error_of([&] {
    read_wall_settings(
        partita::Config::parse("model = \"tube-law\"\nwall_density = 1.0\n" + base, "solid.toml"));
  });
  EXPECT_NE(msg.find("`wall_density`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  msg = error_of([&] {
    read_wall_settings(partita::Config::parse("model = \"rings\"\n" + base, "solid.toml"));
  });
  EXPECT_NE(msg.find("Did you mean `ring`?"), std::string::npos) << msg;
  msg = error_of([&] {
    read_wall_settings(partita::Config::parse("model = \"ring\"\n" + base, "solid.toml"));
  });
  EXPECT_NE(msg.find("`wall_density`"), std::string::npos) << msg;
}

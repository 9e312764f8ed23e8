// Restart state of the tube's participants (protocol 2): a fluid or wall restored from the blob
// it saved at the start of window k continues BITWISE as the one that never stopped, through
// implicit windows (checkpoint, rejected iteration, restore, accepted iteration, commit); a blob
// of another model, window or grid is refused with a message naming what did not match.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "partita/common/error.hpp"
#include "partita/tube/fluid.hpp"
#include "partita/tube/wall.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

namespace {

constexpr int kCells = 16;
constexpr double kDt = 0.01;

bool bitwise_equal(const VectorXd& a, const VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// The interface input of window k, iteration it: deterministic, smooth, different every time.
VectorXd input(double base, double amplitude, int k, int it) {
  VectorXd v(kCells);
  for (int i = 0; i < kCells; ++i)
    v[i] = base + amplitude * std::sin(0.4 * i + 0.7 * k + 0.3 * it);
  return v;
}

// Window k as an implicit scheme drives it: checkpoint, a rejected iteration, restore, the
// accepted iteration, commit. Returns the accepted output.
VectorXd fluid_window(TubeFluid& f, int k) {
  const TubeFluid::State checkpoint = f.state();
  f.solve_window(input(1.0, 0.02, k, 0), kDt);
  f.restore(checkpoint);
  const VectorXd p = f.solve_window(input(1.0, 0.02, k, 1), kDt);
  f.commit();
  return p;
}

VectorXd wall_window(WallModel& w, int k) {
  w.save_checkpoint();
  w.solve_window(input(0.0, 300.0, k, 0), kDt);
  w.restore_checkpoint();
  const VectorXd a = w.solve_window(input(0.0, 300.0, k, 1), kDt);
  w.commit();
  return a;
}

FluidOptions fluid_options() {
  FluidOptions o;
  o.cells = kCells;
  o.outlet = Outlet::non_reflecting;  // p_L carries memory: it must be restored too
  o.outlet_wave_speed = 94.0;
  return o;
}

WallSettings wall_settings(WallKind kind) {
  WallSettings s;
  s.kind = kind;
  s.cells = kCells;
  s.ring.wall_density = 1000.0;  // a wall with inertia: velocity is state
  return s;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const partita::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(TubeRestart, FluidContinuesBitwiseFromItsSavedState) {
  TubeFluid straight(fluid_options());
  std::vector<std::uint8_t> blob;
  std::vector<VectorXd> expected;
  for (int k = 0; k < 8; ++k) {
    if (k == 4) blob = straight.save_state(4);
    const VectorXd p = fluid_window(straight, k);
    if (k >= 4) expected.push_back(p);
  }
  TubeFluid restarted(fluid_options());
  fluid_window(restarted, 0);  // a different state, which load_state() must replace entirely
  restarted.load_state(blob, 4);
  for (int k = 4; k < 8; ++k) {
    const VectorXd p = fluid_window(restarted, k);
    EXPECT_TRUE(bitwise_equal(p, expected[static_cast<std::size_t>(k - 4)])) << "window " << k;
  }
  EXPECT_TRUE(bitwise_equal(restarted.state().velocity, straight.state().velocity));
  EXPECT_EQ(restarted.state().outlet_pressure, straight.state().outlet_pressure);
  EXPECT_EQ(restarted.state().time, straight.state().time);
}

TEST(TubeRestart, WallsContinueBitwiseFromTheirSavedState) {
  for (const WallKind kind : {WallKind::tube_law, WallKind::ring}) {
    auto straight = make_wall(wall_settings(kind));
    std::vector<std::uint8_t> blob;
    std::vector<VectorXd> expected;
    for (int k = 0; k < 8; ++k) {
      if (k == 3) blob = straight->save_state(3);
      const VectorXd a = wall_window(*straight, k);
      if (k >= 3) expected.push_back(a);
    }
    auto restarted = make_wall(wall_settings(kind));
    wall_window(*restarted, 0);
    restarted->load_state(blob, 3);
    for (int k = 3; k < 8; ++k) {
      const VectorXd a = wall_window(*restarted, k);
      EXPECT_TRUE(bitwise_equal(a, expected[static_cast<std::size_t>(k - 3)]))
          << (kind == WallKind::ring ? "ring" : "tube law") << ", window " << k;
    }
    EXPECT_TRUE(bitwise_equal(restarted->area(), straight->area()));
  }
}

TEST(TubeRestart, LoadedStateIsTheCommittedAreaToo) {
  // area() is what a participant writes before its first Step; after a restart it must be the
  // saved window's, not the initial one.
  auto ring = make_wall(wall_settings(WallKind::ring));
  for (int k = 0; k < 3; ++k) wall_window(*ring, k);
  auto fresh = make_wall(wall_settings(WallKind::ring));
  fresh->load_state(ring->save_state(3), 3);
  EXPECT_TRUE(bitwise_equal(fresh->area(), ring->area()));
  EXPECT_FALSE(bitwise_equal(fresh->area(), make_wall(wall_settings(WallKind::ring))->area()));
}

TEST(TubeRestart, ForeignBlobsAreRefusedNamingWhatDiffers) {
  TubeFluid fluid(fluid_options());
  const auto fluid_blob = fluid.save_state(5);
  EXPECT_EQ(error_of([&] { fluid.load_state(fluid_blob, 6); }),
            "tube fluid restart state: saved at the start of window 5, but the coupler restarts "
            "at window 6 (a checkpoint file mixed up with another?)");
  auto ring = make_wall(wall_settings(WallKind::ring));
  EXPECT_EQ(error_of([&] { fluid.load_state(ring->save_state(5), 5); }),
            "tube fluid restart state: written as `partita-tube-solid ring state 1`, expected "
            "`partita-tube-fluid state 1` (a checkpoint of another participant program or "
            "version)");
  auto law = make_wall(wall_settings(WallKind::tube_law));
  EXPECT_EQ(error_of([&] { law->load_state(ring->save_state(5), 5); }),
            "tube wall restart state: written as `partita-tube-solid ring state 1`, expected "
            "`partita-tube-solid tube-law state 1` (a checkpoint of another wall model, "
            "participant program or version)");
  // Another grid: the size is named, and the fluid is left as it was.
  FluidOptions coarse = fluid_options();
  coarse.cells = 8;
  const auto coarse_blob = TubeFluid(coarse).save_state(5);
  const TubeFluid::State before = fluid.state();
  const std::string e = error_of([&] { fluid.load_state(coarse_blob, 5); });
  EXPECT_NE(e.find("tube fluid restart state: entry #3 at byte"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a list of 16 doubles; found 8"), std::string::npos) << e;
  EXPECT_TRUE(bitwise_equal(fluid.state().area, before.area));
  // Truncated anywhere: an Error, never a crash or a partial load.
  for (std::size_t n = 0; n < fluid_blob.size(); n += 7) {
    const std::vector<std::uint8_t> cut(fluid_blob.begin(),
                                        fluid_blob.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(error_of([&] { fluid.load_state(cut, 5); }), "(no error)") << n;
    EXPECT_NE(error_of([&] { ring->load_state(cut, 5); }), "(no error)") << n;
  }
  auto longer = fluid_blob;
  longer.push_back(0);
  EXPECT_NE(error_of([&] { fluid.load_state(longer, 5); }).find("expected the end of the blob"),
            std::string::npos);
}

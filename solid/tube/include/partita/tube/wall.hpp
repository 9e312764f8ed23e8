#pragma once
// Wall models of the 1D elastic tube: each cell's wall answers a pressure with an area.
// The fluid works per unit density (kinematic pressure p in m^2/s^2); the wall sees the
// dynamic pressure rho_f (p - p0) in Pa. Cells are independent (no axial wall coupling).
//
// (a) Tube law, no wall inertia (Degroote et al., Comput. Struct. 86 (2008) 2224,
//     doi:10.1016/j.compstruc.2008.05.005):
//       A = A0 ((p0 - 2 c^2) / (p - 2 c^2))^2,   c^2 = E h / (2 rho_f r0),  A0 = pi r0^2
//     c is the Moens-Korteweg wave speed [m/s]; E [Pa], h [m], rho_f [kg/m^3], r0 [m].
//     Defined only for p < 2 c^2 (the area grows without bound as p -> 2 c^2).
//     Linearized: dA/dp = 2 A / (2 c^2 - p) = A0 / c^2 at p = p0.
// (b) Thin ring with inertia: wall density rho_s [kg/m^3], thickness h_s [m],
//       rho_s h_s d2r/dt2 + (E h_s / r0^2) (r - r0) = rho_f (p - p0)        [Pa]
//     (hoop stress E (r - r0)/r0 over thickness h_s, curvature 1/r0), A = pi r^2.
//     Natural frequency omega = sqrt(E / (rho_s r0^2)) [rad/s]. Its static limit
//     A ~ A0 (1 + 2 r0 rho_f (p - p0) / (E h_s)) equals the linearized tube law with h = h_s.
//     Backward Euler on (r, w = dr/dt), the same time discretization as the fluid:
//       r^{n+1} - r^n = dt w^{n+1},
//       rho_s h_s (w^{n+1} - w^n)/dt + (E h_s / r0^2)(r^{n+1} - r0) = rho_f (p^{n+1} - p0)
//     (first-order, dissipative: the numerical frequency is atan(omega dt)/dt and each step
//     damps the amplitude by 1/sqrt(1 + (omega dt)^2)). rho_s = 0 gives the quasi-static ring.
//
// Use with implicit coupling: solve_window() never changes the committed state; commit()
// accepts the last solve; save_checkpoint()/restore_checkpoint() bracket a window.
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace partita {
class Config;
class StateWriter;
class StateReader;
}

namespace partita::tube {

struct TubeLawOptions {
  double r0 = 0.5641895835477563;     // m, reference radius (A0 = pi r0^2 = 1 m^2)
  double young_modulus = 1.0e4;       // Pa
  double wall_thickness = 1.0;        // m, h
  double fluid_density = 1.0;         // kg/m^3, rho_f
  double p0 = 0.0;                    // m^2/s^2, kinematic pressure at which A = A0
  double wave_speed_squared() const;  // c^2 = E h / (2 rho_f r0), m^2/s^2
};

struct RingOptions {
  double r0 = 0.5641895835477563;    // m
  double young_modulus = 1.0e4;      // Pa
  double wall_thickness = 1.0;       // m, h_s
  double wall_density = 1.0;         // kg/m^3, rho_s
  double fluid_density = 1.0;        // kg/m^3, rho_f
  double p0 = 0.0;                   // m^2/s^2
  double natural_frequency() const;  // sqrt(E / (rho_s r0^2)), rad/s
};

class WallModel {
 public:
  virtual ~WallModel() = default;
  virtual int cells() const = 0;
  // Area A^{n+1} [m^2] at the cell centres for the kinematic pressure p^{n+1}; does not commit.
  virtual const Eigen::VectorXd& solve_window(const Eigen::VectorXd& pressure, double dt) = 0;
  virtual void commit() = 0;
  virtual void save_checkpoint() = 0;
  virtual void restore_checkpoint() = 0;
  virtual const Eigen::VectorXd& area() const = 0;  // committed area

  // Restart (protocol 2): the committed state bit for bit, as a checked blob
  // (partita/interfaces/state.hpp) tagged with the model and the window it was saved at (the
  // start of that window). load_state() throws partita::Error naming what did not match for a
  // blob of another model, window or grid size, and leaves the wall as if just committed.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void load_state(std::span<const std::uint8_t> blob, std::uint64_t window);

 protected:
  virtual const char* state_format() const = 0;
  virtual void write_state(StateWriter& w) const = 0;
  virtual void read_state(StateReader& r) = 0;
};

// (a) Stateless apart from the last answer; checkpoints are no-ops.
class TubeLaw final : public WallModel {
 public:
  TubeLaw(const TubeLawOptions& options, int cells);
  int cells() const override { return static_cast<int>(committed_.size()); }
  const Eigen::VectorXd& solve_window(const Eigen::VectorXd& pressure, double dt) override;
  void commit() override { committed_ = pending_; }
  void save_checkpoint() override {}
  void restore_checkpoint() override {}
  const Eigen::VectorXd& area() const override { return committed_; }

  // A(p) and dA/dp of one cell; throws NumericalError when p >= 2 c^2 (`cell` names it).
  double area_of(double p, int cell = -1) const;
  double slope_of(double p, int cell = -1) const;
  const TubeLawOptions& options() const { return opt_; }

 protected:
  const char* state_format() const override { return "partita-tube-solid tube-law state 1"; }
  void write_state(StateWriter& w) const override;
  void read_state(StateReader& r) override;

 private:
  TubeLawOptions opt_;
  double a0_, c2_;
  Eigen::VectorXd committed_, pending_;
};

// (b) State (r, w) per cell.
class Ring final : public WallModel {
 public:
  struct State {
    Eigen::VectorXd radius;    // m
    Eigen::VectorXd velocity;  // m/s, dr/dt
  };
  Ring(const RingOptions& options, int cells);
  int cells() const override { return static_cast<int>(committed_.radius.size()); }
  const Eigen::VectorXd& solve_window(const Eigen::VectorXd& pressure, double dt) override;
  void commit() override;
  void save_checkpoint() override { checkpoint_ = committed_; }
  void restore_checkpoint() override { committed_ = checkpoint_; }
  const Eigen::VectorXd& area() const override { return area_; }

  const State& state() const { return committed_; }
  void set_state(const State& s);  // e.g. an initial displacement
  const RingOptions& options() const { return opt_; }

 protected:
  const char* state_format() const override { return "partita-tube-solid ring state 1"; }
  void write_state(StateWriter& w) const override;
  void read_state(StateReader& r) override;

 private:
  RingOptions opt_;
  State committed_, pending_, checkpoint_;
  Eigen::VectorXd area_, pending_area_;
};

enum class WallKind { tube_law, ring };

struct WallSettings {
  WallKind kind = WallKind::tube_law;
  double length = 10.0;  // m, for the interface points (cell centres)
  int cells = 100;
  TubeLawOptions tube_law;
  RingOptions ring;
};

// Reads the solid's settings table (keys in solid/tube/README.md); errors name file, key, value
// and accepted range; keys of the other model are errors.
WallSettings read_wall_settings(const Config& settings);
std::unique_ptr<WallModel> make_wall(const WallSettings& settings);

}  // namespace partita::tube

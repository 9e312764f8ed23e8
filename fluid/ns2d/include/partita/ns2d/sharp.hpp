#pragma once
// Sharp-interface direct forcing of a body held fixed in the grid (rigid walls, the Turek-Hron
// cylinder and flag): no delta function; the no-slip condition is imposed on the MAC faces
// themselves (Fadlun, Verzicco, Orlandi & Mohd-Yusof 2000, doi:10.1006/jcph.2000.6484, the
// "linear interpolation" variant of their sec. 3; Balaras 2004, doi:10.1016/S0045-7930(03)
// 00058-6, for the choice of direction).
//
// Every stored face (x-faces and y-faces separately) is classified against the closed outline:
//   solid     inside the outline or on it (within 1e-9 of the body's size; so faces on edges
//             that lie on grid lines are held alike on every side): target 0;
//   interface outside, with a solid neighbour of the same kind ACROSS its grid line (x-faces:
//             the faces above and below; y-faces: left and right), where the component is
//             tangential to the wall: its target comes from the line through the boundary point
//             B (velocity 0) and the next face E outward along that direction,
//                 u_F = w u_E,   w = a / (a + |FE|),   0 <= w < 1 (<= 1/2 on a uniform grid),
//             a = |FB| < |FI|, found by bisection of the same inside test along F->I so the
//             crossing and the classification never disagree (I exactly on the boundary: F is
//             left free, I's own target is the exact condition). Of two solid neighbours the
//             one with the smaller a is used. E must be a free fluid face (no body beyond it
//             on the line), so no target reads another forced face;
//   fluid     the rest, untouched. A face whose solid neighbour lies along its own direction
//             carries the wall-normal component: it stays free, the solid face beyond (0)
//             closes its stencil (the normal velocity at a no-slip wall grows like n^2, so this
//             is second order too), and the cell beside the wall keeps a free face.
// The target is a linear reconstruction of a field that vanishes at B: it misses a parabola by
// |u''| a (a + h)/2, so the wall velocity error is O(h^2) (measured 2.06-2.11 on an immersed
// channel, tests/fluid/test_ns2d_sharp.cpp), against O(h) for a delta-function body.
// Quadratic reconstruction (`interpolation = "quadratic"`, the case files' default since
// earlier work; the constructor's and Solver::add_sharp_body's default is the linear one, which
// the unit tests measure): the parabola through B (0),
// E and the next face E2 beyond it on the same line (x1 = a + |FE|, x2 = x1 + |EE2| from B),
//     u_F = q1 u_E + q2 u_E2,  q1 = a (x2 - a) / (x1 (x2 - x1)),  q2 = -a (x1 - a) / (x2 (x2 - x1)),
// so 0 <= q1 < 1 and -1/3 < q2 <= 0 on a uniform grid (interpolation inside [B, E2]); it is exact
// for the parabola of a wall-bounded profile, which the linear one misses by the curvature of
// a boundary layer only a few cells thick (Re 20-200 at D/20-D/40). The reconstruction along
// the normal of Gilmanov & Sotiropoulos (2005) is quadratic for the same reason. A row whose E2
// is not a free face (an interface face of this body, a face another body forces, the grid's
// end) keeps the linear target, so the quadratic one adds no limit below; the
// cut-face continuity below keeps its linear profile. The weights sum to up to 4/3 in absolute
// value, so the contraction argument of "Targets from the last step" below does not cover it;
// the flag-root test measures its stability instead. Measured (BENCHMARKS.md, "Sharp bodies:
// quadratic reconstruction"): at D/20 the 2D-1 lift error falls from +33 % to +7.9 % and the
// 2D-2 lift maximum from -42 % to -30 %; at D/40, -12.7 % to -4.9 %.
//
// As for DirectForcing (immersed.hpp), the forcing is computed on the explicit predictor u~ of
// the step, g_f = (target_f - u~_f)/dt on solid and interface faces, and enters the
// right-hand side of the implicit momentum solve, so a steady state satisfies it exactly.
// Targets from the last step: target_f = w u_E^n reads E at the end of the last step, not in
// the predictor. (Read from the predictor, the target carried the old pressure gradient at E;
// where a cell's continuity pins a free face to F, and the next cell's pins E (the flag's
// root corners), that closed a loop the incremental projection fed: the slip grew ~10 % a
// step and CFD2 at D/20 blew up for 3 of 7 placements of the body (half a cell downstream
// among them), sooner at a smaller dt. From u^n the loop is E^{n+1} = -w E^n + ..., a
// contraction for w < 1 whatever dt; the price is a one-step lag, a slip of
// w |E^{n+1} - E^n| = O(dt). The cut faces' k u_E below is read from u^n for the same reason.
// Tests/fluid/test_ns2d_sharp.cpp, TheFlagsRootCornersStayStableAtAnyTimeStep.)
// Cut-face continuity (`continuity = "cut"`, the default): the cells' continuity counts, for
// every forced face whose own stretch of its cell's side the outline crosses (x-faces: y from
// yf_j to yf_{j+1}), the flux of the fluid part of that stretch instead of the face's value
// times the whole side: the line through the crossing B and a free face E beyond (the same line
// an interface face interpolates on), integrated over the fluid part of length L,
//     flux / h_seg = k u_E,  k = L^2 / (2 |EB| h_seg),
// exact for a velocity linear in the distance from the wall. With the faces' own values (0 on a
// solid face) a cell the wall crosses past its middle had its free face pinned by zero fluxes:
// the effective wall jumped by up to a cell as the body moved across the grid. The correction
// enters the projection's right-hand side only (the matrix is unchanged): a mass source in the
// cut cells (Kim, Kim & Choi 2001, doi:10.1006/jcph.2001.6778; the cut-cell continuity of Seo
// & Mittal 2011, doi:10.1016/j.jcp.2011.06.003), so D u + (cut term) = 0 there.
// The projection treats forced faces as prescribed (Solver, solver.hpp), so the pressure sees
// the body as a wall and the forced faces keep their targets through it (the faces E they
// read still move, by dt |G phi|: slip() measures the miss at the end of a step). Where a
// cell outside the outline has all four faces forced (a step of the staircase of a curved
// outline, a concave corner), the Solver gives one of its interface faces back to the fluid
// (`release`): not forced, corrected by the projection, so the cell keeps its continuity
// equation and its pressure. (Keeping the forcing on that face and only letting the projection
// correct it was tried first: its target and the cell's continuity then disagree at a steady
// state, the slip stayed at 2.5e-4 m/s in CFD1 at D/20 and the pressure of the cell kept
// growing, 156 to 431 Pa from t = 4 to 12 s, since the forcing cancels the pressure gradient
// on every face of the cell.) The explicit
// predictor needs the viscous limit nu dt (1/hx^2 + 1/hy^2) <= 1/2 (Solver::stable_dt).
// Force of the fluid on the body per unit depth (N/m): the momentum the forcing removes plus
// the pressure correction the projection did not apply on the forced faces,
//     F_body = -rho [sum_f g_f V_f + sum_f (G phi)_f V_f]     (V_f the face control volumes;
//                                                             released faces in neither sum),
// exact by the discrete momentum balance (the fluid inside is held at rest, so its inertia
// term vanishes for a fixed body; tested against the driving force of an immersed channel).
//
// Moving bodies (Solver::move_sharp_body; docs/fluid_ns2d.md, "Moving sharp bodies"): a body
// built with vertex velocities (m/s) is classified like a fixed one at its current outline,
// and every target carries the wall velocity u_B at its crossing B (linear along the outline
// segment): u_F = u_B + w (u_E - u_B), u_B + q1 (u_E - u_B) + q2 (u_E2 - u_B), cut faces
// flux/h = u_B + k (u_E - u_B); solid faces are held at the velocity of the nearest outline
// point. With no velocities (at rest) every expression is the fixed body's, bit for bit.
// body_force adds the inertia of the held fluid, rho d/dt int_body u dA (held_momentum).
// A body may reach through the domain's sides and across a periodic direction (vessel walls,
// channel walls): prescribed faces inside it keep their boundary values.
// Limits (refused with partita::Error naming the face): each interface face needs its outward
// face E inside the grid and free (gaps of a body, and between bodies, more than two faces wide
// along every grid line).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

class SharpBody {
 public:
  // `outline`: closed counter-clockwise polygon, m (no repeated closing vertex); `op` the
  // solver's operators (for the face control volumes).
  // `quadratic`: the interface faces' targets from the quadratic reconstruction (above)
  // instead of the linear one.
  // `vertex_velocity` (m/s, one per outline vertex, or empty: at rest): the wall velocity of a
  // moving body (sharp.hpp, "Moving bodies" below); the targets then carry it.
  SharpBody(const MacLayout& layout, const Operators& op,
            std::vector<std::array<double, 2>> outline, bool quadratic = false,
            std::vector<std::array<double, 2>> vertex_velocity = {});
  bool quadratic() const { return quadratic_; }
  const std::vector<std::array<double, 2>>& outline() const { return outline_; }
  // Vertex velocities, m/s (empty: at rest).
  const std::vector<std::array<double, 2>>& vertex_velocity() const { return velocity_; }
  // The body's velocity at (x, y), m/s: that of the nearest point of the outline, linear along
  // its segment between the vertex velocities (0 at rest). On the outline it is the wall
  // velocity; inside, the velocity the solid faces are held at (docs/fluid_ns2d.md, "Moving
  // sharp bodies").
  std::array<double, 2> velocity_at(double x, double y) const;
  // int_body u dA = d/dt int_body x dA (m^3/s per depth) from the outline and its vertex
  // velocities: the momentum of the fluid the body holds, per unit density.
  std::array<double, 2> held_momentum() const;
  // Inertia of the held fluid, d/dt int_body u dA (m^3/s^2 per depth), added by body_force
  // (Uhlmann 2005, eq. 13): the Solver sets it each step from held_momentum() of two steps.
  void set_inertia(std::array<double, 2> rate) { inertia_ = rate; }
  std::array<double, 2> inertia() const { return inertia_; }
  // The forcing alone, -rho [sum g V + sum (G phi) V], N/m (body_force without the inertia).
  std::array<double, 2> forcing_force(double rho) const { return {-rho * sum_[0], -rho * sum_[1]}; }

  // Adds g (m/s^2) computed from the predictor (u, v) to (gu, gv).
  // The targets (w u_E, or q1 u_E + q2 u_E2) are read from (u_last, v_last), the field at the end of the last step,
  // not from the predictor (sharp.hpp, "Targets from the last step").
  void compute_force(const Vec& u, const Vec& v, const Vec& u_last, const Vec& v_last, double dt,
                     Vec& gu, Vec& gv);
  // The projection leaves the forced (solid and interface) faces alone, so their pressure
  // correction -dt G phi is momentum the body takes: adds sum_forced V_f (G phi)_f to the force
  // of this step (call after compute_force, with the step's G phi on the x- and y-faces).
  void add_projection_force(const Vec& gx_phi, const Vec& gy_phi);
  // Cut-face continuity (on by default; set_cut_continuity(false) gives the faces' own
  // values): adds to (du, dv), on every forced face whose stretch of its cell's side the
  // outline crosses, the flux of the fluid part of that stretch per length, k u_E read from
  // (u_last, v_last) as the targets are, minus the face's value in (u, v). The Solver adds
  // D (du, dv) to the divergence it projects.
  void add_cut_flux(const Vec& u, const Vec& v, const Vec& u_last, const Vec& v_last, Vec& du,
                    Vec& dv) const;
  void set_cut_continuity(bool on) { cut_continuity_ = on; }
  bool cut_continuity() const { return cut_continuity_; }
  std::size_t cut_faces() const;  // faces add_cut_flux corrects (0 with the continuity off)
  // Throws partita::Error when this body and `other` force a common face or one interpolates
  // from a face the other forces (bodies closer than two cells).
  void check_apart(const SharpBody& other, const MacLayout& layout) const;
  // Marks every forced face (x-faces in u, y-faces in v): 1 solid, 2 interface.
  void mark_forced(std::vector<char>& u, std::vector<char>& v) const;
  // Interface faces with released[f] != 0 become fluid faces: no forcing, no slip, no force
  // (Solver::add_sharp_body: one face of each cell outside the body that would otherwise have
  // all faces forced). The flags replace any earlier ones; mark_forced still reports them.
  void release(const std::vector<char>& u, const std::vector<char>& v);
  // Rows whose E2 is a forced face (u[f], v[f] != 0: mark_forced of every body, this one
  // included, before the release) keep the linear target: a forced E2 would chain one target
  // to another (Solver::add_sharp_body).
  void keep_linear_where_forced(const std::vector<char>& u, const std::vector<char>& v);
  std::size_t released_faces() const;
  // Records the largest miss of the end-of-step field (m/s): |u_F - target| on interface faces,
  // |u| on solid faces.
  void measure_slip(const Vec& u, const Vec& v);
  // Force of the fluid on the body per unit depth, N/m, for fluid density rho (kg/m^3).
  std::array<double, 2> body_force(double rho) const;
  double slip() const { return slip_; }

  // Face counts (diagnostics and tests): solid and interface faces, x- and y-faces together.
  std::size_t solid_faces() const { return solid_u_.size() + solid_v_.size(); }
  std::size_t interface_faces() const { return iface_u_.size() + iface_v_.size(); }
  // Inside test used for the classification: on the outline counts as inside.
  bool inside(double x, double y) const;

  struct Row {
    int face;    // the interface face F
    int outer;   // the face E beyond it, or -1 when a = 0 (F on the boundary: target u_B)
    double w;    // u_F = u_B + w (u_E - u_B) (linear reconstruction; also the distance measure)
    bool released = false;  // a fluid face after all (release)
    int outer2 = -1;        // the face E2 beyond E, or -1 (none, or not free: linear target)
    double q1 = 0.0, q2 = 0.0;  // u_F = u_B + q1 (u_E - u_B) + q2 (u_E2 - u_B) (quadratic)
    double ub = 0.0;  // m/s: the wall velocity's component at the crossing B (0 at rest)
  };
  // Every solid face with the value it is held at (the body's velocity there, m/s).
  const std::vector<int>& solid_u() const { return solid_u_; }
  const std::vector<int>& solid_v() const { return solid_v_; }
  const std::vector<Row>& interface_u() const { return iface_u_; }
  const std::vector<Row>& interface_v() const { return iface_v_; }

 private:
  void classify(const MacLayout& layout, bool x_faces);
  // The interface face's target from the field w (linear or quadratic reconstruction).
  // With u_B = 0 these are, operation for operation, the fixed body's w u_E and
  // q1 u_E + q2 u_E2 (0 + x and x - 0 are x exactly).
  double target(const Row& r, const Vec& w) const {
    if (r.outer < 0) return r.ub;
    if (quadratic_ && r.outer2 >= 0) {
      return r.ub + r.q1 * (w[r.outer] - r.ub) + r.q2 * (w[r.outer2] - r.ub);
    }
    return r.ub + r.w * (w[r.outer] - r.ub);
  }
  // The body's velocity component at (x, y) (x_faces: u, else v), with the outline's copies
  // one period either way where `wrap_x`, `wrap_y` (m, 0: none).
  double component_at(double x, double y, bool x_faces, double wrap_x, double wrap_y) const;

  int band_of(double y) const {
    const int nb = static_cast<int>(bands_.size());
    return std::clamp(static_cast<int>(std::floor((y - band_y0_) / band_h_)), 0, nb - 1);
  }

  std::vector<std::array<double, 2>> outline_;
  std::vector<std::vector<int>> bands_;  // edges (k, k-1) meeting each band of the box
  double band_y0_ = 0.0, band_h_ = 1.0;  // m
  std::vector<std::array<double, 2>> velocity_;  // m/s per vertex, empty at rest
  std::vector<double> solid_val_u_, solid_val_v_;  // m/s: the solid faces' held values
  std::array<double, 2> inertia_{0.0, 0.0};
  std::array<double, 4> box_{};  // x_min, x_max, y_min, y_max of the outline
  double tol_ = 0.0;             // m: points this close to the outline count as inside
  std::vector<int> solid_u_, solid_v_;
  std::vector<Row> iface_u_, iface_v_;
  struct CutRow {
    int face;   // the forced face
    int outer;  // the free face E its fluid part's velocity is read from
    double k;   // flux / h_seg = k u_E + kb
    bool released = false;
    double kb = 0.0;  // m/s: (1 - k) u_B, the wall velocity's share (0 at rest)
  };
  std::vector<CutRow> cut_u_, cut_v_;
  bool cut_continuity_ = true;
  bool quadratic_ = false;
  Vec vol_u_, vol_v_;
  std::array<double, 2> sum_{0.0, 0.0};  // sum_f g_f V_f, m^3/s^2 per depth
  double slip_ = 0.0;
};

// Closed polygon approximating a circle of radius r about (cx, cy), vertices every <= ds (m),
// counter-clockwise: the outline a sharp circle body is classified against.
std::vector<std::array<double, 2>> circle_outline(double cx, double cy, double r, double ds);

}  // namespace partita::ns2d

// The MAC operators on a stretched tensor-product grid (operators.hpp): symmetry of the
// volume-weighted Laplacians, G = -W_f^{-1} D^T W_c, second-order convergence on smoothly
// stretched grids (Taylor-Green, Poiseuille), the uniform grid's five-point stencil unchanged,
// the immersed-boundary transfer on the uniform block and its refusal elsewhere.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"
#include "flow_fixtures.hpp"

using namespace partita::ns2d;
using partita::test::periodic_box;

namespace {

constexpr double kPi = std::numbers::pi;

// Faces x_i = L [xi_i + a (sin(2 pi xi_i + phi) - sin phi) / (2 pi)], xi_i = i/n: smooth
// stretching (neighbouring spacings differ by O(h^2)), spacing ratio up to (1+a)/(1-a).
std::vector<double> smooth_faces(int n, double length, double a, double phi) {
  std::vector<double> f;
  for (int i = 0; i <= n; ++i) {
    const double xi = static_cast<double>(i) / n;
    f.push_back(length * (xi + a * (std::sin(2 * kPi * xi + phi) - std::sin(phi)) / (2 * kPi)));
  }
  f.back() = length;
  return f;
}

BoundaryConditions channel() {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(1.0, 0.0, 1.0, 0.0);
  bc.wall_speed = {0.0, 0.0, 0.3, -0.2};  // sliding walls exercise the ghost terms
  return bc;
}

// A grid stretched the way a case stretches it: uniform block, geometric growth outside.
Grid block_grid(double h) {
  Stretch sx{0.6, 1.2, h, 1.1, 4 * h};
  Stretch sy{0.3, 0.7, h, 1.1, 4 * h};
  return Grid::from_faces(stretched_faces(0.0, 2.0, sx, "x"), stretched_faces(0.0, 1.0, sy, "y"));
}

std::vector<MacLayout> stretched_layouts() {
  std::vector<MacLayout> out;
  out.emplace_back(Grid::from_faces(smooth_faces(24, 2.0, 0.5, 0.4), smooth_faces(16, 1.0, 0.4, 1.1)),
                   channel());
  out.emplace_back(block_grid(0.05), channel());
  out.emplace_back(Grid::from_faces(smooth_faces(20, 2 * kPi, 0.5, 0.4),
                                    smooth_faces(18, 2 * kPi, 0.4, 1.1)),
                   periodic_box());
  return out;
}

Vec random_vec(Eigen::Index n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Vec v(n);
  for (auto& x : v) x = d(gen);
  return v;
}

// Relative asymmetry |W L - (W L)^T| / |W L| restricted to the free faces.
double weighted_asymmetry(const SpMat& l, const Vec& w, const std::vector<bool>& fixed) {
  SpMat k = w.asDiagonal() * l;
  k.prune([&](Eigen::Index r, Eigen::Index c, double) {
    return !fixed[static_cast<std::size_t>(r)] && !fixed[static_cast<std::size_t>(c)];
  });
  return SpMat(k - SpMat(k.transpose())).norm() / k.norm();
}

std::vector<bool> fixed_u(const MacLayout& m) {
  std::vector<bool> f(static_cast<std::size_t>(m.n_u()));
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) f[static_cast<std::size_t>(m.u_index(i, j))] = m.u_dirichlet(i);
  }
  return f;
}
std::vector<bool> fixed_v(const MacLayout& m) {
  std::vector<bool> f(static_cast<std::size_t>(m.n_v()));
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) f[static_cast<std::size_t>(m.v_index(i, j))] = m.v_dirichlet(j);
  }
  return f;
}

}  // namespace

TEST(Ns2dStretched, FacesHaveAUniformBlockAndBoundedGrowth) {
  const Stretch s{0.6, 1.2, 0.01, 1.05, 0.05};
  const auto f = stretched_faces(0.0, 2.0, s, "x");
  EXPECT_DOUBLE_EQ(f.front(), 0.0);
  EXPECT_DOUBLE_EQ(f.back(), 2.0);
  double lo_block = 1e9, hi_block = -1e9;
  for (std::size_t k = 1; k < f.size(); ++k) {
    const double d = f[k] - f[k - 1];
    EXPECT_GT(d, 0.0);
    EXPECT_LE(d, 0.05 * (1 + 1e-9));
    if (std::abs(d - 0.01) < 1e-12) {
      lo_block = std::min(lo_block, f[k - 1]);
      hi_block = std::max(hi_block, f[k]);
    }
    if (k >= 2) {
      const double r = d / (f[k - 1] - f[k - 2]);
      EXPECT_LT(std::max(r, 1 / r), 1.05 + 2e-3) << "face " << k;  // q solved slightly off 1.05
    }
  }
  EXPECT_LE(lo_block, 0.6 + 1e-12);
  EXPECT_GE(hi_block, 1.2 - 1e-12);
  try {
    stretched_faces(0.0, 2.0, Stretch{0.6, 1.2, 0.01, 1.7, 0.05}, "x");
    FAIL() << "no error";
  } catch (const partita::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("growth"), std::string::npos) << e.what();
  }
}

TEST(Ns2dStretched, LaplaciansAreSymmetricInTheVolumeWeights) {
  for (const auto& m : stretched_layouts()) {
    const auto op = build_operators(m);
    const double au = weighted_asymmetry(op.lap_u, op.vol_u, fixed_u(m));
    const double av = weighted_asymmetry(op.lap_v, op.vol_v, fixed_v(m));
    EXPECT_LT(au, 1e-14);
    EXPECT_LT(av, 1e-14);
    // Unweighted they are not symmetric: the check has teeth.
    EXPECT_GT(weighted_asymmetry(op.lap_u, Vec::Ones(m.n_u()), fixed_u(m)), 1e-3);
    // The pressure matrix: W_c D G symmetric.
    const double ap = weighted_asymmetry(op.pressure, op.vol_p,
                                         std::vector<bool>(static_cast<std::size_t>(m.n_p())));
    EXPECT_LT(ap, 1e-14);
  }
}

TEST(Ns2dStretched, GradientIsMinusTheAdjointOfTheDivergence) {
  for (const auto& m : stretched_layouts()) {
    const auto op = build_operators(m);
    const auto fu = fixed_u(m);
    const auto fv = fixed_v(m);
    // <G p, u>_{W_f} = -<p, D u>_{W_c} for every p and every u vanishing on prescribed faces.
    const Vec p = random_vec(m.n_p(), 1);
    Vec u = random_vec(m.n_u(), 2);
    Vec v = random_vec(m.n_v(), 3);
    for (Eigen::Index r = 0; r < u.size(); ++r) {
      if (fu[static_cast<std::size_t>(r)]) u[r] = 0.0;
    }
    for (Eigen::Index r = 0; r < v.size(); ++r) {
      if (fv[static_cast<std::size_t>(r)]) v[r] = 0.0;
    }
    const double lhs = (op.grad_x * p).cwiseProduct(op.vol_u).dot(u) +
                       (op.grad_y * p).cwiseProduct(op.vol_v).dot(v);
    const double rhs = -(op.div_u * u + op.div_v * v).cwiseProduct(op.vol_p).dot(p);
    EXPECT_NEAR(lhs, rhs, 1e-13 * std::abs(rhs));
    // Entry by entry on the free rows: G = -W_f^{-1} D^T W_c.
    const SpMat gx = -(op.vol_u.cwiseInverse().asDiagonal() * SpMat(op.div_u.transpose()) *
                       op.vol_p.asDiagonal());
    double worst = 0.0;
    const Eigen::MatrixXd dg = Eigen::MatrixXd(op.grad_x) - Eigen::MatrixXd(gx);
    for (Eigen::Index r = 0; r < dg.rows(); ++r) {
      if (!fu[static_cast<std::size_t>(r)]) worst = std::max(worst, dg.row(r).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-12 * Eigen::MatrixXd(op.grad_x).cwiseAbs().maxCoeff());
  }
}

TEST(Ns2dStretched, UniformGridKeepsTheFivePointStencil) {
  // On a uniform grid the flux-form operators are the classic ones, to round-off.
  const double h = 0.1, k = 0.05;
  const MacLayout m(Grid::uniform(20, 20, 0.0, 0.0, 2.0, 1.0), channel());
  const auto op = build_operators(m);
  const int r = m.u_index(5, 7);
  EXPECT_NEAR(op.lap_u.coeff(r, r), -2 / (h * h) - 2 / (k * k), 1e-10);
  EXPECT_NEAR(op.lap_u.coeff(r, m.u_index(6, 7)), 1 / (h * h), 1e-11);
  EXPECT_NEAR(op.lap_u.coeff(r, m.u_index(5, 8)), 1 / (k * k), 1e-11);
  const int rw = m.u_index(5, 0);  // south wall row, ghost 2 U - u
  EXPECT_NEAR(op.lap_u.coeff(rw, rw), -2 / (h * h) - 3 / (k * k), 1e-10);
  EXPECT_NEAR(op.bc_u[rw], 2 * 0.3 / (k * k), 1e-10);
  const int ro = m.u_index(20, 7);  // outflow face, mirrored ghost
  EXPECT_NEAR(op.lap_u.coeff(ro, m.u_index(19, 7)), 2 / (h * h), 1e-10);
  EXPECT_NEAR(op.grad_x.coeff(ro, m.p_index(19, 7)), -2 / h, 1e-12);
  EXPECT_NEAR(op.grad_x.coeff(r, m.p_index(5, 7)), 1 / h, 1e-12);
  EXPECT_NEAR(op.div_v.coeff(m.p_index(3, 4), m.v_index(3, 5)), 1 / k, 1e-12);
  EXPECT_NEAR(op.vol_u[ro], 0.5 * h * k, 1e-15);
  // Convection against the uniform Morinishi formula on a random field.
  const Vec u = random_vec(m.n_u(), 4);
  const Vec v = random_vec(m.n_v(), 5);
  Vec nu, nv;
  convection(m, u, v, 0.0, nu, nv);
  auto U = [&](int i, int j) { return u[m.u_index(i, j)]; };
  auto V = [&](int i, int j) { return v[m.v_index(i, j)]; };
  const int i = 5, j = 7;
  const double ue = 0.5 * (U(i, j) + U(i + 1, j)), uw = 0.5 * (U(i - 1, j) + U(i, j));
  const double un = 0.5 * (U(i, j) + U(i, j + 1)), us = 0.5 * (U(i, j - 1) + U(i, j));
  const double vn = 0.5 * (V(i - 1, j + 1) + V(i, j + 1)), vs = 0.5 * (V(i - 1, j) + V(i, j));
  EXPECT_NEAR(nu[r], (ue * ue - uw * uw) / h + (un * vn - us * vs) / k, 1e-12);
}

namespace {

struct TaylorGreen {
  double nu;
  double f(double t) const { return std::exp(-2.0 * nu * t); }
  double u(double x, double y, double t) const { return std::sin(x) * std::cos(y) * f(t); }
  double v(double x, double y, double t) const { return -std::cos(x) * std::sin(y) * f(t); }
  double p(double x, double y, double t) const {
    return 0.25 * (std::cos(2 * x) + std::cos(2 * y)) * f(t) * f(t);
  }
};

// Max error of u and v after t_end on an n x n smoothly stretched periodic grid.
double stretched_tg_error(int n, double a) {
  const double nu = 0.05, t_end = 0.5;
  Solver s(MacLayout(Grid::from_faces(smooth_faces(n, 2 * kPi, a, 0.4),
                                      smooth_faces(n, 2 * kPi, 0.8 * a, 1.1)),
                     periodic_box()),
           nu);
  const double hmin = std::min(s.layout().grid().min_hx(), s.layout().grid().min_hy());
  const double dt = t_end / std::ceil(t_end / (0.1 * hmin));
  TaylorGreen tg{nu};
  s.set_initial([&](double x, double y) { return tg.u(x, y, 0.0); },
                [&](double x, double y) { return tg.v(x, y, 0.0); },
                [&](double x, double y) { return tg.p(x, y, -0.5 * dt); });
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) s.step(dt);
  const auto& m = s.layout();
  const auto& g = m.grid();
  double e = 0.0;
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - tg.u(g.xf(i), g.yc(j), s.time())));
    }
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) {
      e = std::max(e, std::abs(s.v()[m.v_index(i, j)] - tg.v(g.xc(i), g.yf(j), s.time())));
    }
  }
  EXPECT_LT(s.max_divergence(), 1e-10);
  return e;
}

}  // namespace

TEST(Ns2dStretched, TaylorGreenIsSecondOrderOnASmoothlyStretchedGrid) {
  // Spacing ratio max/min = (1 + a)/(1 - a) = 3 in x at a = 0.5. The local truncation error of
  // the finite-volume operators is O(h) where the spacing varies (the face is off the middle of
  // the centres by O(h^2)), but that error is a difference of a smooth function and the global
  // error stays O(h^2) (supraconvergence); the test measures it.
  std::vector<double> err;
  for (int n : {16, 32, 64}) err.push_back(stretched_tg_error(n, 0.5));
  const double p1 = std::log2(err[0] / err[1]);
  const double p2 = std::log2(err[1] / err[2]);
  std::printf("Taylor-Green, stretched grid: errors %.3e %.3e %.3e, orders %.3f %.3f\n", err[0],
              err[1], err[2], p1, p2);
  EXPECT_GT(p2, 1.8);
  EXPECT_LT(p2, 2.3);
}

TEST(Ns2dStretched, PoiseuilleIsSecondOrderOnAWallStretchedGrid) {
  // Body-force-driven channel, walls at y = 0 and H, grid refined toward the walls
  // (y = H [eta - a sin(2 pi eta)/(2 pi)], spacing ratio 3): steady u = g y (H - y)/(2 nu).
  const double H = 1.0, nu = 1.0, gx = 8.0;
  std::vector<double> err;
  for (int n : {8, 16, 32}) {
    BoundaryConditions bc;
    bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::wall,
               BoundaryKind::wall};
    std::vector<double> yf;
    for (int j = 0; j <= n; ++j) {
      const double eta = static_cast<double>(j) / n;
      yf.push_back(H * (eta - 0.5 * std::sin(2 * kPi * eta) / (2 * kPi)));
    }
    yf.back() = H;
    Solver s(MacLayout(Grid::from_faces(smooth_faces(4, 0.5, 0.3, 0.0), yf), bc), nu);
    s.set_body_force([&](double, double, double) { return gx; }, {});
    for (int k = 0; k < 300; ++k) s.step(0.01);
    const auto& m = s.layout();
    double e = 0.0;
    for (int j = 0; j < m.ny(); ++j) {
      const double y = m.grid().yc(j);
      const double exact = gx * y * (H - y) / (2 * nu);
      for (int i = 0; i < m.nux(); ++i) e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - exact));
    }
    EXPECT_LT(s.v().cwiseAbs().maxCoeff(), 1e-12);
    err.push_back(e);
  }
  const double p = std::log2(err[1] / err[2]);
  std::printf("Poiseuille, stretched grid: errors %.3e %.3e %.3e, orders %.3f %.3f\n", err[0],
              err[1], err[2], std::log2(err[0] / err[1]), p);
  EXPECT_GT(p, 1.8);
}

TEST(Ns2dStretched, TransferIsAdjointOnTheUniformBlock) {
  const double h = 0.02;
  const MacLayout m(block_grid(h), channel());
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> px(0.7, 1.1), py(0.4, 0.6), w(0.5e-3, 2e-3);
  LagrangianPoints pts;
  for (int k = 0; k < 40; ++k) {
    pts.x.push_back(px(gen));
    pts.y.push_back(py(gen));
    pts.dv.push_back(w(gen));
  }
  const auto op = build_operators(m);
  for (auto kern : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
    Transfer tr(m, pts, kern);
    const Vec u = random_vec(m.n_u(), 1);
    const Vec v = random_vec(m.n_v(), 2);
    const Vec fx = random_vec(40, 3);
    const Vec fy = random_vec(40, 4);
    Vec gu, gv, ux, uy;
    tr.spread(fx, fy, gu, gv);
    tr.interpolate(u, v, ux, uy);
    const Eigen::Map<const Vec> dv(pts.dv.data(), 40);
    // Grid inner product with the face volumes (h^2 under every kernel).
    const double grid_side = gu.cwiseProduct(op.vol_u).dot(u) + gv.cwiseProduct(op.vol_v).dot(v);
    const double point_side = fx.cwiseProduct(dv).dot(ux) + fy.cwiseProduct(dv).dot(uy);
    EXPECT_NEAR(grid_side, point_side, 1e-13 * std::abs(point_side));
    // Total force conserved: sum_f g_f vol_f = sum_k F_k dV_k.
    EXPECT_NEAR(gu.dot(op.vol_u), fx.dot(dv), 1e-14);
  }
}

TEST(Ns2dStretched, PointWhereTheSpacingVariesIsAnError) {
  const MacLayout m(block_grid(0.02), channel());
  LagrangianPoints p;
  p.x = {1.19};  // kernel reaches beyond the block end x = 1.2
  p.y = {0.5};
  p.dv = {1e-3};
  try {
    Transfer tr(m, p, DeltaKernel::roma3);
    FAIL() << "no error";
  } catch (const partita::Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("uniform spacing"), std::string::npos) << msg;
    EXPECT_NE(msg.find("block_x"), std::string::npos) << msg;
  }
  p.x = {0.9};  // inside: fine
  EXPECT_NO_THROW(Transfer(m, p, DeltaKernel::roma3));
}

TEST(Ns2dStretched, CourantNumberUsesTheLocalSpacing) {
  const MacLayout m(block_grid(0.02), channel());
  Solver s(MacLayout(m), 1e-3);
  // A unit u only on one face far out in the coarse cells: the Courant number uses that
  // face's spacing, not the smallest one.
  const int i = m.nx() - 2, j = m.ny() / 2;
  s.u()[m.u_index(i, j)] = 1.0;
  const double h = std::min(m.grid().hx(i - 1), m.grid().hx(i));
  EXPECT_GT(h, 0.05);
  EXPECT_NEAR(s.courant(0.01), 0.01 / h, 1e-12);
  EXPECT_NEAR(s.stable_dt(0.5, 0.0), 0.5 * h, 1e-12);
  s.set_viscous_number(0.05);
  const double hm = 0.02;
  EXPECT_NEAR(s.stable_dt(0.5, 0.0), 0.05 / (1e-3 * 2 / (hm * hm)), 1e-9);
}

namespace {
// A discretely divergence-free field from a stream function at the cell corners,
// u = (psi_{j+1} - psi_j)/dy_j, v = -(psi_{i+1} - psi_i)/dx_i, with psi = 0 on the west,
// south and north sides (no flow through walls and inflow) and random elsewhere.
void solenoidal_field(const MacLayout& m, unsigned seed, Vec& u, Vec& v) {
  const auto& g = m.grid();
  const int nx = m.nx(), ny = m.ny();
  const bool px = m.bc().periodic_x(), py = m.bc().periodic_y();
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> d(-0.01, 0.01);
  std::vector<double> psi(static_cast<std::size_t>((nx + 1) * (ny + 1)));
  auto P = [&](int i, int j) -> double& {
    if (px) i = (i % nx + nx) % nx;
    if (py) j = (j % ny + ny) % ny;
    return psi[static_cast<std::size_t>(i + (nx + 1) * j)];
  };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const bool edge = !px && i == 0;
      const bool wall = !py && (j == 0 || j == ny);
      if (!(px && i == nx) && !(py && j == ny)) P(i, j) = (edge || wall) ? 0.0 : d(gen);
    }
  }
  u = Vec::Zero(m.n_u());
  v = Vec::Zero(m.n_v());
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) u[m.u_index(i, j)] = (P(i, j + 1) - P(i, j)) / g.hy(j);
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) v[m.v_index(i, j)] = -(P(i + 1, j) - P(i, j)) / g.hx(i);
  }
}
}  // namespace

TEST(Ns2dStretched, ConvectionConservesKineticEnergyAndOutflowCarriesItOut) {
  // For a divergence-free field the flux form with transported means is skew-symmetric in the
  // volume weights (Verstappen & Veldman 2003, doi:10.1016/S0021-9991(03)00126-8):
  // sum_a W_a u_a N_a = 1/2 sum over boundary faces of (mass flux) x (transported value)^2,
  // zero in a periodic box; at an outflow it is the kinetic energy leaving,
  // 1/2 sum_j dy_j u_nx^3 + 1/2 sum_j dyf_j ue_j v_{nx-1,j}^2.
  for (const auto& m : stretched_layouts()) {
    BoundaryConditions bc = m.bc();
    bc.wall_speed = {0.0, 0.0, 0.0, 0.0};
    if (bc[Side::west] == BoundaryKind::inflow) bc.inflow = [](double, double) { return 0.0; };
    const MacLayout lay(m.grid(), bc);
    const auto op = build_operators(lay);
    Vec u, v, nu, nv;
    solenoidal_field(lay, 11, u, v);
    ASSERT_LT((op.div_u * u + op.div_v * v).cwiseAbs().maxCoeff(), 1e-12);
    convection(lay, u, v, 0.0, nu, nv);
    const double e = u.cwiseProduct(op.vol_u).dot(nu) + v.cwiseProduct(op.vol_v).dot(nv);
    double expected = 0.0;
    const auto& g = lay.grid();
    if (bc[Side::east] == BoundaryKind::outflow) {
      const int nx = lay.nx();
      for (int j = 0; j < lay.ny(); ++j) expected += 0.5 * g.hy(j) * std::pow(u[lay.u_index(nx, j)], 3);
      for (int j = 1; j < lay.ny(); ++j) {
        const double wb = g.hy(j - 1) / (g.hy(j - 1) + g.hy(j));
        const double ue = wb * u[lay.u_index(nx, j - 1)] + (1 - wb) * u[lay.u_index(nx, j)];
        const double dyf = 0.5 * (g.hy(j - 1) + g.hy(j));
        expected += 0.5 * dyf * ue * std::pow(v[lay.v_index(nx - 1, j)], 2);
      }
    }
    const double scale = u.cwiseAbs2().cwiseProduct(op.vol_u).sum() * u.cwiseAbs().maxCoeff();
    std::printf("energy production %.3e, expected %.3e (scale %.3e)\n", e, expected, scale);
    EXPECT_NEAR(e, expected, 1e-12 * scale);
  }
}

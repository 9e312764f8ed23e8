#include "partita/ns2d/fast_poisson.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "partita/common/error.hpp"

namespace partita::ns2d {
namespace {

using Complex = std::complex<double>;

// Boundary conditions of the 1D pressure operator along one direction (operators.hpp).
enum class Ends { neumann, neumann_dirichlet, periodic };

Ends ends_along(const BoundaryConditions& bc, bool along_x) {
  if (along_x ? bc.periodic_x() : bc.periodic_y()) return Ends::periodic;
  if (along_x && bc[Side::east] == BoundaryKind::outflow) return Ends::neumann_dirichlet;
  return Ends::neumann;
}

// Same tolerance as Grid::is_uniform, per direction.
bool uniform_along(const Grid& g, bool along_x) {
  const int n = along_x ? g.nx() : g.ny();
  const double h = along_x ? g.dx() : g.dy();
  for (int i = 0; i < n; ++i) {
    if (std::abs((along_x ? g.hx(i) : g.hy(i)) - h) > 1e-12 * h) return false;
  }
  return true;
}

// Largest prime factor of n (kissfft has fast radix 2, 3, 4, 5 butterflies; any other prime p
// costs O(p) per element and stage).
int largest_prime_factor(int n) {
  int largest = 1;
  for (int p = 2; p * p <= n; ++p) {
    while (n % p == 0) {
      largest = p;
      n /= p;
    }
  }
  return n > 1 ? std::max(largest, n) : largest;
}

// Transform along a uniform direction of n cells: forward() replaces a row by its coefficients
// in the eigenbasis of the 1D operator (one real number per slot), inverse() undoes it exactly;
// lambda[s] is the eigenvalue of slot s (header comment).
class Transform {
 public:
  Transform(Ends e, int n, double h) : ends_(e), n_(n) {
    const double pi = std::numbers::pi;
    fft_.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    lambda_.resize(static_cast<std::size_t>(n));
    const double s = 4.0 / (h * h);
    for (int k = 0; k < n; ++k) {
      double theta = 0.0;
      switch (e) {
        case Ends::neumann:
          theta = pi * k / n;
          break;
        case Ends::neumann_dirichlet:
          theta = pi * (2 * k + 1) / (2.0 * n);
          break;
        case Ends::periodic:
          theta = 2.0 * pi * ((k + 1) / 2) / n;  // slots 2k-1, 2k: Re and Im of wavenumber k
          break;
      }
      const double sn = std::sin(0.5 * theta);
      lambda_[static_cast<std::size_t>(k)] = -s * sn * sn;
    }
    const auto un = static_cast<std::size_t>(n);
    if (e == Ends::neumann) {
      tw_.resize(un / 2 + 1);
      for (std::size_t k = 0; k < tw_.size(); ++k) tw_[k] = std::polar(1.0, pi * k / (2.0 * n));
      c1_.resize(un / 2 + 1);
      r1_.resize(un);
    } else if (e == Ends::periodic) {
      c1_.resize(un / 2 + 1);
    } else if (n % 2 == 0) {
      const int m = n / 2;
      pre_.resize(static_cast<std::size_t>(m));
      post_.resize(static_cast<std::size_t>(m));
      for (int k = 0; k < m; ++k) {
        pre_[static_cast<std::size_t>(k)] = std::polar(1.0, -pi * (4 * k + 1) / (4.0 * n));
        post_[static_cast<std::size_t>(k)] = std::polar(1.0, -pi * k / n);
      }
      c1_.resize(static_cast<std::size_t>(m));
      c2_.resize(static_cast<std::size_t>(m));
    } else {  // odd n: X_k = Re[e^{-i pi (2k+1)/(4n)} sum_j x_j e^{-i pi j/(2n)} e^{-2 pi i jk/(2n)}]
      pre_.resize(un);
      post_.resize(un);
      for (int k = 0; k < n; ++k) {
        pre_[static_cast<std::size_t>(k)] = std::polar(1.0, -pi * k / (2.0 * n));
        post_[static_cast<std::size_t>(k)] = std::polar(1.0, -pi * (2 * k + 1) / (4.0 * n));
      }
      c1_.assign(2 * un, Complex(0.0, 0.0));
      c2_.resize(2 * un);
    }
  }

  double lambda(int s) const { return lambda_[static_cast<std::size_t>(s)]; }
  std::size_t memory_bytes() const {
    return sizeof(double) * (lambda_.size() + r1_.size()) +
           sizeof(Complex) * (tw_.size() + pre_.size() + post_.size() + c1_.size() + c2_.size());
  }

  void forward(double* x) {
    const int n = n_;
    switch (ends_) {
      case Ends::periodic: {
        fft_.fwd(c1_.data(), x, n);
        x[0] = c1_[0].real();
        for (int k = 1; 2 * k - 1 < n; ++k) {
          x[2 * k - 1] = c1_[static_cast<std::size_t>(k)].real();
          if (2 * k < n) x[2 * k] = c1_[static_cast<std::size_t>(k)].imag();
        }
        break;
      }
      case Ends::neumann: {
        // Makhoul: v = (x_0, x_2, x_4, ..., x_5, x_3, x_1); X_k = Re(e^{-i pi k/(2n)} V_k),
        // X_{n-k} = -Im(e^{-i pi k/(2n)} V_k).
        for (int m = 0; 2 * m < n; ++m) r1_[static_cast<std::size_t>(m)] = x[2 * m];
        for (int m = 0; 2 * m + 1 < n; ++m) r1_[static_cast<std::size_t>(n - 1 - m)] = x[2 * m + 1];
        fft_.fwd(c1_.data(), r1_.data(), n);
        for (int k = 0; 2 * k <= n; ++k) {
          const Complex w = std::conj(tw_[static_cast<std::size_t>(k)]) * c1_[static_cast<std::size_t>(k)];
          x[k] = w.real();
          if (k > 0 && n - k > k) x[n - k] = -w.imag();
        }
        break;
      }
      case Ends::neumann_dirichlet:
        dct4(x);
        break;
    }
  }

  void inverse(double* x) {
    const int n = n_;
    switch (ends_) {
      case Ends::periodic: {
        c1_[0] = Complex(x[0], 0.0);
        for (int k = 1; 2 * k - 1 < n; ++k) {
          c1_[static_cast<std::size_t>(k)] = Complex(x[2 * k - 1], 2 * k < n ? x[2 * k] : 0.0);
        }
        fft_.inv(x, c1_.data(), n);  // scaled by 1/n
        break;
      }
      case Ends::neumann: {
        // V_k = e^{i pi k/(2n)} (X_k - i X_{n-k}), X_n = 0; then v = IFFT(V) and unshuffle.
        for (int k = 0; 2 * k <= n; ++k) {
          const double xnk = (k == 0) ? 0.0 : x[n - k];
          c1_[static_cast<std::size_t>(k)] = tw_[static_cast<std::size_t>(k)] * Complex(x[k], -xnk);
        }
        fft_.inv(r1_.data(), c1_.data(), n);
        for (int m = 0; 2 * m < n; ++m) x[2 * m] = r1_[static_cast<std::size_t>(m)];
        for (int m = 0; 2 * m + 1 < n; ++m) x[2 * m + 1] = r1_[static_cast<std::size_t>(n - 1 - m)];
        break;
      }
      case Ends::neumann_dirichlet: {
        dct4(x);  // C C = (n/2) I
        const double s = 2.0 / n;
        for (int k = 0; k < n; ++k) x[k] *= s;
        break;
      }
    }
  }

 private:
  // X_k = sum_j x_j cos(pi (2j+1)(2k+1)/(4n)), in place.
  void dct4(double* x) {
    const int n = n_;
    if (n % 2 == 0) {
      // z_m = (x_{2m} + i x_{n-1-2m}) e^{-i pi (4m+1)/(4n)}, Z = FFT_{n/2}(z),
      // y_k = Z_k e^{-i pi k/n}: X_{2k} = Re y_k, X_{n-1-2k} = -Im y_k.
      const int m = n / 2;
      for (int k = 0; k < m; ++k) {
        c1_[static_cast<std::size_t>(k)] =
            Complex(x[2 * k], x[n - 1 - 2 * k]) * pre_[static_cast<std::size_t>(k)];
      }
      fft_.fwd(c2_.data(), c1_.data(), m);
      for (int k = 0; k < m; ++k) {
        const Complex y = c2_[static_cast<std::size_t>(k)] * post_[static_cast<std::size_t>(k)];
        x[2 * k] = y.real();
        x[n - 1 - 2 * k] = -y.imag();
      }
    } else {
      for (int j = 0; j < n; ++j) c1_[static_cast<std::size_t>(j)] = x[j] * pre_[static_cast<std::size_t>(j)];
      fft_.fwd(c2_.data(), c1_.data(), 2 * n);
      for (int k = 0; k < n; ++k) {
        x[k] = (c2_[static_cast<std::size_t>(k)] * post_[static_cast<std::size_t>(k)]).real();
      }
    }
  }

  Ends ends_;
  int n_;
  Eigen::FFT<double> fft_;
  std::vector<double> lambda_;
  std::vector<Complex> tw_, pre_, post_, c1_, c2_;
  std::vector<double> r1_;
};

}  // namespace

struct FastPressureSolver::Impl {
  bool along_x = true;  // transformed direction
  int nx = 0, ny = 0;
  int nt = 0, no = 0;   // cells along the transformed and the other direction
  bool singular = false;
  bool periodic_o = false;
  std::unique_ptr<Transform> transform;
  // Other direction: widths c_j, couplings g_j across face j (between cells j-1 and j; g_0 is
  // the periodic wrap face, else 0), diagonal of -T_o.
  std::vector<double> c, g, d;
  // Per (j, k), k fastest: inverse Thomas pivots; periodic o: Sherman-Morrison vector z.
  std::vector<double> inv_pivot, z;
  std::vector<double> sm_ratio, sm_factor;  // per k: beta/gamma, 1/(1 + v.z)
  Vec cell_weight;                          // W_c (singular case)
  mutable std::vector<double> work;         // no x nt, wavenumber fastest
};

namespace {

std::string grid_text(const MacLayout& m) {
  const Grid& g = m.grid();
  std::ostringstream os;
  os << g.nx() << " x " << g.ny() << " cells, dx " << g.min_hx() << ".." << g.max_hx()
     << " m, dy " << g.min_hy() << ".." << g.max_hy() << " m";
  return os.str();
}

}  // namespace

std::string FastPressureSolver::unsuitable(const MacLayout& m, Direction d) {
  const Grid& g = m.grid();
  const bool ux = uniform_along(g, true);
  const bool uy = uniform_along(g, false);
  if (g.nx() < 3 || g.ny() < 3) {
    return "the FFT pressure solver needs at least 3 cells in each direction (grid " +
           grid_text(m) + ")";
  }
  if (d == Direction::x && !ux) {
    return "the FFT pressure solver was asked to transform along x, but the x spacing is not "
           "uniform (grid " + grid_text(m) + ")";
  }
  if (d == Direction::y && !uy) {
    return "the FFT pressure solver was asked to transform along y, but the y spacing is not "
           "uniform (grid " + grid_text(m) + ")";
  }
  if (m.bc().pressure_inlet()) {
    return "the FFT pressure solver has no transform for a pressure inlet (Dirichlet at both x "
           "ends) yet; use pressure_solver = \"cholmod\"";
  }
  if (!ux && !uy) {
    return "the FFT pressure solver needs one direction of uniform spacing to transform along, "
           "but the grid (" + grid_text(m) +
           ") is stretched in both; keep x or y uniform (`[grid] cells`, or `--cells`), or use "
           "pressure_solver = \"cholmod\"";
  }
  return "";
}

FastPressureSolver::FastPressureSolver(const MacLayout& m, Direction dir)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const auto why = unsuitable(m, dir); !why.empty()) throw Error("ns2d: " + why);
  Impl& s = *impl_;
  const Grid& g = m.grid();
  s.nx = g.nx();
  s.ny = g.ny();
  if (dir == Direction::automatic) {
    const bool ux = uniform_along(g, true);
    const bool uy = uniform_along(g, false);
    s.along_x = ux && (!uy || largest_prime_factor(s.nx) <= largest_prime_factor(s.ny));
  } else {
    s.along_x = dir == Direction::x;
  }
  s.nt = s.along_x ? s.nx : s.ny;
  s.no = s.along_x ? s.ny : s.nx;
  s.singular = m.bc().pressure_singular();
  const Ends et = ends_along(m.bc(), s.along_x);
  const Ends eo = ends_along(m.bc(), !s.along_x);
  s.periodic_o = eo == Ends::periodic;
  s.transform = std::make_unique<Transform>(et, s.nt, s.along_x ? g.dx() : g.dy());

  // Other direction, as operators.cpp: G across face j is 1/dxf_j, D of cell j is 1/c_j.
  const Widths w(g, !s.along_x, s.periodic_o);
  const int no = s.no;
  const auto uno = static_cast<std::size_t>(no);
  s.c.resize(uno);
  s.g.assign(uno + 1, 0.0);
  for (int j = 0; j < no; ++j) s.c[static_cast<std::size_t>(j)] = w.cell(j);
  for (int j = 1; j < no; ++j) s.g[static_cast<std::size_t>(j)] = 1.0 / w.face(j);
  if (eo == Ends::periodic) {
    s.g[0] = s.g[uno] = 1.0 / w.face(0);
  } else if (eo == Ends::neumann_dirichlet) {
    s.g[uno] = 2.0 / w.cell(no - 1);  // outflow face: p = 0 half a cell beyond the centre
  }
  s.d.resize(uno);
  for (std::size_t j = 0; j < uno; ++j) s.d[j] = s.g[j] + s.g[j + 1];

  // Pivots of -(T_o + lambda_k C) per wavenumber (Thomas: beta_j = D_j - g_j^2 / beta_{j-1}).
  const int nt = s.nt;
  const auto unt = static_cast<std::size_t>(nt);
  s.inv_pivot.resize(uno * unt);
  if (s.periodic_o) {
    s.z.resize(uno * unt);
    s.sm_ratio.assign(unt, 0.0);
    s.sm_factor.assign(unt, 0.0);
  }
  std::vector<double> diag(uno), zk(uno);
  for (int k = 0; k < nt; ++k) {
    const double lam = s.transform->lambda(k);
    const auto uk = static_cast<std::size_t>(k);
    for (std::size_t j = 0; j < uno; ++j) diag[j] = s.d[j] - lam * s.c[j];
    const bool pinned = s.singular && lam == 0.0;  // k = 0 of a Neumann or periodic transform
    const bool cyclic = s.periodic_o && !pinned;
    double gamma = 0.0;
    if (cyclic) {
      // Sherman-Morrison (Numerical Recipes' cyclic): corners alpha = beta = -g_0, gamma =
      // -diag_0; T' = T with diag_0 - gamma and diag_{m-1} - alpha beta / gamma.
      gamma = -diag[0];
      diag[0] -= gamma;
      diag[uno - 1] -= s.g[0] * s.g[0] / gamma;
    }
    double ib = 0.0;  // 1/beta_{j-1}; 0 before row 0
    for (std::size_t j = 0; j < uno; ++j) {
      const double beta = diag[j] - s.g[j] * s.g[j] * (j == 0 ? 0.0 : ib);
      ib = (pinned && j == 0) ? 0.0 : 1.0 / beta;  // pinned: p^_0[0] = 0, rows 1.. solved
      s.inv_pivot[j * unt + uk] = ib;
    }
    if (cyclic) {
      // z = T'^-1 u, u = (gamma, 0, ..., 0, alpha).
      for (std::size_t j = 0; j < uno; ++j) zk[j] = 0.0;
      zk[0] = gamma;
      zk[uno - 1] = -s.g[0];
      double y = 0.0;
      for (std::size_t j = 0; j < uno; ++j) {
        y = (zk[j] + s.g[j] * (j == 0 ? 0.0 : y)) * s.inv_pivot[j * unt + uk];
        zk[j] = y;
      }
      for (std::size_t j = uno - 1; j-- > 0;) {
        zk[j] += s.g[j + 1] * s.inv_pivot[j * unt + uk] * zk[j + 1];
      }
      const double ratio = -s.g[0] / gamma;  // beta/gamma
      s.sm_ratio[uk] = ratio;
      s.sm_factor[uk] = 1.0 / (1.0 + zk[0] + ratio * zk[uno - 1]);
      for (std::size_t j = 0; j < uno; ++j) s.z[j * unt + uk] = zk[j];
    }
  }
  if (s.singular) {
    Vec wc(m.n_p());
    for (int j = 0; j < s.ny; ++j) {
      for (int i = 0; i < s.nx; ++i) wc[m.p_index(i, j)] = g.hx(i) * g.hy(j);
    }
    s.cell_weight = wc / wc.maxCoeff();
  }
  s.work.resize(uno * unt);
  setup_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FastPressureSolver::~FastPressureSolver() = default;

bool FastPressureSolver::transforms_x() const { return impl_->along_x; }

std::size_t FastPressureSolver::memory_bytes() const {
  const Impl& s = *impl_;
  return sizeof(double) * (s.inv_pivot.size() + s.z.size() + s.work.size() + s.c.size() +
                           s.g.size() + s.d.size() + s.sm_ratio.size() + s.sm_factor.size() +
                           static_cast<std::size_t>(s.cell_weight.size())) +
         s.transform->memory_bytes();
}

void FastPressureSolver::solve(const Vec& rhs, Vec& phi) const {
  const Impl& s = *impl_;
  const int nx = s.nx, ny = s.ny, nt = s.nt, no = s.no;
  const auto unt = static_cast<std::size_t>(nt);
  const auto uno = static_cast<std::size_t>(no);
  if (rhs.size() != static_cast<Eigen::Index>(uno * unt)) {
    throw Error("ns2d: internal error, pressure right-hand side of size " +
                std::to_string(rhs.size()) + " for " + std::to_string(nx * ny) + " cells");
  }
  double* w = s.work.data();
  // Gather: work[o][t] (rows contiguous along x already; transpose when transforming y).
  if (s.along_x) {
    std::copy(rhs.data(), rhs.data() + rhs.size(), w);
  } else {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) w[static_cast<std::size_t>(i) * unt + j] = rhs[i + nx * j];
    }
  }
  if (s.singular) {
    // r' = r - (sum W_c r / W_c0) e_0: PressureSolver's pinned system (header).
    w[0] -= s.cell_weight.dot(rhs) / s.cell_weight[0];
  }
  for (std::size_t o = 0; o < uno; ++o) s.transform->forward(w + o * unt);
  // Batched Thomas over all wavenumbers: b = -c_j r^_j, forward then back substitution.
  const double* ip = s.inv_pivot.data();
  for (std::size_t j = 0; j < uno; ++j) {
    double* row = w + j * unt;
    const double* piv = ip + j * unt;
    const double cj = -s.c[j];
    if (j == 0) {
      for (std::size_t k = 0; k < unt; ++k) row[k] = cj * row[k] * piv[k];
    } else {
      const double gj = s.g[j];
      const double* prev = row - unt;
      for (std::size_t k = 0; k < unt; ++k) row[k] = (cj * row[k] + gj * prev[k]) * piv[k];
    }
  }
  for (std::size_t j = uno - 1; j-- > 0;) {
    double* row = w + j * unt;
    const double* next = row + unt;
    const double* piv = ip + j * unt;
    const double gn = s.g[j + 1];
    for (std::size_t k = 0; k < unt; ++k) row[k] += gn * piv[k] * next[k];
  }
  if (s.periodic_o) {
    // x = y - (v.y)/(1 + v.z) z, v = (1, 0, ..., 0, beta/gamma); sm_factor is 0 when pinned.
    const double* last = w + (uno - 1) * unt;
    std::vector<double> coef(unt);
    for (std::size_t k = 0; k < unt; ++k) {
      coef[k] = (w[k] + s.sm_ratio[k] * last[k]) * s.sm_factor[k];
    }
    for (std::size_t j = 0; j < uno; ++j) {
      double* row = w + j * unt;
      const double* zr = s.z.data() + j * unt;
      for (std::size_t k = 0; k < unt; ++k) row[k] -= coef[k] * zr[k];
    }
  }
  for (std::size_t o = 0; o < uno; ++o) s.transform->inverse(w + o * unt);
  phi.resize(rhs.size());
  if (s.along_x) {
    std::copy(w, w + rhs.size(), phi.data());
  } else {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) phi[i + nx * j] = w[static_cast<std::size_t>(i) * unt + j];
    }
  }
  if (s.singular) phi.array() -= phi[0];
  if (!phi.allFinite()) {
    throw NumericalError(
        "ns2d: the FFT pressure solve produced NaN; the velocity field was probably already "
        "non-finite (time step too large?)");
  }
}

}  // namespace partita::ns2d

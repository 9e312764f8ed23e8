#include "partita/fem/material.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "partita/common/error.hpp"

namespace partita::fem {

namespace {

constexpr int kVi[6] = {0, 1, 2, 0, 1, 0};
constexpr int kVj[6] = {0, 1, 2, 1, 2, 2};

// (A (x) B)_IJ = A_ij B_kl.
Mat6 outer(const Mat3& A, const Mat3& B) {
  Mat6 D;
  for (int I = 0; I < 6; ++I)
    for (int J = 0; J < 6; ++J) D(I, J) = A(kVi[I], kVj[I]) * B(kVi[J], kVj[J]);
  return D;
}

// I_A, the symmetrized product (A_ik A_jl + A_il A_jk)/2; I_A(I) is the symmetric identity.
Mat6 sym_product(const Mat3& A) {
  Mat6 D;
  for (int I = 0; I < 6; ++I) {
    const int i = kVi[I], j = kVj[I];
    for (int J = 0; J < 6; ++J) {
      const int k = kVi[J], l = kVj[J];
      D(I, J) = 0.5 * (A(i, k) * A(j, l) + A(i, l) * A(j, k));
    }
  }
  return D;
}

class SaintVenantKirchhoff : public Material {
 public:
  SaintVenantKirchhoff(double lambda, double mu, Kinematics k) : lambda_(lambda), mu_(mu), k_(k) {}
  std::string name() const override {
    return k_ == Kinematics::small_strain ? "linear-elastic" : "saint-venant-kirchhoff";
  }
  Kinematics kinematics() const override { return k_; }
  void stress(const Mat3& E, Mat3& S, Mat6& D) const override {
    const Mat3 I = Mat3::Identity();
    S = lambda_ * E.trace() * I + 2.0 * mu_ * E;
    D = lambda_ * outer(I, I) + 2.0 * mu_ * sym_product(I);
  }
  double small_strain_lambda() const override { return lambda_; }
  double small_strain_mu() const override { return mu_; }

 private:
  double lambda_, mu_;  // Pa
  Kinematics k_;
};

// Hyperelastic laws of the form W = a1/2 (I1 - 3) + a2/2 (I2 - 3) + U(J):
//   S = a1 I + a2 (I1 I - C) + g C^-1,                g = J U'(J)
//   D = 2 a2 (I(x)I - I_I) + J g'(J) C^-1 (x) C^-1 - 2 g I_{C^-1}
// (Bonet & Wood sec. 6.4-6.6; Holzapfel, Nonlinear Solid Mechanics, sec. 6.2).
class InvariantLaw : public Material {
 public:
  void stress(const Mat3& E, Mat3& S, Mat6& D) const override {
    const Mat3 I = Mat3::Identity();
    const Mat3 C = I + 2.0 * E;
    const double detC = C.determinant();
    if (!(detC > 0.0)) {
      throw NumericalError(name() + ": det C = " + std::to_string(detC) +
                           " <= 0, the law is undefined (inverted material point)");
    }
    const double J = std::sqrt(detC);
    const Mat3 Ci = C.inverse();
    double g = 0.0, Jdg = 0.0;
    volumetric(J, g, Jdg);
    S = a1_ * I + a2_ * (C.trace() * I - C) + g * Ci;
    D = 2.0 * a2_ * (outer(I, I) - sym_product(I)) + Jdg * outer(Ci, Ci) -
        2.0 * g * sym_product(Ci);
  }

 protected:
  // g = J U'(J) and J g'(J).
  virtual void volumetric(double J, double& g, double& Jdg) const = 0;
  double a1_ = 0.0, a2_ = 0.0;  // Pa
};

class NeoHookean : public InvariantLaw {
 public:
  NeoHookean(double lambda, double mu) : lambda_(lambda), mu_(mu) { a1_ = mu; }
  std::string name() const override { return "neo-hookean"; }
  double small_strain_lambda() const override { return lambda_; }
  double small_strain_mu() const override { return mu_; }

 protected:
  // U = -mu ln J + lambda/2 (ln J)^2.
  void volumetric(double J, double& g, double& Jdg) const override {
    g = -mu_ + lambda_ * std::log(J);
    Jdg = lambda_;
  }

 private:
  double lambda_, mu_;
};

class MooneyRivlin : public InvariantLaw {
 public:
  MooneyRivlin(double c1, double c2, double lambda) : c1_(c1), c2_(c2), lambda_(lambda) {
    a1_ = 2.0 * c1;
    a2_ = 2.0 * c2;
  }
  std::string name() const override { return "mooney-rivlin"; }
  double small_strain_lambda() const override { return lambda_ + 4.0 * c2_; }
  double small_strain_mu() const override { return 2.0 * (c1_ + c2_); }

 protected:
  // U = -2 (c1 + 2 c2) ln J + lambda/2 (J - 1)^2.
  void volumetric(double J, double& g, double& Jdg) const override {
    g = -2.0 * (c1_ + 2.0 * c2_) + lambda_ * J * (J - 1.0);
    Jdg = lambda_ * J * (2.0 * J - 1.0);
  }

 private:
  double c1_, c2_, lambda_;  // Pa
};

}  // namespace

int voigt_i(int I) { return kVi[I]; }
int voigt_j(int I) { return kVj[I]; }

std::unique_ptr<Material> make_linear_elastic(double lambda, double mu) {
  return std::make_unique<SaintVenantKirchhoff>(lambda, mu, Kinematics::small_strain);
}
std::unique_ptr<Material> make_saint_venant_kirchhoff(double lambda, double mu) {
  return std::make_unique<SaintVenantKirchhoff>(lambda, mu, Kinematics::finite_strain);
}
std::unique_ptr<Material> make_neo_hookean(double lambda, double mu) {
  return std::make_unique<NeoHookean>(lambda, mu);
}
std::unique_ptr<Material> make_mooney_rivlin(double c1, double c2, double lambda) {
  return std::make_unique<MooneyRivlin>(c1, c2, lambda);
}

double lame_lambda(double E, double nu) { return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)); }
double lame_mu(double E, double nu) { return E / (2.0 * (1.0 + nu)); }

}  // namespace partita::fem

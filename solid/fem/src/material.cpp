#include "partita/fem/material.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <utility>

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
  std::string name() const override { return "neo-hookean-unsplit"; }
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
  std::string name() const override { return "mooney-rivlin-unsplit"; }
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

// Hyperelastic laws written as W(I1, I2, I3), I3 = det C = J^2, with the chain rule
//   S = 2 sum_i W_i A_i,   A_1 = I, A_2 = I1 I - C, A_3 = I3 C^-1   (A_i = dI_i/dC),
//   D = 4 [sum_ij W_ij A_i (x) A_j + W_2 (I (x) I - I_I) + W_3 I3 (C^-1 (x) C^-1 - I_{C^-1})]
// (Holzapfel, Nonlinear Solid Mechanics, eqs. 6.32 and 6.193), so a law only states the first
// and second partial derivatives of W in the invariants.
class InvariantEnergy : public Material {
 public:
  void stress(const Mat3& E, Mat3& S, Mat6& D) const override {
    const Mat3 I = Mat3::Identity();
    const Mat3 C = I + 2.0 * E;
    const double I3 = C.determinant();
    if (!(I3 > 0.0)) {
      throw NumericalError(name() + ": det C = " + std::to_string(I3) +
                           " <= 0, the law is undefined (inverted material point)");
    }
    const double I1 = C.trace(), I2 = 0.5 * (I1 * I1 - (C * C).trace());
    const Mat3 Ci = C.inverse();
    Eigen::Vector3d dW;
    Eigen::Matrix3d d2W;
    derivatives(I1, I2, I3, dW, d2W);
    const Mat3 A[3] = {I, I1 * I - C, I3 * Ci};
    S = 2.0 * (dW(0) * A[0] + dW(1) * A[1] + dW(2) * A[2]);
    D = 4.0 * (dW(1) * (outer(I, I) - sym_product(I)) +
               dW(2) * I3 * (outer(Ci, Ci) - sym_product(Ci)));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (d2W(i, j) != 0.0) D += 4.0 * d2W(i, j) * outer(A[i], A[j]);
  }

 protected:
  // dW(i) = dW/dI_{i+1}, d2W(i, j) = d2W/dI_{i+1} dI_{j+1} (Pa).
  virtual void derivatives(double I1, double I2, double I3, Eigen::Vector3d& dW,
                           Eigen::Matrix3d& d2W) const = 0;
};

// The isochoric split (Abaqus Theory Manual sec. 4.6.1; CalculiX *HYPERELASTIC, MOONEY-RIVLIN
// and NEO HOOKE):
//   W = C10 (I1bar - 3) + C01 (I2bar - 3) + (J - 1)^2 / D1,
//   I1bar = I3^(-1/3) I1, I2bar = I3^(-2/3) I2, J = I3^(1/2);
// neo-Hookean is C01 = 0. Linearized: mu = 2 (C10 + C01), bulk modulus K = 2 / D1.
//   W_1 = C10 I3^(-1/3),  W_2 = C01 I3^(-2/3),
//   W_3 = -C10 I1 I3^(-4/3) / 3 - 2 C01 I2 I3^(-5/3) / 3 + (J - 1) / (D1 J),
//   W_13 = -C10 I3^(-4/3) / 3,  W_23 = -2 C01 I3^(-5/3) / 3,
//   W_33 = 4 C10 I1 I3^(-7/3) / 9 + 10 C01 I2 I3^(-8/3) / 9 + 1 / (2 D1 J^3).
class SplitMooneyRivlin : public InvariantEnergy {
 public:
  SplitMooneyRivlin(std::string name, double c10, double c01, double d1)
      : name_(std::move(name)), c10_(c10), c01_(c01), d1_(d1) {}
  std::string name() const override { return name_; }
  double small_strain_mu() const override { return 2.0 * (c10_ + c01_); }
  double small_strain_lambda() const override { return 2.0 / d1_ - 2.0 / 3.0 * small_strain_mu(); }

 protected:
  void derivatives(double I1, double I2, double I3, Eigen::Vector3d& dW,
                   Eigen::Matrix3d& d2W) const override {
    const double J = std::sqrt(I3);
    const double p13 = std::cbrt(I3);  // I3^(1/3)
    const double m13 = 1.0 / p13, m23 = m13 * m13;
    const double m43 = m13 / I3, m53 = m23 / I3, m73 = m43 / I3, m83 = m53 / I3;
    dW << c10_ * m13, c01_ * m23,
        -c10_ * I1 * m43 / 3.0 - 2.0 * c01_ * I2 * m53 / 3.0 + (J - 1.0) / (d1_ * J);
    d2W.setZero();
    d2W(0, 2) = d2W(2, 0) = -c10_ * m43 / 3.0;
    d2W(1, 2) = d2W(2, 1) = -2.0 * c01_ * m53 / 3.0;
    d2W(2, 2) = 4.0 * c10_ * I1 * m73 / 9.0 + 10.0 * c01_ * I2 * m83 / 9.0 +
                1.0 / (2.0 * d1_ * J * J * J);
  }

 private:
  std::string name_;
  double c10_, c01_, d1_;  // Pa, Pa, 1/Pa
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
std::unique_ptr<Material> make_split_neo_hookean(double c10, double d1) {
  return std::make_unique<SplitMooneyRivlin>("neo-hookean-split", c10, 0.0, d1);
}
std::unique_ptr<Material> make_split_mooney_rivlin(double c10, double c01, double d1) {
  return std::make_unique<SplitMooneyRivlin>("mooney-rivlin-split", c10, c01, d1);
}

double lame_lambda(double E, double nu) { return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)); }
double lame_mu(double E, double nu) { return E / (2.0 * (1.0 + nu)); }

}  // namespace partita::fem

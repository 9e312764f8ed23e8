#pragma once
// Constitutive models in the reference configuration (total Lagrangian).
//
// A material maps the Green-Lagrange strain E = (F^T F - I)/2 (or, for small-strain linear
// elasticity, the infinitesimal strain eps = sym grad u) to the second Piola-Kirchhoff stress
// S (Pa) and the material tangent D = dS/dE (Pa) in Voigt form. Voigt order [11 22 33 12 23 13];
// strains in Voigt form carry engineering shears (2 E_12 ...), stresses do not, so
// dS_I = D_IJ dE_J and S:dE = S_I dE_I. Plane strain is the 3D law with E_33 = E_13 = E_23 = 0:
// the element picks rows/columns {11, 22, 12} (Bonet & Wood, Nonlinear Continuum Mechanics for
// FE Analysis, 2nd ed., ch. 6; Belytschko, Liu & Moran, Nonlinear FE for Continua and
// Structures, ch. 5).
//
// Hyperelastic laws are written in the invariants of C = I + 2E: I1 = tr C,
// I2 = (I1^2 - tr C^2)/2, J = sqrt(det C); S = 2 dW/dC, D = 4 d2W/dC dC.
#include <Eigen/Core>
#include <memory>
#include <string>

namespace partita::fem {

using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;

enum class Kinematics {
  small_strain,   // geometrically linear: eps = sym grad u, no geometric stiffness
  finite_strain,  // total Lagrangian: E = (F^T F - I)/2
};

class Material {
 public:
  virtual ~Material() = default;
  virtual std::string name() const = 0;
  virtual Kinematics kinematics() const { return Kinematics::finite_strain; }
  // S and D at strain E. Throws NumericalError when the law is undefined there (J <= 0).
  virtual void stress(const Mat3& E, Mat3& S, Mat6& D) const = 0;
  // Lame parameters of the law linearized at E = 0 (Pa), for time steps and diagnostics.
  virtual double small_strain_lambda() const = 0;
  virtual double small_strain_mu() const = 0;
};

// sigma = lambda tr(eps) I + 2 mu eps, small strain.
std::unique_ptr<Material> make_linear_elastic(double lambda, double mu);
// S = lambda tr(E) I + 2 mu E (Bonet & Wood eq. 6.11).
std::unique_ptr<Material> make_saint_venant_kirchhoff(double lambda, double mu);
// W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2 (Bonet & Wood eq. 6.27), no isochoric split
// (case model "neo-hookean-unsplit").
std::unique_ptr<Material> make_neo_hookean(double lambda, double mu);
// W = c1 (I1 - 3) + c2 (I2 - 3) - 2 (c1 + 2 c2) ln J + lambda/2 (J - 1)^2: compressible
// Mooney-Rivlin, stress-free at C = I. Linearized: mu = 2 (c1 + c2), lambda_0 = lambda + 4 c2.
// Case model "mooney-rivlin-unsplit".
std::unique_ptr<Material> make_mooney_rivlin(double c1, double c2, double lambda);
// The isochoric-split forms of Abaqus and CalculiX (*HYPERELASTIC, NEO HOOKE / MOONEY-RIVLIN),
// with I1bar = J^(-2/3) I1, I2bar = J^(-4/3) I2:
//   W = C10 (I1bar - 3) + C01 (I2bar - 3) + (J - 1)^2 / D1   (neo-Hookean: C01 = 0).
// C10, C01 in Pa, D1 in 1/Pa (> 0). Linearized: mu = 2 (C10 + C01), bulk modulus K = 2 / D1.
// Case models "neo-hookean-split", "mooney-rivlin-split".
std::unique_ptr<Material> make_split_neo_hookean(double c10, double d1);
std::unique_ptr<Material> make_split_mooney_rivlin(double c10, double c01, double d1);

// Lame parameters from the usual engineering pairs.
double lame_lambda(double youngs_modulus, double poisson_ratio);
double lame_mu(double youngs_modulus, double poisson_ratio);

// Voigt index helpers (0..5 -> tensor indices).
int voigt_i(int I);
int voigt_j(int I);

}  // namespace partita::fem

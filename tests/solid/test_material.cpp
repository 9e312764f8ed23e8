// Consistent material tangents against central finite differences of the stress:
// D_IJ = dS_I / dE_J, with E_J perturbed symmetrically (E_kl = E_lk = h/2 for a shear column,
// because Voigt strains carry engineering shears). Truncation error O(h^2) and round-off
// O(eps |S| / h) both sit near 1e-10 relative at h = 1e-6; the bound 1e-6 is the issue's.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "fem_test_util.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/material.hpp"

namespace partita::fem {
namespace {

Mat3 sym_basis(int J, double h) {
  Mat3 dE = Mat3::Zero();
  const int k = voigt_i(J), l = voigt_j(J);
  if (k == l) {
    dE(k, k) = h;
  } else {
    dE(k, l) = dE(l, k) = 0.5 * h;
  }
  return dE;
}

Eigen::Matrix<double, 6, 1> voigt(const Mat3& S) {
  Eigen::Matrix<double, 6, 1> v;
  for (int I = 0; I < 6; ++I) v(I) = S(voigt_i(I), voigt_j(I));
  return v;
}

double tangent_error(const Material& m, const Mat3& E) {
  Mat3 S, Sp, Sm;
  Mat6 D, Dd, Dfd;
  m.stress(E, S, D);
  const double h = 1e-6;
  for (int J = 0; J < 6; ++J) {
    m.stress(E + sym_basis(J, h), Sp, Dd);
    m.stress(E - sym_basis(J, h), Sm, Dd);
    Dfd.col(J) = (voigt(Sp) - voigt(Sm)) / (2 * h);
  }
  return (D - Dfd).norm() / D.norm();
}

// A finite strain: E from a deformation gradient with stretch, shear and volume change.
Mat3 test_strain() {
  Mat3 F;
  F << 1.15, 0.21, -0.05, 0.08, 0.92, 0.13, -0.04, 0.1, 1.07;
  return 0.5 * (F.transpose() * F - Mat3::Identity());
}

class MaterialTangent : public ::testing::TestWithParam<int> {};

std::unique_ptr<Material> by_index(int i) { return test::material_by_index(i, 1.4e6); }

TEST_P(MaterialTangent, MatchesFiniteDifferencesAtFiniteStrain) {
  const auto m = by_index(GetParam());
  EXPECT_LT(tangent_error(*m, test_strain()), 1e-6) << m->name();
  EXPECT_LT(tangent_error(*m, Mat3::Zero()), 1e-6) << m->name();
}

TEST_P(MaterialTangent, StressFreeAndLinearizedLameAtZeroStrain) {
  const auto m = by_index(GetParam());
  Mat3 S;
  Mat6 D;
  m->stress(Mat3::Zero(), S, D);
  EXPECT_LT(S.norm(), 1e-9 * m->small_strain_mu()) << m->name();
  // Isotropic small-strain tangent: D_11 = lambda + 2 mu, D_12 = lambda, D_44 = mu.
  const double l = m->small_strain_lambda(), mu = m->small_strain_mu();
  EXPECT_NEAR(D(0, 0), l + 2 * mu, 1e-9 * l);
  EXPECT_NEAR(D(0, 1), l, 1e-9 * l);
  EXPECT_NEAR(D(3, 3), mu, 1e-9 * l);
}

std::string material_label(const ::testing::TestParamInfo<int>& info) {
  static const char* const names[] = {"LinearElastic",      "SaintVenantKirchhoff",
                                      "NeoHookeanUnsplit",  "MooneyRivlinUnsplit",
                                      "NeoHookeanSplit",    "MooneyRivlinSplit"};
  return names[info.param];
}

INSTANTIATE_TEST_SUITE_P(AllMaterials, MaterialTangent, ::testing::Range(0, test::kNumMaterials),
                         material_label);

// The split laws against the Cauchy stress of the Abaqus Theory Manual (sec. 4.6.1), written
// independently of the invariant chain rule in material.cpp: with Bbar = J^(-2/3) F F^T,
//   sigma = (2 / J) dev[(C10 + C01 I1bar) Bbar - C01 Bbar^2] + (2 / D1) (J - 1) I,
// and sigma = F S F^T / J. Round-off only (1e-12 of |sigma|).
Mat3 split_cauchy(const Mat3& F, double c10, double c01, double d1) {
  const double J = F.determinant();
  const Mat3 Bb = std::pow(J, -2.0 / 3.0) * F * F.transpose();
  const Mat3 A = (c10 + c01 * Bb.trace()) * Bb - c01 * Bb * Bb;
  const Mat3 devA = A - A.trace() / 3.0 * Mat3::Identity();
  return 2.0 / J * devA + 2.0 / d1 * (J - 1.0) * Mat3::Identity();
}

TEST(SplitLaws, CauchyStressMatchesTheClosedForm) {
  const double c10 = 0.3e6, c01 = 0.2e6, d1 = 2.0 / 5e6;
  Mat3 F;
  F << 1.15, 0.21, -0.05, 0.08, 0.92, 0.13, -0.04, 0.1, 1.07;
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  for (const bool mr : {false, true}) {
    const auto m = mr ? make_split_mooney_rivlin(c10, c01, d1) : make_split_neo_hookean(c10, d1);
    Mat3 S;
    Mat6 D;
    m->stress(E, S, D);
    const Mat3 sigma = F * S * F.transpose() / F.determinant();
    const Mat3 ref = split_cauchy(F, c10, mr ? c01 : 0.0, d1);
    EXPECT_LT((sigma - ref).norm(), 1e-12 * ref.norm()) << m->name();
  }
  // Confined compression F = diag(l, 1, 1) (J = l), written out: Bbar = l^(-2/3) diag(l^2, 1, 1),
  // I1bar = l^(-2/3) (l^2 + 2), and for neo-Hookean
  //   sigma_11 = (4 C10 / 3) l^(-5/3) (l^2 - 1) + (2 / D1) (l - 1) = F_11 S_11 F_11 / J = l S_11.
  const double l = 0.8;
  const Mat3 Fc = Eigen::Vector3d(l, 1.0, 1.0).asDiagonal();
  const auto nh = make_split_neo_hookean(c10, d1);
  Mat3 S;
  Mat6 D;
  nh->stress(0.5 * (Fc.transpose() * Fc - Mat3::Identity()), S, D);
  const double sigma11 = 4.0 * c10 / 3.0 * std::pow(l, -5.0 / 3.0) * (l * l - 1.0) +
                         2.0 / d1 * (l - 1.0);
  EXPECT_NEAR(l * S(0, 0), sigma11, 1e-12 * std::abs(sigma11));
}

TEST(SplitLaws, SmallStrainModuli) {
  // mu = 2 (C10 + C01), K = 2 / D1 = lambda + 2 mu / 3.
  const auto m = make_split_mooney_rivlin(0.3e6, 0.2e6, 2.0 / 5e6);
  EXPECT_DOUBLE_EQ(m->small_strain_mu(), 1e6);
  EXPECT_NEAR(m->small_strain_lambda() + 2.0 / 3.0 * 1e6, 5e6, 1e-9 * 5e6);
}

TEST(NeoHookean, UndefinedForInvertedMaterialThrows) {
  const auto m = make_neo_hookean(1e6, 1e6);
  Mat3 S;
  Mat6 D;
  const Mat3 E = -0.5 * Mat3::Identity();  // C = 0
  EXPECT_THROW(m->stress(E, S, D), NumericalError);
}

}  // namespace
}  // namespace partita::fem

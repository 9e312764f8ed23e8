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
  static const char* const names[] = {"LinearElastic", "SaintVenantKirchhoff", "NeoHookean",
                                      "MooneyRivlin"};
  return names[info.param];
}

INSTANTIATE_TEST_SUITE_P(AllMaterials, MaterialTangent, ::testing::Range(0, 4), material_label);

TEST(NeoHookean, UndefinedForInvertedMaterialThrows) {
  const auto m = make_neo_hookean(1e6, 1e6);
  Mat3 S;
  Mat6 D;
  const Mat3 E = -0.5 * Mat3::Identity();  // C = 0
  EXPECT_THROW(m->stress(E, S, D), NumericalError);
}

}  // namespace
}  // namespace partita::fem

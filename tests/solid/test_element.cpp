// Element library: shape functions (Kronecker property, partition of unity, derivatives against
// finite differences, node order against gmsh), quadrature exactness, and the element tangent
// against central finite differences of the internal force for every element and material.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "fem_test_util.hpp"
#include "partita/fem/element.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/kernel.hpp"

namespace partita::fem {
namespace {

const ElementType kSolids[] = {ElementType::tri3,  ElementType::tri6,  ElementType::quad4,
                               ElementType::quad8, ElementType::quad9, ElementType::tet4,
                               ElementType::tet10, ElementType::hex8,  ElementType::hex20,
                               ElementType::hex27};
const ElementType kAll[] = {ElementType::line2, ElementType::line3, ElementType::tri3,
                            ElementType::tri6,  ElementType::quad4, ElementType::quad8,
                            ElementType::quad9, ElementType::tet4,  ElementType::tet10,
                            ElementType::hex8,  ElementType::hex20, ElementType::hex27};

bool tensor_product(ElementType t) {
  return reference_dim(t) == 1 || t == ElementType::quad4 || t == ElementType::quad8 ||
         t == ElementType::quad9 || t == ElementType::hex8 || t == ElementType::hex20 ||
         t == ElementType::hex27;
}

std::string label(ElementType t) { return element_name(t); }

TEST(ShapeFunctions, KroneckerAndPartitionOfUnity) {
  for (ElementType t : kAll) {
    const int n = nodes_per_element(t), d = reference_dim(t);
    std::vector<double> N(n), dN(n * d);
    const auto nodes = reference_nodes(t);
    for (int b = 0; b < n; ++b) {
      shape_functions(t, nodes[b], N.data(), dN.data());
      for (int a = 0; a < n; ++a) EXPECT_NEAR(N[a], a == b ? 1.0 : 0.0, 1e-14) << label(t);
    }
    const std::array<double, 3> xi{0.21, 0.17, 0.13};
    shape_functions(t, xi, N.data(), dN.data());
    double sum = 0.0;
    for (double v : N) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-14) << label(t);
    for (int k = 0; k < d; ++k) {
      double dsum = 0.0;
      for (int a = 0; a < n; ++a) dsum += dN[a * d + k];
      EXPECT_NEAR(dsum, 0.0, 1e-13) << label(t);
    }
  }
}

TEST(ShapeFunctions, DerivativesMatchFiniteDifferences) {
  for (ElementType t : kAll) {
    const int n = nodes_per_element(t), d = reference_dim(t);
    std::vector<double> N(n), dN(n * d), Np(n), Nm(n), scratch(n * d);
    const std::array<double, 3> xi{0.21, 0.17, 0.13};
    shape_functions(t, xi, N.data(), dN.data());
    const double h = 1e-6;
    for (int k = 0; k < d; ++k) {
      auto xp = xi, xm = xi;
      xp[k] += h;
      xm[k] -= h;
      shape_functions(t, xp, Np.data(), scratch.data());
      shape_functions(t, xm, Nm.data(), scratch.data());
      for (int a = 0; a < n; ++a)
        EXPECT_NEAR(dN[a * d + k], (Np[a] - Nm[a]) / (2 * h), 1e-8) << label(t);
    }
  }
}

TEST(ShapeFunctions, NodeOrderIsGmshs) {
  test::scratch_dir("gmsh_nodes");
  for (ElementType t : kAll) {
    const auto ours = reference_nodes(t);
    const auto theirs = gmsh_reference_nodes(t);
    ASSERT_EQ(ours.size(), theirs.size()) << label(t);
    for (std::size_t a = 0; a < ours.size(); ++a)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(ours[a][k], theirs[a][k], 1e-14) << label(t) << " node " << a;
  }
}

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

// Exact integrals of monomials over the reference elements.
double exact_monomial(ElementType t, int a, int b, int c) {
  switch (reference_dim(t)) {
    case 1:
      return a % 2 ? 0.0 : 2.0 / (a + 1);
    case 2:
      if (t == ElementType::quad4 || t == ElementType::quad8 || t == ElementType::quad9) {
        return (a % 2 || b % 2) ? 0.0 : 4.0 / ((a + 1) * (b + 1));
      }
      return factorial(a) * factorial(b) / factorial(a + b + 2);
    default:
      if (tensor_product(t))
        return (a % 2 || b % 2 || c % 2) ? 0.0 : 8.0 / ((a + 1) * (b + 1) * (c + 1));
      return factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3);
  }
}

TEST(Quadrature, ExactForItsDegree) {
  for (ElementType t : kAll) {
    const int d = reference_dim(t);
    const bool tensor = tensor_product(t);
    for (int degree = 1; degree <= 7; ++degree) {
      const auto& q = quadrature(t, degree);
      for (int a = 0; a <= degree; ++a)
        for (int b = 0; b <= (d > 1 ? degree : 0); ++b)
          for (int c = 0; c <= (d > 2 ? degree : 0); ++c) {
            if (!tensor && a + b + c > degree) continue;
            double sum = 0.0;
            for (const auto& p : q)
              sum += p.weight * std::pow(p.xi[0], a) * std::pow(p.xi[1], b) * std::pow(p.xi[2], c);
            EXPECT_NEAR(sum, exact_monomial(t, a, b, c), 1e-13)
                << label(t) << " degree " << degree << " monomial " << a << b << c;
          }
    }
  }
}

// A distorted element: the reference nodes, scaled to ~1 cm, sheared and perturbed.
Eigen::MatrixXd distorted_nodes(ElementType t) {
  const auto ref = reference_nodes(t);
  const int n = static_cast<int>(ref.size()), d = reference_dim(t);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.04, 0.04);
  Eigen::MatrixXd X(n, d);
  for (int a = 0; a < n; ++a) {
    Eigen::Vector3d x(ref[a][0], ref[a][1], ref[a][2]);
    Eigen::Matrix3d A;
    A << 1.0, 0.3, 0.1, -0.1, 0.8, 0.2, 0.05, 0.1, 1.2;
    x = 0.01 * (A * x);
    for (int k = 0; k < d; ++k) X(a, k) = x(k) + 0.01 * noise(rng);
  }
  return X;
}

std::unique_ptr<Material> material(int i) { return test::material_by_index(i, 5.6e6); }

TEST(ElementTangent, MatchesFiniteDifferencesOfInternalForce) {
  for (ElementType t : kSolids) {
    const Eigen::MatrixXd X = distorted_nodes(t);
    const int ndof = static_cast<int>(X.size());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> du(-1.0, 1.0);
    Eigen::VectorXd u(ndof);
    for (int i = 0; i < ndof; ++i) u(i) = 0.0012 * du(rng);  // ~10 % strain on 1 cm
    for (int m = 0; m < test::kNumMaterials; ++m) {
      const auto mat = material(m);
      Eigen::VectorXd f, fp, fm;
      Eigen::MatrixXd K, unused;
      internal_force(t, X, u, *mat, 1, f, K, Tangent::compute);
      Eigen::MatrixXd Kfd(ndof, ndof);
      const double h = 1e-8;  // m, relative to displacements ~1e-3
      for (int j = 0; j < ndof; ++j) {
        Eigen::VectorXd up = u, um = u;
        up(j) += h;
        um(j) -= h;
        internal_force(t, X, up, *mat, 1, fp, unused, Tangent::skip);
        internal_force(t, X, um, *mat, 1, fm, unused, Tangent::skip);
        Kfd.col(j) = (fp - fm) / (2 * h);
      }
      EXPECT_LT((K - Kfd).norm() / K.norm(), 1e-6) << label(t) << " " << mat->name();
      EXPECT_LT((K - K.transpose()).norm() / K.norm(), 1e-12) << label(t) << " " << mat->name();
    }
  }
}

TEST(ElementTangent, InvertedElementNamesTheElement) {
  const Eigen::MatrixXd X = distorted_nodes(ElementType::quad4);
  // u_x = -2 X_x mirrors the element (F = diag(-1, 1, 1), det F = -1).
  Eigen::VectorXd u = Eigen::VectorXd::Zero(8);
  for (int a = 0; a < 4; ++a) u(2 * a) = -2.0 * X(a, 0);
  const auto mat = material(1);
  Eigen::VectorXd f;
  Eigen::MatrixXd K;
  try {
    internal_force(ElementType::quad4, X, u, *mat, 4711, f, K, Tangent::skip);
    FAIL() << "expected InvertedElementError";
  } catch (const InvertedElementError& e) {
    EXPECT_EQ(e.element_id, 4711u);
    EXPECT_NE(std::string(e.what()).find("element 4711 inverted"), std::string::npos) << e.what();
  }
}

TEST(ElementMass, SumsToTheElementMass) {
  for (ElementType t : kSolids) {
    const Eigen::MatrixXd X = distorted_nodes(t);
    Eigen::MatrixXd M;
    consistent_mass(t, X, 1000.0, M);
    Eigen::VectorXd f;
    volume_load(t, X, Eigen::Vector3d(1.0, 0.0, 0.0), f);
    double volume = 0.0;
    for (Eigen::Index a = 0; a < f.size(); a += X.cols()) volume += f(a);
    // Rigid translation in x: sum of M over x rows and x columns = rho * volume.
    double mx = 0.0;
    for (Eigen::Index i = 0; i < M.rows(); i += X.cols())
      for (Eigen::Index j = 0; j < M.cols(); j += X.cols()) mx += M(i, j);
    EXPECT_NEAR(mx, 1000.0 * volume, 1e-12 * mx) << label(t);
    EXPECT_GT(volume, 0.0);
  }
}

}  // namespace
}  // namespace partita::fem

namespace partita::fem {
namespace {

// Kelvin-Voigt: the tangent with respect to u, with v = v0 + c (u - u0) as in a time
// integrator (c = gamma / (beta dt)), against central differences.
TEST(ElementTangent, ViscousTangentMatchesFiniteDifferences) {
  for (ElementType t : {ElementType::tri6, ElementType::quad9, ElementType::tet10}) {
    const Eigen::MatrixXd X = distorted_nodes(t);
    const int ndof = static_cast<int>(X.size());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> r(-1.0, 1.0);
    Eigen::VectorXd u(ndof), v0(ndof);
    for (int i = 0; i < ndof; ++i) u(i) = 0.001 * r(rng), v0(i) = 0.05 * r(rng);
    const double c = 800.0;  // 1/s
    for (int m = 0; m < test::kNumMaterials; ++m) {
      const auto mat = material(m);
      auto force = [&](const Eigen::VectorXd& uu, Eigen::VectorXd& f, Eigen::MatrixXd& K,
                       Tangent tan) {
        const Eigen::VectorXd v = v0 + c * (uu - u);
        const Viscosity visc{&v, 2e3, c};
        internal_force(t, X, uu, *mat, 1, f, K, tan, &visc);
      };
      Eigen::VectorXd f, fp, fm;
      Eigen::MatrixXd K, unused;
      force(u, f, K, Tangent::compute);
      Eigen::MatrixXd Kfd(ndof, ndof);
      const double h = 1e-8;
      for (int j = 0; j < ndof; ++j) {
        Eigen::VectorXd up = u, um = u;
        up(j) += h;
        um(j) -= h;
        force(up, fp, unused, Tangent::skip);
        force(um, fm, unused, Tangent::skip);
        Kfd.col(j) = (fp - fm) / (2 * h);
      }
      EXPECT_LT((K - Kfd).norm() / K.norm(), 1e-6) << element_name(t) << " " << mat->name();
    }
  }
}

}  // namespace
}  // namespace partita::fem

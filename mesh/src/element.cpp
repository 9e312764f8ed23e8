// Shape functions: Zienkiewicz, Taylor & Zhu, The Finite Element Method, 7th ed., ch. 6
// (Lagrange and serendipity families); node order of gmsh.
#include "partita/mesh/element.hpp"

#include <algorithm>

#include "partita/common/error.hpp"

namespace partita::mesh {

namespace {

// 1D quadratic Lagrange on nodes -1, 0, +1 (index 0, 1, 2), value and derivative.
double q1(int i, double x) {
  switch (i) {
    case 0:
      return 0.5 * x * (x - 1.0);
    case 1:
      return 1.0 - x * x;
    default:
      return 0.5 * x * (x + 1.0);
  }
}
double dq1(int i, double x) {
  switch (i) {
    case 0:
      return x - 0.5;
    case 1:
      return -2.0 * x;
    default:
      return x + 0.5;
  }
}

// Quad corner and mid-edge node positions (gmsh): 0(-1,-1) 1(1,-1) 2(1,1) 3(-1,1)
// 4(0,-1) 5(1,0) 6(0,1) 7(-1,0) 8(0,0).
constexpr double kQx[9] = {-1, 1, 1, -1, 0, 1, 0, -1, 0};
constexpr double kQy[9] = {-1, -1, 1, 1, -1, 0, 1, 0, 0};

// Tetrahedron edges of tet10 nodes 4..9 (gmsh): 01, 12, 20, 30, 23, 31.
constexpr int kTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 0}, {2, 3}, {3, 1}};
constexpr int kTriEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};

// Hexahedron nodes (gmsh): corners 0-7 of [-1,1]^3, mid-edge nodes 8-19 on the edges 01, 03,
// 04, 12, 15, 23, 26, 37, 45, 47, 56, 67, face nodes 20-25 on the faces 0321 (z = -1),
// 0154 (y = -1), 0473 (x = -1), 1265 (x = 1), 2376 (y = 1), 4567 (z = 1), volume node 26.
constexpr double kHx[27] = {-1, 1, 1, -1, -1, 1, 1, -1, 0, -1, -1, 1, 1, 0,
                            1,  -1, 0, -1, 1, 0, 0, 0, -1, 1, 0, 0, 0};
constexpr double kHy[27] = {-1, -1, 1, 1, -1, -1, 1, 1, -1, 0, -1, 0, -1, 1,
                            1,  1, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, 0};
constexpr double kHz[27] = {-1, -1, -1, -1, 1, 1, 1, 1, -1, -1, 0, -1, 0, -1,
                            0,  0, 1, 1, 1, 1, -1, 0, 0, 0, 0, 1, 0};

// 1D linear Lagrange on -1, +1 at node coordinate c = -1 or +1.
double l1(double c, double x) { return 0.5 * (1.0 + c * x); }

}  // namespace

int reference_dim(ElementType type) { return element_dim(type); }

int polynomial_order(ElementType type) {
  switch (type) {
    case ElementType::line3:
    case ElementType::tri6:
    case ElementType::quad8:
    case ElementType::quad9:
    case ElementType::tet10:
    case ElementType::hex20:
    case ElementType::hex27:
      return 2;
    case ElementType::point1:
      return 0;
    default:
      return 1;
  }
}

std::vector<std::array<double, 3>> reference_nodes(ElementType type) {
  switch (type) {
    case ElementType::point1:
      return {{0, 0, 0}};
    case ElementType::line2:
      return {{-1, 0, 0}, {1, 0, 0}};
    case ElementType::line3:
      return {{-1, 0, 0}, {1, 0, 0}, {0, 0, 0}};
    case ElementType::tri3:
      return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    case ElementType::tri6:
      return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0, 0}, {0.5, 0.5, 0}, {0, 0.5, 0}};
    case ElementType::quad4:
    case ElementType::quad8:
    case ElementType::quad9: {
      std::vector<std::array<double, 3>> out;
      for (int a = 0; a < nodes_per_element(type); ++a) out.push_back({kQx[a], kQy[a], 0});
      return out;
    }
    case ElementType::tet4:
      return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    case ElementType::tet10: {
      std::vector<std::array<double, 3>> out = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (const auto& e : kTetEdge) {
        out.push_back({0.5 * (out[e[0]][0] + out[e[1]][0]), 0.5 * (out[e[0]][1] + out[e[1]][1]),
                       0.5 * (out[e[0]][2] + out[e[1]][2])});
      }
      return out;
    }
    case ElementType::hex8:
    case ElementType::hex20:
    case ElementType::hex27: {
      std::vector<std::array<double, 3>> out;
      for (int a = 0; a < nodes_per_element(type); ++a) out.push_back({kHx[a], kHy[a], kHz[a]});
      return out;
    }
  }
  throw Error("internal: reference_nodes");
}

void shape_functions(ElementType type, const std::array<double, 3>& xi, double* N, double* dN) {
  const double r = xi[0], s = xi[1], t = xi[2];
  switch (type) {
    case ElementType::point1:
      N[0] = 1.0;
      return;
    case ElementType::line2:
      N[0] = 0.5 * (1 - r);
      N[1] = 0.5 * (1 + r);
      dN[0] = -0.5;
      dN[1] = 0.5;
      return;
    case ElementType::line3: {
      constexpr int map[3] = {0, 2, 1};  // node 0 at -1, node 1 at +1, node 2 at 0
      for (int a = 0; a < 3; ++a) {
        N[a] = q1(map[a], r);
        dN[a] = dq1(map[a], r);
      }
      return;
    }
    case ElementType::tri3:
      N[0] = 1 - r - s;
      N[1] = r;
      N[2] = s;
      dN[0] = -1;
      dN[1] = -1;
      dN[2] = 1;
      dN[3] = 0;
      dN[4] = 0;
      dN[5] = 1;
      return;
    case ElementType::tri6: {
      // Area coordinates L0 = 1-r-s, L1 = r, L2 = s; corners L(2L-1), edges 4 La Lb.
      const double L[3] = {1 - r - s, r, s};
      const double dL[3][2] = {{-1, -1}, {1, 0}, {0, 1}};
      for (int a = 0; a < 3; ++a) {
        N[a] = L[a] * (2 * L[a] - 1);
        for (int k = 0; k < 2; ++k) dN[2 * a + k] = (4 * L[a] - 1) * dL[a][k];
      }
      for (int e = 0; e < 3; ++e) {
        const int i = kTriEdge[e][0], j = kTriEdge[e][1];
        N[3 + e] = 4 * L[i] * L[j];
        for (int k = 0; k < 2; ++k) dN[2 * (3 + e) + k] = 4 * (dL[i][k] * L[j] + L[i] * dL[j][k]);
      }
      return;
    }
    case ElementType::quad4:
      for (int a = 0; a < 4; ++a) {
        N[a] = 0.25 * (1 + r * kQx[a]) * (1 + s * kQy[a]);
        dN[2 * a] = 0.25 * kQx[a] * (1 + s * kQy[a]);
        dN[2 * a + 1] = 0.25 * (1 + r * kQx[a]) * kQy[a];
      }
      return;
    case ElementType::quad9:
      for (int a = 0; a < 9; ++a) {
        const int i = static_cast<int>(kQx[a]) + 1, j = static_cast<int>(kQy[a]) + 1;
        N[a] = q1(i, r) * q1(j, s);
        dN[2 * a] = dq1(i, r) * q1(j, s);
        dN[2 * a + 1] = q1(i, r) * dq1(j, s);
      }
      return;
    case ElementType::quad8:
      // Serendipity: corners 1/4 (1+r ra)(1+s sa)(r ra + s sa - 1); mid-edge nodes
      // 1/2 (1-r^2)(1+s sa) or 1/2 (1+r ra)(1-s^2).
      for (int a = 0; a < 8; ++a) {
        const double ra = kQx[a], sa = kQy[a];
        if (a < 4) {
          N[a] = 0.25 * (1 + r * ra) * (1 + s * sa) * (r * ra + s * sa - 1);
          dN[2 * a] = 0.25 * ra * (1 + s * sa) * (2 * r * ra + s * sa);
          dN[2 * a + 1] = 0.25 * sa * (1 + r * ra) * (r * ra + 2 * s * sa);
        } else if (ra == 0.0) {
          N[a] = 0.5 * (1 - r * r) * (1 + s * sa);
          dN[2 * a] = -r * (1 + s * sa);
          dN[2 * a + 1] = 0.5 * (1 - r * r) * sa;
        } else {
          N[a] = 0.5 * (1 + r * ra) * (1 - s * s);
          dN[2 * a] = 0.5 * ra * (1 - s * s);
          dN[2 * a + 1] = -s * (1 + r * ra);
        }
      }
      return;
    case ElementType::tet4:
      N[0] = 1 - r - s - t;
      N[1] = r;
      N[2] = s;
      N[3] = t;
      for (int k = 0; k < 3; ++k) dN[k] = -1;
      for (int a = 1; a < 4; ++a)
        for (int k = 0; k < 3; ++k) dN[3 * a + k] = (a - 1 == k) ? 1 : 0;
      return;
    case ElementType::tet10: {
      const double L[4] = {1 - r - s - t, r, s, t};
      const double dL[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (int a = 0; a < 4; ++a) {
        N[a] = L[a] * (2 * L[a] - 1);
        for (int k = 0; k < 3; ++k) dN[3 * a + k] = (4 * L[a] - 1) * dL[a][k];
      }
      for (int e = 0; e < 6; ++e) {
        const int i = kTetEdge[e][0], j = kTetEdge[e][1];
        N[4 + e] = 4 * L[i] * L[j];
        for (int k = 0; k < 3; ++k) dN[3 * (4 + e) + k] = 4 * (dL[i][k] * L[j] + L[i] * dL[j][k]);
      }
      return;
    }
    case ElementType::hex8:
      for (int a = 0; a < 8; ++a) {
        const double x = l1(kHx[a], r), y = l1(kHy[a], s), z = l1(kHz[a], t);
        N[a] = x * y * z;
        dN[3 * a] = 0.5 * kHx[a] * y * z;
        dN[3 * a + 1] = 0.5 * kHy[a] * x * z;
        dN[3 * a + 2] = 0.5 * kHz[a] * x * y;
      }
      return;
    case ElementType::hex27:
      for (int a = 0; a < 27; ++a) {
        const int i = static_cast<int>(kHx[a]) + 1, j = static_cast<int>(kHy[a]) + 1,
                  k = static_cast<int>(kHz[a]) + 1;
        N[a] = q1(i, r) * q1(j, s) * q1(k, t);
        dN[3 * a] = dq1(i, r) * q1(j, s) * q1(k, t);
        dN[3 * a + 1] = q1(i, r) * dq1(j, s) * q1(k, t);
        dN[3 * a + 2] = q1(i, r) * q1(j, s) * dq1(k, t);
      }
      return;
    case ElementType::hex20:
      // Serendipity: corners 1/8 (1+r ra)(1+s sa)(1+t ta)(r ra + s sa + t ta - 2); a mid-edge
      // node with ra = 0: 1/4 (1-r^2)(1+s sa)(1+t ta), and likewise in s and t.
      for (int a = 0; a < 20; ++a) {
        const double ra = kHx[a], sa = kHy[a], ta = kHz[a];
        const double x = 1 + r * ra, y = 1 + s * sa, z = 1 + t * ta;
        if (a < 8) {
          const double q = r * ra + s * sa + t * ta - 2;
          N[a] = 0.125 * x * y * z * q;
          dN[3 * a] = 0.125 * ra * y * z * (q + x);
          dN[3 * a + 1] = 0.125 * sa * x * z * (q + y);
          dN[3 * a + 2] = 0.125 * ta * x * y * (q + z);
        } else if (ra == 0.0) {
          N[a] = 0.25 * (1 - r * r) * y * z;
          dN[3 * a] = -0.5 * r * y * z;
          dN[3 * a + 1] = 0.25 * (1 - r * r) * sa * z;
          dN[3 * a + 2] = 0.25 * (1 - r * r) * y * ta;
        } else if (sa == 0.0) {
          N[a] = 0.25 * x * (1 - s * s) * z;
          dN[3 * a] = 0.25 * ra * (1 - s * s) * z;
          dN[3 * a + 1] = -0.5 * s * x * z;
          dN[3 * a + 2] = 0.25 * x * (1 - s * s) * ta;
        } else {
          N[a] = 0.25 * x * y * (1 - t * t);
          dN[3 * a] = 0.25 * ra * y * (1 - t * t);
          dN[3 * a + 1] = 0.25 * x * sa * (1 - t * t);
          dN[3 * a + 2] = -0.5 * t * x * y;
        }
      }
      return;
  }
  throw Error("internal: shape_functions");
}

int quadrature_degree(ElementType type, Integrand what) {
  const int p = polynomial_order(type);
  const bool tensor = type == ElementType::quad4 || type == ElementType::quad8 ||
                      type == ElementType::quad9 || type == ElementType::line2 ||
                      type == ElementType::line3 || type == ElementType::hex8 ||
                      type == ElementType::hex20 || type == ElementType::hex27;
  if (what == Integrand::mass) return 2 * p;
  // Tensor-product elements: (p+1) Gauss points per direction, exact to degree 2p+1.
  if (tensor) return 2 * p + 1;
  return std::max(1, 2 * (p - 1));
}

}  // namespace partita::mesh

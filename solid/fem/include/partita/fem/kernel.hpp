#pragma once
// Element-level total Lagrangian kernels (Bonet & Wood ch. 8-9; Belytschko et al. sec. 4.9).
//
// With shape-function gradients dN_a/dX in the reference configuration,
//   F = I + sum_a u_a (x) dN_a/dX,   E = (F^T F - I)/2,
//   f_int,a = int_Omega0 B_a^T S dV,  B_a rows: dE_kl / du_a = sym(F^T (e_i (x) dN_a/dX)),
//   K_ab    = int B_a^T D B_b dV + int (dN_a/dX . S dN_b/dX) I dV   (material + geometric),
// all per unit depth (m) in plane strain. For Kinematics::small_strain F is replaced by I in B,
// E by eps = sym grad u, and the geometric term is dropped.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/fem/material.hpp"
#include "partita/fem/mesh.hpp"

namespace partita::fem {

// det F <= 0 at a quadrature point: the element turned inside out.
class InvertedElementError : public NumericalError {
 public:
  InvertedElementError(std::size_t element_id, double det_f);
  std::size_t element_id;  // gmsh element tag
  double det_f;
};

enum class Tangent { skip, compute };

// Kelvin-Voigt viscosity added to any material: S_v = 2 eta dE/dt, dE/dt = sym(F^T grad_X v)
// (small strain: sym grad v), eta in Pa s. The tangent needs dv/du of the time integrator
// (generalized-alpha: gamma / (beta dt)); dS_v = 2 eta (sym(dF^T Fdot) + dv/du sym(F^T dF)),
// which is not symmetric in du.
struct Viscosity {
  const Eigen::VectorXd* ve = nullptr;  // element velocities, node-major, m/s
  double eta = 0.0;                     // Pa s
  double dv_du = 0.0;                   // 1/s
};

// What the internal force of one element needs from its reference configuration, at its
// stiffness quadrature points: dN_a/dX and dV = |det dX/dxi| w. It depends on X only, so a
// Model computes it once (finalize) and not at every Newton iteration.
struct ReferenceGeometry {
  ElementType type = ElementType::quad4;
  int nodes = 0, dim = 0, points = 0;
  std::vector<double> dNdX;  // per point a nodes x dim row-major block (1/m)
  std::vector<double> dV;    // per point, m^2 in 2D (per unit depth), m^3 in 3D
};
// Xe: nodes x dim reference coordinates (m). Throws an Error naming the element when it is
// degenerate (det dX/dxi = 0).
ReferenceGeometry reference_geometry(ElementType type, const Eigen::MatrixXd& Xe,
                                     std::size_t element_id);

// Xe: nodes x dim reference coordinates (m); ue: displacements, node-major (u_0x, u_0y, ...).
// Computes the reference geometry and calls the overload below.
void internal_force(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::VectorXd& ue,
                    const Material& material, std::size_t element_id, Eigen::VectorXd& fe,
                    Eigen::MatrixXd& Ke, Tangent tangent, const Viscosity* viscosity = nullptr);
// The same from precomputed reference geometry, with fixed-size element matrices for each
// element type (no heap allocation once fe and Ke have their size). hex8 with a finite-strain
// material is the F-bar element (fbar_hex8.cpp); with linear elasticity it is the plain brick.
void internal_force(const ReferenceGeometry& geometry, const Eigen::VectorXd& ue,
                    const Material& material, std::size_t element_id, Eigen::VectorXd& fe,
                    Eigen::MatrixXd& Ke, Tangent tangent, const Viscosity* viscosity = nullptr);

// Consistent mass  M_ab = int rho0 N_a N_b dV I  (kg), density rho0 in kg/m^3.
void consistent_mass(ElementType type, const Eigen::MatrixXd& Xe, double density,
                     Eigen::MatrixXd& Me);

// Dead load per unit reference volume b (N/m^3): f_a = int N_a b dV.
void volume_load(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::Vector3d& b,
                 Eigen::VectorXd& fe);

// Dead traction on a boundary facet (line in 2D, triangle/quad in 3D), t in Pa (N/m^2) per
// reference area: f_a = int N_a t dA. Xe: facet nodes x spatial dim.
void facet_load(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::Vector3d& t,
                Eigen::VectorXd& fe);

// Follower pressure on a 2D boundary line (Bonet & Wood sec. 9.4): traction -p n on the
// current boundary, n the unit outward normal, so with tau = dx/dxi and n da = s R tau dxi,
// R = [[0, 1], [-1, 0]], s = +-1 (outward):
//   f_a = -p s int N_a R tau dxi,   df_a/dx_b = -p s int N_a R dN_b/dxi dxi  (not symmetric).
// x: current node coordinates (nodes x 2), m; p in Pa; fe in N/m; Ke = d fe / d x.
void follower_pressure_2d(ElementType type, const Eigen::MatrixXd& x, double pressure,
                          double outward_sign, Eigen::VectorXd& fe, Eigen::MatrixXd& Ke);

}  // namespace partita::fem

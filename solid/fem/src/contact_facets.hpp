#pragma once
// What the contact kinds share (private to partita_fem): a boundary group's facets with their
// quadrature points on the reference configuration, and adding entries into the model's
// pattern by (free row, free column).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "partita/fem/contact.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem::detail {

struct ContactFacet {
  std::size_t id = 0;  // gmsh element tag
  std::vector<std::size_t> nodes;
  std::vector<int> dofs;           // dim * node + c
  std::vector<int> free;           // free index per dof, -1 prescribed (bind)
  std::vector<double> N;           // per point, nodes values each
  std::vector<double> weight;      // per point: quadrature weight * reference dA (m or m^2)
  std::vector<Eigen::Vector3d> X;  // per point, reference position
};

// The facets of a boundary group (dim - 1), each with a Gauss rule of degree 2p + 2 (line3: 4
// points): one more pair of points than the mass rule, since the pressure's edge falls inside
// facets. Throws Error naming the group when it is not a boundary group.
std::vector<ContactFacet> contact_facets(const Model& model, const std::string& group,
                                         const std::string& what);
void bind_facets(const Model& model, std::vector<ContactFacet>& facets);
// Current position of point q of facet f.
Eigen::Vector3d current_point(const Model& model, const ContactFacet& f, std::size_t q,
                              const Eigen::VectorXd& u);

// K(row, col) += v over free indices; the entry must be in K's (compressed) pattern, else an
// Error says that the contact pair left its search region (`what`).
void add_entry(SparseMatrix& K, int row, int col, double v, const std::string& what);
// The local symmetric matrix Ke over `free` (free index per local DOF, -1 skipped) into K.
void scatter(SparseMatrix& K, const std::vector<int>& free, const Eigen::MatrixXd& Ke,
             const std::string& what);

}  // namespace partita::fem::detail

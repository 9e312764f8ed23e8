#pragma once
// The consistent interpolation operators the Mapping is made of (internal to partita_mapping).
// Each maps values at the points of `src` to the points of `dst`; Mapping uses it as is
// (consistent) or transposed with src and dst swapped (conservative). `src_name` / `dst_name`
// are "the mesh mapped from" / "the mesh mapped to" for the error messages.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <memory>
#include <string>

#include "mapping.hpp"

namespace partita::coupler::mapping::detail {

using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstValues = Eigen::Map<const RowBlock>;  // points x components
using Values = Eigen::Map<RowBlock>;
using SparseOperator = Eigen::SparseMatrix<double, Eigen::RowMajor>;  // dst x src

// Each dst point takes the value of its nearest src point (one 1 per row).
SparseOperator nearest_neighbor(const PointCloud& src, const PointCloud& dst);

// Each dst point takes the barycentric interpolation on the nearest cell of src (src.cells must
// be present; the caller checks). Beyond the ends of a polyline the closest point is the end
// point, so the value is clamped to it.
SparseOperator nearest_projection(const PointCloud& src, const PointCloud& dst);

// RBF interpolation from src to dst with the linear polynomial (rbf.cpp has the equations).
class RbfOperator {
 public:
  RbfOperator(const PointCloud& src, const PointCloud& dst, const Options& options,
              const std::string& src_name, const std::string& dst_name);
  ~RbfOperator();
  // out (dst points x c) = M in (src points x c)
  void forward(const ConstValues& in, Values& out) const;
  // out (src points x c) = M^T in (dst points x c)
  void transposed(const ConstValues& in, Values& out) const;
  double support_radius() const;  // m, Wendland only
  int polynomial_terms() const;
  bool sparse() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::coupler::mapping::detail

// Mapping: checks the point sets, builds the consistent operator in the right direction and
// applies it (as is for consistent, transposed for conservative; see mapping.hpp).
#include "mapping.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "operators.hpp"
#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

namespace partita::coupler::mapping {

namespace {

const std::vector<std::string> kMethods = {"nearest-neighbor", "nearest-projection",
                                           "rbf-wendland-c2", "rbf-thin-plate"};
const std::vector<std::string> kConstraints = {"consistent", "conservative"};
const std::string kFrom = "the mesh mapped from";
const std::string kTo = "the mesh mapped to";

std::string unknown(const std::string& what, const std::string& name,
                    const std::vector<std::string>& accepted) {
  std::string hint = nearest_name(name, accepted);
  return "unknown mapping " + what + " " + backticked(name) +
         ". Accepted values: " + join_quoted(accepted) + "." +
         (hint.empty() ? "" : " Did you mean " + backticked(hint) + "?");
}

std::string coords_text(const PointCloud& c, std::size_t i) {
  std::ostringstream s;
  s.precision(10);
  s << "(";
  for (int d = 0; d < c.dim; ++d)
    s << (d ? ", " : "")
      << c.coords[i * static_cast<std::size_t>(c.dim) + static_cast<std::size_t>(d)];
  s << ")";
  return s.str();
}

void check_cloud(const PointCloud& c, const std::string& name) {
  if (c.dim != 2 && c.dim != 3)
    throw ConfigError(name + " has dim = " + std::to_string(c.dim) + "; accepted: 2 or 3.");
  if (c.coords.size() % static_cast<std::size_t>(c.dim) != 0)
    throw ConfigError(name + " has " + std::to_string(c.coords.size()) +
                      " coordinates, not a multiple of dim = " + std::to_string(c.dim) +
                      " (point-major x0 y0" + (c.dim == 3 ? " z0" : "") + " x1 ...).");
  if (c.points() == 0)
    throw ConfigError(name + " has no points: an interface needs at least one point.");
  for (std::size_t k = 0; k < c.coords.size(); ++k)
    if (!std::isfinite(c.coords[k]))
      throw ConfigError(name + " has a non-finite coordinate at point " +
                        std::to_string(k / static_cast<std::size_t>(c.dim)) + ": " +
                        coords_text(c, k / static_cast<std::size_t>(c.dim)) + ".");
  if (c.cell_vertices == 0) {
    if (!c.cells.empty())
      throw ConfigError(name + " has " + std::to_string(c.cells.size()) +
                        " cell indices but cell_vertices = 0; set cell_vertices to " +
                        std::to_string(c.dim) + ".");
    return;
  }
  if (c.cell_vertices != c.dim)
    throw ConfigError(name + " has cell_vertices = " + std::to_string(c.cell_vertices) +
                      " in dim " + std::to_string(c.dim) + "; accepted: " +
                      (c.dim == 2 ? "2 (segments)" : "3 (triangles)") + " or 0 (no cells).");
  const auto nv = static_cast<std::size_t>(c.cell_vertices);
  if (c.cells.empty() || c.cells.size() % nv != 0)
    throw ConfigError(
        name + " has " + std::to_string(c.cells.size()) +
        " cell indices, not a positive multiple of cell_vertices = " + std::to_string(nv) + ".");
  // Extent, for the size below which a cell counts as degenerate.
  const auto dim = static_cast<std::size_t>(c.dim);  // == nv
  double extent = 0.0;
  for (std::size_t d = 0; d < dim; ++d) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < c.points(); ++i) {
      lo = std::min(lo, c.coords[i * dim + d]);
      hi = std::max(hi, c.coords[i * dim + d]);
    }
    extent = std::max(extent, hi - lo);
  }
  for (std::size_t k = 0; k < c.cells.size(); ++k)
    if (c.cells[k] >= c.points())
      throw ConfigError(name + ": cell " + std::to_string(k / nv) + " refers to point " +
                        std::to_string(c.cells[k]) + ", but the mesh has " +
                        std::to_string(c.points()) + " points (indices 0.." +
                        std::to_string(c.points() - 1) + ").");
  for (std::size_t e = 0; e < c.cells.size() / nv; ++e) {
    const double* a = &c.coords[dim * c.cells[e * nv]];
    const double* b = &c.coords[dim * c.cells[e * nv + 1]];
    double size = 0.0;  // length of a segment, sqrt(2 * area) of a triangle
    if (nv == 2) {
      size = std::hypot(b[0] - a[0], b[1] - a[1]);
    } else {
      const double* p = &c.coords[dim * c.cells[e * nv + 2]];
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double v[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
      size = std::sqrt(std::hypot(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                  u[0] * v[1] - u[1] * v[0]));
    }
    if (!(size > 1e-12 * extent))
      throw ConfigError(name + ": cell " + std::to_string(e) + " is degenerate (" +
                        (nv == 2 ? "zero length" : "zero area") +
                        ": its points coincide or lie on a line). Remove it from the cells.");
  }
}

}  // namespace

Method method_from(const std::string& name) {
  for (std::size_t k = 0; k < kMethods.size(); ++k)
    if (name == kMethods[k]) return static_cast<Method>(k);
  throw ConfigError(unknown("method", name, kMethods));
}

Constraint constraint_from(const std::string& name) {
  for (std::size_t k = 0; k < kConstraints.size(); ++k)
    if (name == kConstraints[k]) return static_cast<Constraint>(k);
  throw ConfigError(unknown("constraint", name, kConstraints));
}

std::string to_string(Method method) { return kMethods.at(static_cast<std::size_t>(method)); }
std::string to_string(Constraint c) { return kConstraints.at(static_cast<std::size_t>(c)); }
const std::vector<std::string>& method_names() { return kMethods; }
const std::vector<std::string>& constraint_names() { return kConstraints; }

struct Mapping::Impl {
  Options options;
  std::size_t from_points = 0, to_points = 0;
  double setup_seconds = 0.0;
  // nearest-neighbor / nearest-projection: to x from, already transposed when conservative.
  detail::SparseOperator sparse;
  // RBF: the consistent operator from the system mesh (from, or to when conservative).
  std::unique_ptr<detail::RbfOperator> rbf;
};

Mapping::Mapping(const PointCloud& from, const PointCloud& to, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  s.options = options;
  check_cloud(from, kFrom);
  check_cloud(to, kTo);
  if (from.dim != to.dim)
    throw ConfigError(kFrom + " has dim = " + std::to_string(from.dim) + " but " + kTo +
                      " has dim = " + std::to_string(to.dim) + ": both must be the same.");
  if (!(options.support_radius >= 0.0) || !std::isfinite(options.support_radius))
    throw ConfigError("mapping support_radius = " + std::to_string(options.support_radius) +
                      " m; it must be positive, or 0 for the automatic radius.");
  if (options.method == Method::rbf_thin_plate && !options.polynomial)
    throw ConfigError(
        "rbf-thin-plate needs polynomial = true: r^2 log r is only conditionally positive "
        "definite (of order 2), so its system without the linear polynomial can be singular.");
  if (options.method == Method::rbf_thin_plate && options.solver == RbfSolver::sparse)
    throw ConfigError(
        "rbf-thin-plate has global support (a full matrix): no sparse solver; "
        "use rbf-wendland-c2 for a sparse system.");
  s.from_points = from.points();
  s.to_points = to.points();
  const bool conservative = options.constraint == Constraint::conservative;
  // The consistent operator is built from src to dst; conservative swaps them (Mc: to -> from).
  const PointCloud& src = conservative ? to : from;
  const PointCloud& dst = conservative ? from : to;
  const std::string& src_name = conservative ? kTo : kFrom;
  const std::string& dst_name = conservative ? kFrom : kTo;
  switch (options.method) {
    case Method::nearest_neighbor:
      s.sparse = detail::nearest_neighbor(src, dst);
      break;
    case Method::nearest_projection:
      if (src.cell_vertices == 0)
        throw ConfigError("nearest-projection " + to_string(options.constraint) + " needs cells (" +
                          (src.dim == 2 ? "segments" : "triangles") + ") on " + src_name +
                          ", which has none: give its connectivity, or use nearest-neighbor or "
                          "an RBF method.");
      s.sparse = detail::nearest_projection(src, dst);
      break;
    case Method::rbf_wendland_c2:
    case Method::rbf_thin_plate:
      s.rbf = std::make_unique<detail::RbfOperator>(src, dst, options, src_name, dst_name);
      break;
  }
  if (conservative && !s.rbf) s.sparse = detail::SparseOperator(s.sparse.transpose());
  s.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Mapping::~Mapping() = default;
Mapping::Mapping(Mapping&&) noexcept = default;
Mapping& Mapping::operator=(Mapping&&) noexcept = default;

void Mapping::apply(std::span<const double> in, int components, std::vector<double>& out) const {
  const Impl& s = *impl_;
  if (components < 1)
    throw std::invalid_argument("Mapping::apply: components = " + std::to_string(components) +
                                "; it must be at least 1.");
  const auto c = static_cast<std::size_t>(components);
  if (in.size() != s.from_points * c)
    throw std::invalid_argument("Mapping::apply: got " + std::to_string(in.size()) +
                                " values, expected " + std::to_string(s.from_points) +
                                " points x " + std::to_string(c) +
                                " components = " + std::to_string(s.from_points * c) + ".");
  out.resize(s.to_points * c);
  const detail::ConstValues x(in.data(), static_cast<Eigen::Index>(s.from_points), components);
  detail::Values y(out.data(), static_cast<Eigen::Index>(s.to_points), components);
  if (!s.rbf)
    y.noalias() = s.sparse * x;
  else if (s.options.constraint == Constraint::consistent)
    s.rbf->forward(x, y);
  else
    s.rbf->transposed(x, y);
}

std::size_t Mapping::from_points() const { return impl_->from_points; }
std::size_t Mapping::to_points() const { return impl_->to_points; }
double Mapping::setup_seconds() const { return impl_->setup_seconds; }
const Options& Mapping::options() const { return impl_->options; }
double Mapping::support_radius() const {
  return impl_->rbf && impl_->options.method == Method::rbf_wendland_c2
             ? impl_->rbf->support_radius()
             : 0.0;
}
int Mapping::polynomial_terms() const { return impl_->rbf ? impl_->rbf->polynomial_terms() : 0; }
bool Mapping::sparse_solver() const { return impl_->rbf && impl_->rbf->sparse(); }

}  // namespace partita::coupler::mapping

#include "coupler/scheme/mapped_link.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

namespace partita::coupler {

namespace {

// %g with `digits` significant digits: 12 for coordinates, so two that differ by 1e-9 m show it.
std::string number(double v, int digits = 6) {
  std::ostringstream os;
  os << std::setprecision(digits) << v;
  return os.str();
}

// The largest coordinate difference of two point sets of one size, the coordinate it is at, and
// the tolerance same_points() allows (the scale taken from the first set, as there).
struct Difference {
  double largest = 0.0;
  std::size_t at = 0;  // index into coords
  double allowed = 0.0;
};
Difference difference(const InterfaceMesh& a, const InterfaceMesh& b) {
  Difference d;
  double scale = 0.0;
  for (std::size_t i = 0; i < a.coords.size(); ++i) {
    scale = std::max(scale, std::abs(a.coords[i]));
    const double diff = std::abs(a.coords[i] - b.coords[i]);
    if (diff > d.largest || std::isnan(diff)) {
      d.largest = diff;
      d.at = i;
    }
  }
  d.allowed = kSamePointsTolerance * std::max(1.0, scale);
  return d;
}

std::string point_text(const InterfaceMesh& m, std::size_t point) {
  std::string s = "(";
  for (int k = 0; k < m.dim; ++k)
    s += (k ? ", " : "") + number(m.coords[point * static_cast<std::size_t>(m.dim) +
                                           static_cast<std::size_t>(k)],
                                  12);
  return s + ")";
}

}  // namespace

bool InterfaceMesh::same_points(const InterfaceMesh& other) const {
  if (dim != other.dim || coords.size() != other.coords.size()) return false;
  const Difference d = difference(*this, other);
  return d.largest <= d.allowed;
}

std::string point_mismatch(const InterfaceMesh& a, const std::string& a_name,
                           const InterfaceMesh& b, const std::string& b_name) {
  if (a.same_points(b)) return "";
  if (a.dim != b.dim || a.points() != b.points())
    return backticked(a_name) + " declares " + std::to_string(a.points()) + " points in " +
           std::to_string(a.dim) + "D, " + backticked(b_name) + " " + std::to_string(b.points()) +
           " in " + std::to_string(b.dim) + "D";
  const Difference d = difference(a, b);
  const std::size_t point = d.at / static_cast<std::size_t>(a.dim);
  return backticked(a_name) + " and " + backticked(b_name) + " both declare " +
         std::to_string(a.points()) + " points in " + std::to_string(a.dim) + "D, but point " +
         std::to_string(point) + " differs by " + number(d.largest) + " m, " +
         point_text(a, point) + " against " + point_text(b, point) +
         " (the largest coordinate difference; points are the same within " + number(d.allowed) +
         " m: 1e-10 times the largest |coordinate|, or 1 m if that is less)";
}

namespace {

mapping::PointCloud cloud_of(const InterfaceMesh& m) {
  mapping::PointCloud c;
  c.dim = m.dim;
  c.coords = m.coords;
  c.cell_vertices = m.cell_vertices;
  c.cells = m.cells;
  return c;
}

std::string exchange_name(const ExchangeSpec& x) {
  return "[[coupling.exchange]] field = \"" + x.field + "\" (from `" + x.from + "` to `" + x.to +
         "`)";
}

}  // namespace

MappingPlan plan_mappings(const CaseSpec& spec, const std::map<std::string, InterfaceMesh>& meshes) {
  MappingPlan plan;
  for (const auto& x : spec.exchanges) {
    const InterfaceMesh& from = meshes.at(x.from);
    const InterfaceMesh& to = meshes.at(x.to);
    if (x.mapping.method.empty()) {
      const std::string mismatch = point_mismatch(from, x.from, to, x.to);
      if (mismatch.empty()) continue;
      throw ConfigError(
          spec.file.string() + ": " + exchange_name(x) + ": the interface points differ (" +
          mismatch + "), so the field must be mapped: add `mapping = ` one of " +
          join_quoted(mapping::method_names()) +
          " to this exchange, with `constraint = \"conservative\"` for forces (docs/mapping.md).");
    }
    if (from.dim != to.dim) {
      throw ConfigError(spec.file.string() + ": " + exchange_name(x) + ": `" + x.from +
                        "` declares its interface in " + std::to_string(from.dim) + "D and `" +
                        x.to + "` in " + std::to_string(to.dim) +
                        "D; a mapping joins point sets of one dimension.");
    }
    mapping::Options o;
    o.method = mapping::method_from(x.mapping.method);
    o.constraint = mapping::constraint_from(x.mapping.constraint);
    o.support_radius = x.mapping.support_radius;
    o.polynomial = x.mapping.polynomial;
    try {
      plan[x.to][x.field] = std::make_shared<const mapping::Mapping>(cloud_of(from), cloud_of(to), o);
    } catch (const ConfigError& e) {
      // The mapping speaks of "the mesh mapped from / to": say whose.
      throw ConfigError(spec.file.string() + ": " + exchange_name(x) + ", mapping \"" +
                        x.mapping.method + "\" (" + x.mapping.constraint + "), from the points of `" +
                        x.from + "` to those of `" + x.to + "`: " + e.what());
    }
  }
  return plan;
}

void MappedLink::post(const wire::Step& step) {
  if (maps_.empty()) return inner_.post(step);
  const auto t0 = std::chrono::steady_clock::now();
  mapped_.flags = step.flags;
  mapped_.window = step.window;
  mapped_.iteration = step.iteration;
  mapped_.time = step.time;
  mapped_.fields.resize(step.fields.size());
  for (std::size_t i = 0; i < step.fields.size(); ++i) {
    const wire::FieldData& f = step.fields[i];
    wire::FieldData& g = mapped_.fields[i];
    g.name = f.name;
    g.components = f.components;
    const auto it = maps_.find(f.name);
    if (it == maps_.end()) {
      g.values = f.values;
      continue;
    }
    it->second->apply(f.values, static_cast<int>(f.components), g.values);
    ++applications_;
  }
  apply_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  inner_.post(mapped_);
}

}  // namespace partita::coupler

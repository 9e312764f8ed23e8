#include "coupler/scheme/mapped_link.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

namespace partita::coupler {

bool InterfaceMesh::same_points(const InterfaceMesh& other) const {
  if (dim != other.dim || coords.size() != other.coords.size()) return false;
  double scale = 0.0, diff = 0.0;
  for (std::size_t i = 0; i < coords.size(); ++i) {
    scale = std::max(scale, std::abs(coords[i]));
    diff = std::max(diff, std::abs(coords[i] - other.coords[i]));
  }
  return diff <= 1e-10 * std::max(1.0, scale);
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
      if (from.same_points(to)) continue;
      throw ConfigError(
          spec.file.string() + ": " + exchange_name(x) + ": the interface points differ (`" +
          x.from + "` declares " + std::to_string(from.points()) + " points in " +
          std::to_string(from.dim) + "D, `" + x.to + "` " + std::to_string(to.points()) + " in " +
          std::to_string(to.dim) + "D), so the field must be mapped: add `mapping = ` one of " +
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

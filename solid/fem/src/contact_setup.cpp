// The `[[contact]]` tables of a solid's settings (docs/solid_fem.md, "Contact"): each becomes a
// Contact added to the model before it is finalized. Every value goes through partita::Config,
// so errors name the file, the table and the key.
#include "partita/fem/contact_setup.hpp"

#include <Eigen/Core>
#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/fem/contact.hpp"

namespace partita::fem {

namespace {

Eigen::Vector3d vector_key(const Config& c, const std::string& key, int dim) {
  const std::vector<double> v = c.numbers(key);
  if (static_cast<int>(v.size()) != dim)
    c.fail(key, "expected " + std::to_string(dim) + " components (the mesh is " +
                    std::to_string(dim) + "D), found " + std::to_string(v.size()));
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 0; k < dim; ++k) {
    if (!std::isfinite(v[static_cast<std::size_t>(k)])) c.fail(key, "components must be finite");
    out(k) = v[static_cast<std::size_t>(k)];
  }
  return out;
}

std::string boundary_group(const Config& c, const std::string& key, const Mesh& mesh) {
  const std::string name = c.string(key);
  if (!mesh.has_group(name)) {
    try {
      mesh.group(name);
    } catch (const Error& e) {
      c.fail(key, e.what());
    }
  }
  if (mesh.group(name).dim != mesh.dim - 1)
    c.fail(key, "a contact surface is a boundary (" +
                    std::string(mesh.dim == 2 ? "curve" : "surface") + ") group; `" + name +
                    "` has dimension " + std::to_string(mesh.group(name).dim) + "; the mesh has " +
                    mesh.group_list());
  return name;
}

// The largest small-strain Young's modulus of the regions, E = mu (3 lambda + 2 mu)/(lambda + mu).
double largest_modulus(const Model& model) {
  double E = 0.0;
  for (const auto& m : model.materials()) {
    const double l = m->small_strain_lambda(), mu = m->small_strain_mu();
    E = std::max(E, mu * (3.0 * l + 2.0 * mu) / (l + mu));
  }
  return E;
}

}  // namespace

void add_contact_tables(const Config& settings, Model& model, bool dynamic) {
  const Mesh& mesh = model.mesh();
  const int dim = model.dim();
  int index = 0;
  for (const Config& c : settings.tables("contact")) {
    ++index;
    const std::string kind =
        c.choice("kind", {"rigid-plane", "rigid-cylinder", "surface-to-surface"});
    std::vector<std::string> keys = {"kind",          "method",    "penalty",
                                     "penalty_scale", "tolerance", "max_updates"};
    if (kind == "rigid-plane") keys.insert(keys.end(), {"group", "point", "normal"});
    if (kind == "rigid-cylinder")
      keys.insert(keys.end(), {"group", "point", "axis", "radius", "side"});
    if (kind == "surface-to-surface")
      keys.insert(keys.end(), {"slave", "master", "search_distance"});
    c.check_keys(keys);

    ContactOptions opt;
    std::vector<std::string> groups;
    if (kind == "surface-to-surface") {
      if (dim != 2)
        c.fail("kind",
               "surface-to-surface contact is implemented for 2D meshes only (so far); "
               "in 3D use rigid-plane or rigid-cylinder");
      groups = {boundary_group(c, "slave", mesh), boundary_group(c, "master", mesh)};
    } else {
      groups = {boundary_group(c, "group", mesh)};
    }
    opt.name = "[[contact]] " + std::to_string(index) + " (" + kind + " on `" + groups[0] + "`)";
    double h = 0.0;  // mean facet size of the groups, m
    for (const auto& g : groups) h = std::max(h, mean_facet_size(mesh, g));

    if (c.has("penalty") && c.has("penalty_scale"))
      c.fail("penalty_scale", "give `penalty` (Pa/m) or `penalty_scale` (times E/h), not both");
    if (c.has("penalty")) {
      opt.penalty = c.number("penalty", {.min = 0.0, .min_exclusive = true});
    } else {
      const double scale =
          c.number("penalty_scale", kDefaultPenaltyScale, {.min = 0.0, .min_exclusive = true});
      opt.penalty = scale * largest_modulus(model) / h;
    }
    if (!std::isfinite(opt.penalty))
      c.fail(c.has("penalty") ? "penalty" : "penalty_scale",
             "gives a penalty beyond the double range");
    const bool augmented =
        c.choice("method", {"penalty", "augmented-lagrange"}, "penalty") == "augmented-lagrange";
    opt.method = augmented ? ContactMethod::augmented_lagrange : ContactMethod::penalty;
    if (augmented && dynamic)
      c.fail("method",
             "augmented-lagrange updates are made between static solves; a dynamic "
             "analysis takes method = \"penalty\"");
    for (const char* k : {"tolerance", "max_updates"})
      if (!augmented && c.has(k))
        c.fail(k, "is an augmented-Lagrange setting; it needs method = \"augmented-lagrange\"");
    opt.tolerance =
        c.number("tolerance", kDefaultGapTolerance * h, {.min = 0.0, .min_exclusive = true});
    opt.max_updates = static_cast<int>(c.integer("max_updates", 50, {.min = 1, .max = 1e6}));

    std::shared_ptr<Contact> contact;
    if (kind == "rigid-plane") {
      const Eigen::Vector3d n = vector_key(c, "normal", dim);
      if (!(n.norm() > 0.0))
        c.fail("normal", "the normal must not be zero (it points to the body)");
      contact = make_rigid_contact(model, groups[0],
                                   make_rigid_plane(vector_key(c, "point", dim), n), opt);
    } else if (kind == "rigid-cylinder") {
      Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
      if (dim == 2 && c.has("axis"))
        c.fail("axis",
               "in 2D the cylinder is a circle about `point` (the axis is z); remove `axis`");
      if (dim == 3) {
        axis = vector_key(c, "axis", 3);
        if (!(axis.norm() > 0.0)) c.fail("axis", "the axis must not be zero");
      }
      const double radius = c.number("radius", {.min = 0.0, .min_exclusive = true});
      const bool outside = c.choice("side", {"outside", "inside"}, "outside") == "outside";
      contact = make_rigid_contact(
          model, groups[0], make_rigid_cylinder(vector_key(c, "point", dim), axis, radius, outside),
          opt);
    } else {
      opt.search_distance = c.number("search_distance", kDefaultSearchFactor * h,
                                     {.min = 0.0, .min_exclusive = true});
      contact = make_surface_contact(model, groups[0], groups[1], opt);
    }
    model.add_contact(std::move(contact));
  }
}

}  // namespace partita::fem

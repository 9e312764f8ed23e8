#include "partita/fem/case_setup.hpp"

#include <Eigen/Core>
#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/fem/contact_setup.hpp"

namespace partita::fem {

namespace {

// "neo-hookean" and "mooney-rivlin" named the unsplit forms before the split ones existed; each
// now names two laws that differ by several per cent at moderate strain, so the bare names are
// refused with the two choices (docs/solid_fem.md, "Materials").
const std::vector<std::string> kMaterialModels = {
    "linear-elastic",      "saint-venant-kirchhoff", "neo-hookean-split", "neo-hookean-unsplit",
    "mooney-rivlin-split", "mooney-rivlin-unsplit"};

void refuse_ambiguous_model(const Config& m) {
  if (!m.has("model")) return;
  const std::string model = m.string("model");
  if (model == "neo-hookean")
    m.fail("model",
           "\"neo-hookean\" is ambiguous; choose \"neo-hookean-split\" (W = C10 (I1bar - 3) + "
           "(J - 1)^2 / D1, the form of Abaqus and CalculiX *HYPERELASTIC, NEO HOOKE; keys C10 or "
           "shear_modulus, and D1 or bulk_modulus) or \"neo-hookean-unsplit\" (W = mu/2 (I1 - 3) "
           "- mu ln J + lambda/2 (ln J)^2, what \"neo-hookean\" computed before; keys "
           "youngs_modulus or shear_modulus, and poisson_ratio)");
  if (model == "mooney-rivlin")
    m.fail("model",
           "\"mooney-rivlin\" is ambiguous; choose \"mooney-rivlin-split\" (W = C10 (I1bar - 3) + "
           "C01 (I2bar - 3) + (J - 1)^2 / D1, the form of Abaqus and CalculiX *HYPERELASTIC, "
           "MOONEY-RIVLIN; keys C10, C01, and D1 or bulk_modulus) or \"mooney-rivlin-unsplit\" "
           "(W = c1 (I1 - 3) + c2 (I2 - 3) - 2 (c1 + 2 c2) ln J + lambda/2 (J - 1)^2, what "
           "\"mooney-rivlin\" computed before; keys c1, c2, lambda)");
}

// The split laws' volumetric modulus: exactly one of D1 (1/Pa) and bulk_modulus K = 2 / D1 (Pa).
double read_d1(const Config& m) {
  if (m.has("D1") == m.has("bulk_modulus"))
    m.fail(m.has("D1") ? "bulk_modulus" : "D1",
           "give exactly one of `D1` (1/Pa) and `bulk_modulus` (Pa, K = 2 / D1); D1 = 0 "
           "(incompressible) is not supported");
  const Range positive{.min = 0.0, .min_exclusive = true};
  const double d1 = m.has("D1") ? m.number("D1", positive) : 2.0 / m.number("bulk_modulus", positive);
  if (!std::isfinite(d1) || !(d1 > 0.0))
    m.fail(m.has("D1") ? "D1" : "bulk_modulus", "gives D1 = " + std::to_string(d1) +
                                                     " 1/Pa, beyond the double range");
  return d1;
}

std::shared_ptr<const Material> read_split_material(const Config& m, const std::string& model) {
  const std::vector<std::string> common = {"group", "model", "density", "viscosity"};
  std::vector<std::string> keys = common;
  if (model == "neo-hookean-split") {
    keys.insert(keys.end(), {"C10", "shear_modulus", "D1", "bulk_modulus"});
    m.check_keys(keys);
    if (m.has("C10") == m.has("shear_modulus"))
      m.fail(m.has("C10") ? "shear_modulus" : "C10",
             "give exactly one of `C10` and `shear_modulus` (Pa, mu = 2 C10)");
    const Range positive{.min = 0.0, .min_exclusive = true};
    const double c10 =
        m.has("C10") ? m.number("C10", positive) : 0.5 * m.number("shear_modulus", positive);
    return make_split_neo_hookean(c10, read_d1(m));
  }
  keys.insert(keys.end(), {"C10", "C01", "D1", "bulk_modulus"});
  m.check_keys(keys);
  const double c10 = m.number("C10", {.min = 0.0}), c01 = m.number("C01", {.min = 0.0});
  if (!(c10 + c01 > 0.0))
    m.fail("C10", "C10 + C01 must be > 0 (the small-strain shear modulus is 2 (C10 + C01))");
  return make_split_mooney_rivlin(c10, c01, read_d1(m));
}

// A group named at `key` must exist in the mesh; otherwise the error lists the mesh's groups.
const std::string& checked_group(const Config& c, const std::string& key, const Mesh& mesh,
                                 std::string& name) {
  name = c.string(key);
  try {
    mesh.group(name);
  } catch (const Error& e) {
    c.fail(key, e.what());
  }
  return name;
}

std::array<double, 3> vector3(const Config& c, const std::string& key, int dim) {
  const std::vector<double> v = c.numbers(key);
  if (static_cast<int>(v.size()) != dim) {
    c.fail(key, "expected " + std::to_string(dim) + " components (the mesh is " +
                    std::to_string(dim) + "D), found " + std::to_string(v.size()));
  }
  std::array<double, 3> out{0, 0, 0};
  for (int k = 0; k < dim; ++k) out[k] = v[k];
  return out;
}

std::shared_ptr<const Material> read_material(const Config& m, const std::string& model) {
  const Range positive{.min = 0.0, .min_exclusive = true};
  if (model == "neo-hookean-split" || model == "mooney-rivlin-split")
    return read_split_material(m, model);
  if (model == "mooney-rivlin-unsplit") {
    m.check_keys({"group", "model", "density", "viscosity", "c1", "c2", "lambda"});
    const double c1 = m.number("c1", {.min = 0.0});
    const double c2 = m.number("c2", {.min = 0.0});
    if (c1 + c2 <= 0.0)
      m.fail("c1", "c1 + c2 must be > 0 (the small-strain shear modulus is 2 (c1 + c2))");
    for (const char* k : {"c1", "c2", "lambda"}) {
      if (!std::isfinite(4.0 * m.number(k)))  // 4 c2 enters the small-strain lambda
        m.fail(k, "is beyond the double range of the stress computation (Pa)");
    }
    return make_mooney_rivlin(c1, c2, m.number("lambda", {.min = 0.0}));
  }
  m.check_keys({"group", "model", "density", "viscosity", "youngs_modulus", "shear_modulus",
                "poisson_ratio"});
  const double nu = m.number(
      "poisson_ratio", {.min = -1.0, .max = 0.5, .min_exclusive = true, .max_exclusive = true});
  double E = 0.0;
  if (m.has("youngs_modulus") == m.has("shear_modulus")) {
    m.fail(m.has("youngs_modulus") ? "shear_modulus" : "youngs_modulus",
           "give exactly one of `youngs_modulus` and `shear_modulus` (Pa)");
  }
  if (m.has("youngs_modulus")) {
    E = m.number("youngs_modulus", positive);
  } else {
    E = 2.0 * (1.0 + nu) * m.number("shear_modulus", positive);
  }
  const double lambda = lame_lambda(E, nu), mu = lame_mu(E, nu);
  if (!std::isfinite(lambda) || !std::isfinite(mu)) {
    std::ostringstream os;
    os << "gives Lame parameters lambda = " << lambda << ", mu = " << mu
       << " Pa, beyond the double range: give the modulus in Pa (steel is about 2e11)";
    m.fail(m.has("youngs_modulus") ? "youngs_modulus" : "shear_modulus", os.str());
  }
  if (model == "linear-elastic") return make_linear_elastic(lambda, mu);
  if (model == "saint-venant-kirchhoff") return make_saint_venant_kirchhoff(lambda, mu);
  return make_neo_hookean(lambda, mu);
}

// [[point_load]] and [[volume_force]]: dead loads added to `force` (all DOFs).
void add_point_and_volume_forces(const Config& s, const Mesh& m, Eigen::VectorXd& force) {
  const int dim = m.dim;
  // A concentrated force at a mesh node (N; 2D: N/m), dead, ramped with the load factor.
  for (const auto& pl : s.tables("point_load")) {
    pl.check_keys({"position", "value"});
    const auto f = vector3(pl, "value", dim);
    std::size_t node = 0;
    try {
      node = locate_probe(m, "point_load", vector3(pl, "position", dim)).node;
    } catch (const Error& e) {
      std::string msg = e.what();
      const std::string who = "output point `point_load`";
      if (msg.rfind(who, 0) == 0) msg = "the point load" + msg.substr(who.size());
      pl.fail("position", msg);
    }
    for (int k = 0; k < dim; ++k)
      force(static_cast<Eigen::Index>(node) * dim + k) += f[static_cast<std::size_t>(k)];
  }
  // A dead force per unit reference volume (N/m^3) on the elements of one region group.
  for (const auto& vf : s.tables("volume_force")) {
    vf.check_keys({"group", "value"});
    std::string group;
    checked_group(vf, "group", m, group);
    if (m.group(group).dim != dim)
      vf.fail("group", "a volume force acts on a region (" +
                           std::string(dim == 2 ? "surface" : "volume") + ") group; the mesh has " +
                           m.group_list());
    const auto b = vector3(vf, "value", dim);
    Eigen::VectorXd fe;
    for (const auto& blk : m.group(group).blocks) {
      const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
      Eigen::MatrixXd Xe(static_cast<Eigen::Index>(npe), dim);
      for (std::size_t e = 0; e < blk.ids.size(); ++e) {
        for (std::size_t a = 0; a < npe; ++a)
          for (int k = 0; k < dim; ++k)
            Xe(static_cast<Eigen::Index>(a), k) =
                m.nodes[blk.connectivity[e * npe + a]][static_cast<std::size_t>(k)];
        volume_load(blk.type, Xe, Eigen::Vector3d(b[0], b[1], b[2]), fe);
        for (std::size_t a = 0; a < npe; ++a)
          for (int k = 0; k < dim; ++k)
            force(static_cast<Eigen::Index>(blk.connectivity[e * npe + a]) * dim + k) +=
                fe(static_cast<Eigen::Index>(a) * dim + k);
      }
    }
  }
}

}  // namespace

SolidCase setup_solid_case(const Config& s, const CaseOverrides& over) {
  std::vector<std::string> keys = {"analysis", "mesh",       "materials", "dirichlet",
                                   "traction", "pressure",   "body_force", "static",
                                   "dynamic",  "output",     "contact"};
  keys.insert(keys.end(), over.extra_keys.begin(), over.extra_keys.end());
  keys.insert(keys.end(), {"point_load", "volume_force"});
  s.check_keys(keys);
  SolidCase out;
  out.statics.max_cutbacks = kDefaultMaxCutbacks;
  out.analysis = s.choice("analysis", {"static", "dynamic"}, "static") == "static"
                     ? Analysis::static_equilibrium
                     : Analysis::dynamic;

  const Config mc = s.table("mesh");
  mc.check_keys({"file", "size", "order", "cells", "second_order", "max_elements"});
  out.mesh_source.max_elements = mc.number("max_elements", kDefaultMaxElements, {.min = 1.0});
  out.mesh_source.file = mc.file_path("file");
  out.mesh_source.size = over.size ? *over.size : mc.number("size", 0.0, {.min = 0.0});
  out.mesh_source.order =
      over.order ? *over.order : static_cast<int>(mc.integer("order", 1, {.min = 1, .max = 2}));
  out.mesh_source.cells = mc.choice("cells", {"simplex", "quad"}, "simplex") == "quad"
                              ? CellShape::quad
                              : CellShape::simplex;
  out.mesh_source.second_order =
      mc.choice("second_order", {"complete", "incomplete"}, "complete") == "incomplete"
          ? SecondOrder::incomplete
          : SecondOrder::complete;
  Mesh mesh;
  try {
    mesh = read_mesh(out.mesh_source);
  } catch (const MeshTooLarge& e) {
    std::ostringstream os;
    os << e.what() << " (`mesh.max_elements`, default " << kDefaultMaxElements
       << "): give a larger size, or raise `mesh.max_elements` if the machine has the memory";
    mc.fail("size", os.str());
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    mc.fail("file", e.what());
  }
  const int dim = mesh.dim;
  out.model = std::make_unique<Model>(std::move(mesh));
  Model& model = *out.model;
  const Mesh& m = model.mesh();

  const auto materials = s.tables("materials");
  if (materials.empty()) s.fail("materials", "at least one [[materials]] entry is required");
  std::string massless;  // a material group of density 0 (a free body needs mass everywhere)
  for (const auto& mat : materials) {
    std::string group;
    checked_group(mat, "group", m, group);
    if (m.group(group).dim != dim) {
      mat.fail("group", "a material region must be a " +
                            std::string(dim == 2 ? "surface" : "volume") + " group; the mesh has " +
                            m.group_list());
    }
    refuse_ambiguous_model(mat);
    const std::string kind = mat.choice("model", kMaterialModels);
    const double rho = mat.number("density", 0.0, {.min = 0.0});
    if (rho == 0.0 && massless.empty()) massless = group;
    const double eta = mat.number("viscosity", 0.0, {.min = 0.0});  // Pa s, Kelvin-Voigt
    model.add_region(group, read_material(mat, kind), rho, eta);
  }

  for (const auto& bc : s.tables("dirichlet")) {
    bc.check_keys({"group", "components", "value"});
    std::string group;
    checked_group(bc, "group", m, group);
    std::array<bool, 3> comp{false, false, false};
    const std::vector<std::string> names =
        dim == 2 ? std::vector<std::string>{"x", "y"} : std::vector<std::string>{"x", "y", "z"};
    for (const auto& c : bc.strings("components", names)) {
      bool ok = false;
      for (int k = 0; k < dim; ++k) {
        if (c == names[static_cast<std::size_t>(k)]) comp[k] = ok = true;
      }
      if (!ok)
        bc.fail("components",
                "unknown component `" + c + "`; accepted: x, y" + (dim == 3 ? ", z" : ""));
    }
    const std::array<double, 3> value =
        bc.has("value") ? vector3(bc, "value", dim) : std::array<double, 3>{0, 0, 0};
    model.constrain(group, comp, value);
    out.dirichlet.push_back({group, comp});
  }
  for (const auto& pr : s.tables("pressure")) {
    pr.check_keys({"group", "value"});
    std::string group;
    checked_group(pr, "group", m, group);
    if (m.group(group).dim != dim - 1) pr.fail("group", "a pressure acts on a boundary group");
    if (dim != 2) pr.fail("group", "follower pressure is implemented for 2D meshes only (so far)");
    try {
      model.add_follower_pressure(group, pr.number("value"));
    } catch (const ConfigError&) {
      throw;
    } catch (const Error& e) {
      pr.fail("group", e.what());
    }
  }
  add_contact_tables(s, model, out.analysis == Analysis::dynamic);
  // A static equilibrium needs every rigid-body mode held; in dynamics the mass restrains them
  // (the Newton matrix c M + K is regular), so a free body (no [[dirichlet]]) is accepted.
  const bool dynamic = out.analysis == Analysis::dynamic;
  try {
    model.finalize(dynamic ? Model::RigidModes::allowed : over.rigid_modes);
  } catch (const NumericalError& e) {
    s.fail("dirichlet", e.what());
  }
  if (dynamic && model.rigid_modes_free() && !massless.empty() &&
      over.rigid_modes == Model::RigidModes::must_be_restrained)
    s.fail("dirichlet", "the Dirichlet conditions leave a rigid-body mode free and the material "
                        "of group `" + massless + "` has density 0: a free body needs mass to "
                        "restrain it in dynamics; give [[materials]] density > 0 or hold the "
                        "body with a [[dirichlet]] table");

  out.loads.force = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  for (const auto& tr : s.tables("traction")) {
    tr.check_keys({"group", "value"});
    std::string group;
    checked_group(tr, "group", m, group);
    if (m.group(group).dim != dim - 1) tr.fail("group", "a traction acts on a boundary group");
    const auto t = vector3(tr, "value", dim);
    out.loads.force += model.traction_load(group, Eigen::Vector3d(t[0], t[1], t[2]));
  }
  add_point_and_volume_forces(s, m, out.loads.force);
  if (auto bf = s.optional_table("body_force")) {
    bf->check_keys({"gravity"});
    const auto g = vector3(*bf, "gravity", dim);
    out.loads.force += model.gravity_load(Eigen::Vector3d(g[0], g[1], g[2]));
  }

  if (auto st = s.optional_table("static")) {
    st->check_keys({"load_steps", "max_iterations", "tolerance", "line_search", "linear_solver",
                    "max_cutbacks"});
    // int counters: bounded far below INT_MAX (9223372036854775807 became -1 load steps).
    out.statics.load_steps = static_cast<int>(st->integer("load_steps", 1, {.min = 1, .max = 1e6}));
    out.statics.max_iterations =
        static_cast<int>(st->integer("max_iterations", 30, {.min = 1, .max = 1e6}));
    out.statics.tolerance = st->number("tolerance", 1e-10, {.min = 0.0, .min_exclusive = true});
    out.statics.max_cutbacks = static_cast<int>(
        st->integer("max_cutbacks", kDefaultMaxCutbacks, {.min = 0, .max = 60}));
    out.statics.line_search =
        st->choice("line_search", {"none", "backtracking"}, "backtracking") == "none"
            ? LineSearch::none
            : LineSearch::backtracking;
    const std::string ls =
        st->choice("linear_solver", {"automatic", "cholmod", "umfpack"}, "automatic");
    out.statics.linear_solver = ls == "cholmod"   ? LinearSolverKind::cholmod
                                : ls == "umfpack" ? LinearSolverKind::umfpack
                                                  : LinearSolverKind::automatic;
  }

  if (out.analysis == Analysis::dynamic) {
    const Config dy = s.table("dynamic");
    dy.check_keys({"integrator", "time_step", "end_time", "rho_inf", "max_iterations", "tolerance",
                   "linear_solver", "newton_matrix", "output_every", "rtol", "atol", "max_order",
                   "initial_step", "max_step", "max_steps"});
    out.integrator =
        dy.choice("integrator", {"generalized-alpha", "ida"}, "generalized-alpha") == "ida"
            ? DynamicIntegrator::ida
            : DynamicIntegrator::generalized_alpha;
    const std::vector<std::string> ida_keys = {"rtol",         "atol",     "max_order",
                                               "initial_step", "max_step", "max_steps"};
    const std::vector<std::string> ga_keys = {"rho_inf", "max_iterations", "tolerance",
                                              "linear_solver", "newton_matrix"};
    const bool ida = out.integrator == DynamicIntegrator::ida;
    for (const auto& key : ida ? ga_keys : ida_keys) {
      if (dy.has(key))
        dy.fail(key, ida ? "is a generalized-alpha setting; IDA chooses its own steps (rtol, "
                           "atol, max_order, initial_step, max_step, max_steps)"
                         : "is an IDA setting; it needs integrator = \"ida\"");
    }
    const Range positive{.min = 0.0, .min_exclusive = true};
    out.ida.rtol = dy.number("rtol", out.ida.rtol, positive);
    out.ida.atol = dy.number("atol", out.ida.atol, positive);
    out.ida.max_order =
        static_cast<int>(dy.integer("max_order", out.ida.max_order, {.min = 1, .max = 5}));
    out.ida.initial_step = dy.number("initial_step", 0.0, {.min = 0.0});
    out.ida.max_step = dy.number("max_step", 0.0, {.min = 0.0});
    out.ida.max_steps = static_cast<long>(dy.integer("max_steps", out.ida.max_steps, {.min = 1}));
    out.dynamics.time_step = over.time_step
                                 ? *over.time_step
                                 : dy.number("time_step", {.min = 0.0, .min_exclusive = true});
    out.end_time =
        over.end_time ? *over.end_time : dy.number("end_time", {.min = 0.0, .min_exclusive = true});
    out.dynamics.rho_inf = dy.number("rho_inf", 1.0, {.min = 0.0, .max = 1.0});
    out.dynamics.max_iterations =
        static_cast<int>(dy.integer("max_iterations", 20, {.min = 1, .max = 1e6}));
    out.dynamics.tolerance = dy.number("tolerance", 1e-10, {.min = 0.0, .min_exclusive = true});
    const std::string ls =
        dy.choice("linear_solver", {"automatic", "cholmod", "umfpack"}, "automatic");
    out.dynamics.linear_solver = ls == "cholmod"   ? LinearSolverKind::cholmod
                                 : ls == "umfpack" ? LinearSolverKind::umfpack
                                                   : LinearSolverKind::automatic;
    // "kept-while-contracting" / "kept-across-steps": modified Newton (dynamic_solver.hpp).
    const std::string nm = dy.choice(
        "newton_matrix", {"every-iteration", "kept-while-contracting", "kept-across-steps"},
        "every-iteration");
    out.dynamics.newton_matrix = nm == "kept-while-contracting" ? NewtonMatrix::kept_while_contracting
                                 : nm == "kept-across-steps"    ? NewtonMatrix::kept_across_steps
                                                                : NewtonMatrix::every_iteration;
    out.output_every = static_cast<int>(dy.integer("output_every", 1, {.min = 1, .max = 1e9}));
  }

  if (auto o = s.optional_table("output")) {
    o->check_keys({"points", "points_csv", "fields", "fields_every", "reactions", "reactions_csv",
                   "reactions_point"});
    // Reaction force and moment per Dirichlet group (reactions.hpp), on unless switched off.
    const bool reactions = o->boolean("reactions", true);
    for (const char* key : {"reactions_csv", "reactions_point"})
      if (!reactions && o->has(key))
        o->fail(key, "is not used with reactions = false; remove it or the switch");
    out.reactions_csv = reactions ? o->file_name("reactions_csv", out.reactions_csv) : "";
    if (o->has("reactions_point")) out.reactions_point = vector3(*o, "reactions_point", dim);
    // File names in the run folder (<participant>.<points_csv>, <participant>.<fields>.h5).
    out.points_csv = o->file_name("points_csv", out.points_csv);
    out.fields = o->file_name("fields", "");
    out.fields_every = static_cast<int>(o->integer("fields_every", 10, {.min = 1, .max = 1e9}));
    for (const auto& p : o->tables("points")) {
      p.check_keys({"name", "position"});
      const std::string name = p.string("name");
      try {
        out.probes.push_back(locate_point(m, name, vector3(p, "position", dim)));
      } catch (const ConfigError&) {
        throw;
      } catch (const Error& e) {
        p.fail("position", e.what());
      }
    }
  }
  return out;
}

}  // namespace partita::fem

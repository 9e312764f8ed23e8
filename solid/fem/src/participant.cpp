// The solid's two participant modes without the transport (partita/fem/participant.hpp):
// settings, the Dirichlet-Neumann window solve and the IFEM force evaluation. The coupled loop
// is in participant_run.cpp.
#include "partita/fem/participant.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <unordered_map>

#include "partita/common/error.hpp"

namespace partita::fem {

namespace {

const char* mode_name(CouplingMode m) {
  switch (m) {
    case CouplingMode::dirichlet_neumann:
      return "dirichlet-neumann";
    case CouplingMode::ifem:
      return "ifem";
    case CouplingMode::ifem_semi_implicit:
      return "ifem-semi-implicit";
  }
  return "?";
}

std::vector<double> at_nodes(const Eigen::VectorXd& full, const std::vector<std::size_t>& nodes,
                             int d) {
  std::vector<double> out;
  out.reserve(nodes.size() * static_cast<std::size_t>(d));
  for (std::size_t n : nodes)
    for (int c = 0; c < d; ++c) out.push_back(full(static_cast<Eigen::Index>(n) * d + c));
  return out;
}

void require_size(std::span<const double> values, std::size_t points, const char* field,
                  const char* unit) {
  if (values.size() != 2 * points)
    throw Error("field `" + std::string(field) + "`: got " + std::to_string(values.size()) +
                " values, the solid needs 2 per interface point (" + std::to_string(points) +
                " points, " + unit +
                ", point-major x0 y0 x1 y1 ...): declare it with "
                "components = 2 in its [[coupling.exchange]]");
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw Error("field `" + std::string(field) + "`: value " + std::to_string(i) + " (point " +
                  std::to_string(i / 2) + ") is not finite (" + std::to_string(values[i]) +
                  "); the partner's solution broke down");
}

}  // namespace

ParticipantSettings read_participant_settings(const Config& settings) {
  ParticipantSettings ps;
  const auto t = settings.optional_table("participant");
  if (!t) return ps;
  t->check_keys(
      {"mode", "interface", "substeps", "geometry_fields", "fluid_density", "reads", "load"});
  const std::string mode =
      t->choice("mode", {"dirichlet-neumann", "ifem", "ifem-semi-implicit"}, "dirichlet-neumann");
  ps.mode = mode == "ifem"                 ? CouplingMode::ifem
            : mode == "ifem-semi-implicit" ? CouplingMode::ifem_semi_implicit
                                           : CouplingMode::dirichlet_neumann;
  const bool dn = ps.mode == CouplingMode::dirichlet_neumann;
  auto only = [&](const char* key, bool allowed, const char* why) {
    if (t->has(key) && !allowed)
      t->fail(key, std::string("is not used with mode = \"") + mode_name(ps.mode) + "\" (" + why +
                       "); remove it");
  };
  only("interface", dn, "an immersed solid couples at all of its nodes");
  only("substeps", dn, "an immersed solid integrates the fluid's velocity once per window");
  only("reads", dn, "an immersed solid reads the fluid's `velocity`");
  only("load", dn, "an immersed solid reads the fluid's `velocity`, no traction");
  only("fluid_density", ps.mode == CouplingMode::ifem,
       "only the original IFEM subtracts the fluid's inertia; the semi-implicit variant leaves "
       "inertia and gravity to the fluid's mixture density, Dirichlet-Neumann has no fluid inside");
  ps.interface_group = t->string("interface", ps.interface_group);
  ps.substeps = static_cast<int>(t->integer("substeps", 1, {.min = 1, .max = 100000}));
  ps.geometry_fields = t->boolean("geometry_fields", false);
  // Required for IFEM: a forgotten rho_f = 0 would silently give the solid's whole inertia.
  if (ps.mode == CouplingMode::ifem && !t->has("fluid_density"))
    t->fail("mode",
            "mode = \"ifem\" needs participant.fluid_density (kg/m^3): the interaction "
            "force holds the inertia and weight in excess of the fluid's, "
            "(rho_s - rho_f); give the fluid's density");
  ps.fluid_density = t->number("fluid_density", 0.0, {.min = 0.0});
  ps.reads = t->choice("reads", {"traction", "force"}, "traction") == "force"
                 ? InterfaceReads::force
                 : InterfaceReads::traction;
  if (ps.reads == InterfaceReads::force && t->has("load"))
    t->fail("load",
            "is not used with reads = \"force\": nodal forces are added to the load vector as "
            "they are (the fluid integrated them on its current geometry, so they follow the "
            "deformation by construction); remove it");
  ps.load = t->choice("load", {"follower", "dead"}, "follower") == "dead" ? InterfaceLoad::dead
                                                                          : InterfaceLoad::follower;
  return ps;
}

std::vector<std::string> ifem_material_warnings(const Config& settings) {
  std::vector<std::string> out;
  for (const Config& m : settings.tables("materials")) {
    double nu = 0.5;
    if (m.has("poisson_ratio")) {
      nu = m.number("poisson_ratio");
    } else if (m.has("lambda") && m.has("c1") && m.has("c2")) {  // Mooney-Rivlin
      const double mu = 2.0 * (m.number("c1") + m.number("c2")), la = m.number("lambda");
      if (la + mu > 0.0) nu = la / (2.0 * (la + mu));
    } else if (m.has("D1") || m.has("bulk_modulus")) {  // the split laws: mu, K = 2 / D1
      const double mu = m.has("shear_modulus")
                            ? m.number("shear_modulus")
                            : 2.0 * (m.number("C10", 0.0) + m.number("C01", 0.0));
      const double K = m.has("bulk_modulus") ? m.number("bulk_modulus") : 2.0 / m.number("D1");
      if (3.0 * K + mu > 0.0) nu = (3.0 * K - 2.0 * mu) / (2.0 * (3.0 * K + mu));
    }
    if (nu >= kIfemMinPoissonRatio) continue;
    std::ostringstream os;
    os << "warning: IFEM material of group `" << (m.has("group") ? m.string("group") : "?")
       << "` has Poisson ratio " << nu << " (< " << kIfemMinPoissonRatio
       << "): the interaction force holds no fluid stress inside the solid (pressure included), "
          "which IFEM justifies for a nearly incompressible solid in an incompressible fluid; a "
          "compressible solid's volume change is not what the fluid under it does "
          "(docs/solid_fem.md, \"Participant modes\")";
    out.push_back(os.str());
  }
  return out;
}

SolidCase setup_participant_case(const Config& settings, const ParticipantSettings& ps) {
  if (const auto dy = settings.optional_table("dynamic")) {
    for (const char* key : {"time_step", "end_time"})
      if (dy->has(key))
        dy->fail(key, ps.mode == CouplingMode::dirichlet_neumann
                          ? "is set by the coupler in a coupled run: the time step is "
                            "run.window_size / participant.substeps and the run ends at "
                            "run.end_time; remove it"
                          : "is set by the coupler in a coupled run (run.window_size, "
                            "run.end_time); remove it");
  }
  CaseOverrides over;
  over.time_step = 1.0;  // placeholder: start() sets window_size / substeps
  over.end_time = 1.0;   // unused: the coupler ends the run
  over.extra_keys = {"participant"};
  if (ps.mode != CouplingMode::dirichlet_neumann) over.rigid_modes = Model::RigidModes::allowed;
  SolidCase sc = setup_solid_case(settings, over);
  if (ps.mode == CouplingMode::dirichlet_neumann) {
    if (sc.analysis != Analysis::dynamic)
      settings.fail("analysis",
                    "a Dirichlet-Neumann participant integrates in time: set analysis = "
                    "\"dynamic\" (generalized-alpha options in [dynamic])");
    if (sc.integrator != DynamicIntegrator::generalized_alpha)
      settings.table("dynamic").fail(
          "integrator",
          "a coupled solid must save and restore its state for implicit coupling; "
          "use \"generalized-alpha\" (IDA's multistep history is not checkpointed)");
    if (sc.model->dim() != 2)
      settings.table("mesh").fail("file",
                                  "coupled runs take 2D solid meshes (so far); this one is " +
                                      std::to_string(sc.model->dim()) + "D");
  }
  return sc;
}

// --- Dirichlet-Neumann ----------------------------------------------------------------------

DirichletNeumannSolid::DirichletNeumannSolid(SolidCase& sc, const ParticipantSettings& ps,
                                             const Config& settings)
    : sc_(sc),
      model_(*sc.model),
      group_(ps.interface_group),
      substeps_(ps.substeps),
      reads_(ps.reads),
      load_(ps.load) {
  const Config t = settings.has("participant") ? settings.table("participant") : settings;
  const std::string key = settings.has("participant") ? "interface" : "participant";
  const Mesh& mesh = model_.mesh();
  if (!mesh.has_group(group_)) {
    try {
      mesh.group(group_);
    } catch (const Error& e) {
      t.fail(key, std::string("the coupled boundary: ") + e.what() +
                      " Name the wetted curve `interface` in the mesh, or set "
                      "participant.interface to the group that is");
    }
  }
  try {
    nodes_ = model_.boundary_nodes(group_);
  } catch (const Error& e) {
    t.fail(key, e.what());
  }
  std::unordered_map<std::size_t, std::uint32_t> point_of;  // mesh node -> declared point
  for (std::size_t n : nodes_.nodes) {
    point_of[n] = static_cast<std::uint32_t>(coords_.size() / 2);
    coords_.push_back(mesh.nodes[n][0]);
    coords_.push_back(mesh.nodes[n][1]);
  }
  for (const auto& seg : model_.boundary_segments(group_))
    for (std::size_t n : seg) segments_.push_back(point_of.at(n));
  last_load_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model_.num_dofs()));
  if (reads_ == InterfaceReads::traction && load_ == InterfaceLoad::follower &&
      sc.dynamics.linear_solver == LinearSolverKind::cholmod)
    settings.table("dynamic").fail(
        "linear_solver",
        "\"cholmod\" needs a symmetric tangent; participant.load = \"follower\" (the default) "
        "makes it unsymmetric: use \"umfpack\" or \"automatic\", or set participant.load = "
        "\"dead\"");
}

std::vector<double> DirichletNeumannSolid::normals() const {
  std::vector<double> out;
  for (Eigen::Index r = 0; r < nodes_.normals.rows(); ++r)
    for (int c = 0; c < 2; ++c) out.push_back(nodes_.normals(r, c));
  return out;
}

std::vector<double> DirichletNeumannSolid::weights() const {
  return {nodes_.weights.data(), nodes_.weights.data() + nodes_.weights.size()};
}

std::vector<double> DirichletNeumannSolid::displacement() const {
  if (!ga_) return std::vector<double>(2 * points(), 0.0);
  return at_nodes(ga_->u(), nodes_.nodes, 2);
}

std::vector<double> DirichletNeumannSolid::velocity() const {
  if (!ga_) return std::vector<double>(2 * points(), 0.0);
  return at_nodes(ga_->v(), nodes_.nodes, 2);
}

void DirichletNeumannSolid::start(double window_size) {
  if (!(window_size > 0.0)) throw Error("internal: window size must be > 0");
  sc_.dynamics.time_step = window_size / substeps_;
  ga_ = std::make_unique<GeneralizedAlpha>(model_, sc_.loads.force, sc_.dynamics);
  started_ = false;
  have_load_ = false;
}

Eigen::VectorXd DirichletNeumannSolid::load_of(std::span<const double> values) const {
  Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model_.num_dofs()));
  for (std::size_t i = 0; i < nodes_.nodes.size(); ++i)
    for (int c = 0; c < 2; ++c)
      t(static_cast<Eigen::Index>(nodes_.nodes[i]) * 2 + c) =
          values[2 * i + static_cast<std::size_t>(c)];
  if (reads_ == InterfaceReads::force || load_ == InterfaceLoad::follower) return t;
  return model_.nodal_traction_load(group_, t);
}

void DirichletNeumannSolid::apply_load(const Eigen::VectorXd& f0, const Eigen::VectorXd& f1,
                                       double s) {
  if (reads_ == InterfaceReads::force || load_ == InterfaceLoad::dead) {
    ga_->set_external_force(sc_.loads.force + (1.0 - s) * f0 + s * f1);
    return;
  }
  // Follower: the nodal traction at s, integrated on the configuration of each Newton iterate.
  ga_->set_external_force(sc_.loads.force);
  ga_->set_follower_load([this, t = Eigen::VectorXd((1.0 - s) * f0 + s * f1)](
                             const Eigen::VectorXd& u, Eigen::VectorXd& g, SparseMatrix* dg) {
    model_.follower_traction_load(group_, u, t, g, dg);
  });
}

void DirichletNeumannSolid::solve_window(std::span<const double> values) {
  if (!ga_) throw Error("internal: DirichletNeumannSolid::solve_window before start()");
  if (reads_ == InterfaceReads::force) {
    require_size(values, points(), "force", "N/m");
  } else {
    require_size(values, points(), "traction", "Pa");
  }
  const Eigen::VectorXd f1 = load_of(values);
  // From rest with the first window's load already on at t = 0 (as the standalone program's
  // "loads on at t = 0"): the initial acceleration balances it.
  if (!have_load_) {
    last_load_ = f1;
    have_load_ = true;
  }
  if (!started_) {
    apply_load(f1, f1, 1.0);
    const Eigen::VectorXd zero =
        Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model_.num_dofs()));
    ga_->start(zero, zero);
    started_ = true;
  }
  const double af = ga_->alpha_f();
  const Eigen::VectorXd f0 = last_load_;
  newton_iterations_ = 0;
  for (int k = 0; k < substeps_; ++k) {
    // Load at t_{k+1-af} within the window, linear between the window's end values.
    const double s0 = static_cast<double>(k) / substeps_,
                 s1 = static_cast<double>(k + 1) / substeps_;
    const double s = (1.0 - af) * s1 + af * s0;
    apply_load(f0, f1, s);
    const StepReport rep = ga_->step();
    newton_iterations_ = std::max(newton_iterations_, static_cast<int>(rep.residuals.size()) - 1);
  }
  last_load_ = f1;
}

void DirichletNeumannSolid::save_checkpoint() {
  if (!ga_) throw Error("internal: checkpoint before start()");
  if (!started_) {
    // Nothing solved yet: the checkpoint is "not started", so a restore starts from rest again.
    checkpoint_.reset();
    checkpoint_ = std::make_unique<Checkpoint>();
    checkpoint_->have_load = false;
    checkpoint_->state.step = -1;
    return;
  }
  checkpoint_ = std::make_unique<Checkpoint>(Checkpoint{ga_->state(), last_load_, have_load_});
}

void DirichletNeumannSolid::restore_checkpoint() {
  if (!checkpoint_)
    throw Error("the coupler asked to read a checkpoint that was never written (protocol error)");
  if (checkpoint_->state.step < 0) {
    started_ = false;
    have_load_ = false;
    return;
  }
  ga_->restore(checkpoint_->state);
  last_load_ = checkpoint_->last_load;
  have_load_ = checkpoint_->have_load;
}

// --- IFEM -----------------------------------------------------------------------------------

ImmersedSolid::ImmersedSolid(SolidCase& sc, const ParticipantSettings& ps, const Config& settings)
    : model_(*sc.model), mode_(ps.mode), rho_f_(ps.fluid_density) {
  for (const char* key : {"traction", "pressure"})
    if (!settings.tables(key).empty())
      settings.fail(key, std::string("an immersed (IFEM) solid moves with the fluid's velocity at "
                                     "all of its nodes: it takes no [[") +
                             key + "]] condition (load it through the fluid; [[dirichlet]] "
                                   "clamps are taken); remove it");
  for (const std::string& w : ifem_material_warnings(settings)) std::cerr << w << "\n";
  const int d = model_.dim();
  if (d != 2)
    settings.table("mesh").fail("file", "coupled runs take 2D solid meshes (so far); this one is " +
                                            std::to_string(d) + "D");
  // The body's nodes: every node of an element (not the sign of int N_a dV, which is 0 or
  // negative at the corners of quadratic triangles and serendipity quads).
  const Mesh& mesh = model_.mesh();
  nodes_ = model_.element_nodes();
  for (std::size_t n : nodes_) {
    coords_.push_back(mesh.nodes[n][0]);
    coords_.push_back(mesh.nodes[n][1]);
  }
  const auto nd = static_cast<Eigen::Index>(model_.num_dofs());
  u_ = v_ = Eigen::VectorXd::Zero(nd);
  // Clamped DOFs sit at their prescribed displacement from the start (as in the standalone
  // program) and stay there.
  for (Eigen::Index i = 0; i < nd; ++i)
    if (model_.is_prescribed()[static_cast<std::size_t>(i)]) u_(i) = model_.prescribed()(i);
  gravity_ = Eigen::VectorXd::Zero(nd);
  if (mode_ == CouplingMode::ifem) {
    if (const auto bf = settings.optional_table("body_force")) {
      const std::vector<double> g = bf->numbers("gravity");
      gravity_ = model_.gravity_load(Eigen::Vector3d(g[0], g[1], 0.0), rho_f_);
    }
  }
  evaluate(Eigen::VectorXd::Zero(nd));
}

std::vector<double> ImmersedSolid::weights() const {
  const Eigen::VectorXd vol = model_.lumped_volumes();  // HRZ: positive, sums to the area
  std::vector<double> w;
  for (std::size_t n : nodes_) w.push_back(vol(static_cast<Eigen::Index>(n)));
  return w;
}

// On every DOF, clamped ones included: there F is minus the nodal residual of the whole solid,
// f_int + (rho_s - rho_f) M a - G, the reaction that holds the node, so the fluid feels the clamp.
void ImmersedSolid::evaluate(const Eigen::VectorXd& a) {
  model_.assemble(u_, f_int_, nullptr, 1.0, model_.viscous() ? &v_ : nullptr);
  const bool full = mode_ == CouplingMode::ifem;
  inertia_ = full ? model_.mass_action(a, rho_f_) : Eigen::VectorXd::Zero(a.size());
  const Eigen::VectorXd f =
      -(f_int_ + inertia_) + (full ? gravity_ : Eigen::VectorXd::Zero(a.size()));
  force_ = at_nodes(f, nodes_, 2);
}

void ImmersedSolid::solve_window(std::span<const double> velocity, double dt) {
  require_size(velocity, points(), "velocity", "m/s");
  if (!(dt > 0.0)) throw Error("internal: window size must be > 0");
  Eigen::VectorXd v1 = v_;
  const std::vector<bool>& clamped = model_.is_prescribed();
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (int c = 0; c < 2; ++c) {
      const std::size_t dof = nodes_[i] * 2 + static_cast<std::size_t>(c);
      // A clamp's velocity replaces the fluid's: 0, its value being constant in time.
      v1(static_cast<Eigen::Index>(dof)) =
          clamped[dof] ? 0.0 : velocity[2 * i + static_cast<std::size_t>(c)];
    }
  const Eigen::VectorXd a = (v1 - v_) / dt;
  u_ += 0.5 * dt * (v_ + v1);
  v_ = v1;
  t_ += dt;
  try {
    evaluate(a);
  } catch (const NumericalError& e) {
    throw NumericalError(std::string(e.what()) + " at t = " + std::to_string(t_) +
                         " s: the fluid's velocities turned an element inside out (window too "
                         "large for the motion, or the solid too soft for its mesh)");
  }
}

void ImmersedSolid::save_checkpoint() {
  checkpoint_ = std::make_unique<Checkpoint>(Checkpoint{u_, v_, t_, force_, f_int_, inertia_});
}

void ImmersedSolid::restore_checkpoint() {
  if (!checkpoint_)
    throw Error("the coupler asked to read a checkpoint that was never written (protocol error)");
  u_ = checkpoint_->u;
  v_ = checkpoint_->v;
  t_ = checkpoint_->t;
  force_ = checkpoint_->force;
  f_int_ = checkpoint_->f_int;  // the diagnostics too, not those of the rejected iterate
  inertia_ = checkpoint_->inertia;
}

}  // namespace partita::fem

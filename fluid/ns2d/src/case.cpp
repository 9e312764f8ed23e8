#include "partita/ns2d/case.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/common/printable.hpp"
#include "partita/ns2d/fast_poisson.hpp"
#include "partita/ns2d/gmsh_body.hpp"

namespace partita::ns2d {
namespace {

BoundaryKind side_kind(const Config& c, const char* key) {
  const auto s = c.choice(key, {"periodic", "wall", "inflow", "outflow", "pressure-inlet"});
  if (s == "periodic") return BoundaryKind::periodic;
  if (s == "pressure-inlet") return BoundaryKind::pressure_inlet;
  if (s == "wall") return BoundaryKind::wall;
  if (s == "inflow") return BoundaryKind::inflow;
  return BoundaryKind::outflow;
}

Range positive() {
  Range r;
  r.min = 0.0;
  r.min_exclusive = true;
  return r;
}
Range at_least(double lo) {
  Range r;
  r.min = lo;
  return r;
}
Range between(double lo, double hi, bool lo_exclusive) {
  Range r;
  r.min = lo;
  r.max = hi;
  r.min_exclusive = lo_exclusive;
  return r;
}
const Range kPositive = positive();

std::array<double, 2> pair(const Config& c, const char* key) {
  const auto v = c.numbers(key);
  if (v.size() != 2) c.fail(key, "needs exactly two numbers [x, y]");
  return {v[0], v[1]};
}

// `shape = "gmsh"`: the outline (and, for a surface group, the volume points) of a physical
// group of a .geo/.msh file (gmsh_body.hpp).
void read_gmsh_body(const Config& b, CircleBody& c) {
  for (const char* k : {"center", "radius", "flag_length", "flag_thickness", "vertices"}) {
    if (b.has(k)) {
      b.fail(k,
             "does not apply to `shape = \"gmsh\"`: the shape comes from `geometry` and `group`");
    }
  }
  GmshGeometry g;
  g.file = b.file_path("geometry");
  const std::string ext = g.file.extension().string();
  if (ext != ".geo" && ext != ".msh") {
    b.fail("geometry", "must be a gmsh .geo (meshed now, with `mesh_size`) or .msh file, not `" +
                           g.file.filename().string() + "`");
  }
  g.group = b.string("group");
  if (ext == ".geo") {
    if (!b.has("mesh_size")) {
      b.fail("mesh_size", "is missing: " + g.file.filename().string() +
                              " is a .geo file, which is meshed with this element size (m); "
                              "give e.g. `mesh_size = 0.002` (below the grid spacing)");
    }
    g.mesh_size = b.number("mesh_size", kPositive);
    g.mesh_order = static_cast<int>(b.integer("mesh_order", 1, between(1, 2, false)));
    g.cells = b.choice("mesh_cells", {"simplex", "quad"}, "simplex") == "quad"
                  ? mesh::CellShape::quad
                  : mesh::CellShape::simplex;
  } else {
    for (const char* k : {"mesh_size", "mesh_order", "mesh_cells"}) {
      if (b.has(k)) b.fail(k, "applies to a .geo only: a .msh file is read as it is");
    }
  }
  mesh::Mesh m;
  try {
    m = read_body_mesh(g);
  } catch (const Error& e) {
    b.fail("geometry", e.what());
  }
  try {
    c.vertices = group_outline(m, g.group, g.file.string());
    if (m.group(g.group).dim == 2) {
      c.volume_points = group_volume_points(m, g.group, g.file.string());
    }
  } catch (const Error& e) {
    b.fail("group", e.what());
  }
  c.geometry = g.file;
  c.group = g.group;
}

void check_block_cells(const CaseSpec& spec, const std::function<void(const std::string&)>& fail) {
  // The block alone has (block_hi - block_lo) / spacing cells per direction: counted before
  // the faces are made (spacing = 1e-7 would make millions of them first).
  auto block = [](const Stretch& st) { return std::ceil((st.block_hi - st.block_lo) / st.h); };
  const double bx = block(*spec.stretch_x), by = block(*spec.stretch_y);
  if (bx >= 1 && by >= 1) {  // an infinite count fails too; an inverted block: make_grid says it
    check_grid_size(bx, by, spec.max_cells, fail);
  }
}

// [boundary] and [inflow]: the side kinds, the sliding walls' speeds, the velocity inlets'
// profiles and the pressure inlet (docs/fluid_ns2d.md, "Boundary conditions"). Returns the
// speeds that bound the first steps: the fastest wall and the pressure inlet's Bernoulli speed.
std::array<double, 2> read_boundary(const Config& root, CaseSpec& s) {
  const auto bd = root.table("boundary");
  bd.check_keys({"west", "east", "south", "north", "west_speed", "east_speed", "south_speed",
                 "north_speed"});
  s.bc.kind = {side_kind(bd, "west"), side_kind(bd, "east"), side_kind(bd, "south"),
               side_kind(bd, "north")};
  // Sliding walls: the tangential speed of a wall side (v on west/east, u on south/north, m/s;
  // a lid-driven cavity, Couette flow).
  double wall_scale = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const char* key = std::array{"west_speed", "east_speed", "south_speed", "north_speed"}[k];
    if (!bd.has(key)) continue;
    if (s.bc.kind[k] != BoundaryKind::wall) {
      bd.fail(key, "applies to a `wall` side only (the side is `" + to_string(s.bc.kind[k]) +
                       "`); remove it or make the side a wall");
    }
    const double w = bd.number(key);
    if (!std::isfinite(w)) bd.fail(key, "must be a finite tangential speed in m/s");
    s.bc.wall_speed[k] = w;
    wall_scale = std::max(wall_scale, std::abs(w));
  }
  // [inflow] serves every `inflow` side (one profile, along each side: y on west/east, x on
  // south/north, directed into the domain) and the pressure inlet.
  const bool velocity_inlet =
      std::find(s.bc.kind.begin(), s.bc.kind.end(), BoundaryKind::inflow) != s.bc.kind.end();
  if (velocity_inlet || s.bc.pressure_inlet()) {
    std::vector<std::string> keys;
    if (velocity_inlet) keys = {"profile", "mean_velocity", "ramp_time"};
    if (s.bc.pressure_inlet()) {
      keys.push_back("total_pressure");
      keys.push_back("static_pressure");
    }
    root.table("inflow").check_keys(keys);
  }
  if (velocity_inlet) {
    const auto in = root.table("inflow");
    const bool uniform = in.choice("profile", {"parabolic", "uniform"}) == "uniform";
    s.mean_inflow = in.number("mean_velocity", kPositive);
    s.ramp_time = in.number("ramp_time", 0.0, at_least(0.0));
    for (std::size_t k = 0; k < 4; ++k) {
      if (s.bc.kind[k] != BoundaryKind::inflow) continue;
      const bool along_x = k >= 2;  // south, north
      s.bc.inflows[k] = uniform ? uniform_inflow(s.mean_inflow, s.ramp_time)
                                : parabolic_inflow(s.mean_inflow, along_x ? s.x0 : s.y0,
                                                   along_x ? s.lx : s.ly, s.ramp_time);
    }
    s.bc.inflow = s.bc.inflows[0];
  }
  double pressure_scale = 0.0;  // m/s, the Bernoulli speed of a pressure inlet
  if (s.bc.pressure_inlet()) {
    // A pressure inlet (docs/fluid_ns2d.md "Boundary conditions"): the static pressure held
    // as given, or a total pressure p0 less the dynamic pressure of the inlet's mean velocity.
    const auto in = root.table("inflow");
    if (in.has("total_pressure") == in.has("static_pressure")) {
      in.fail(in.has("total_pressure") ? "static_pressure" : "total_pressure",
              "a `pressure-inlet` takes either `total_pressure` or `static_pressure` (Pa, "
              "against p = 0 at the outflow), not both and not neither");
    }
    s.bc.inlet_total = in.has("total_pressure");
    const char* key = s.bc.inlet_total ? "total_pressure" : "static_pressure";
    const double p0 = in.number(key);
    if (!std::isfinite(p0)) in.fail(key, "must be a finite pressure in Pa");
    s.bc.inlet_pressure = p0 / s.density;
    pressure_scale = std::sqrt(2.0 * std::abs(p0) / s.density);
  }
  try {
    s.bc.validate();
  } catch (const ConfigError& e) {
    bd.fail("west", e.what());
  }
  return {wall_scale, pressure_scale};
}

}  // namespace

CaseSpec read_case(const Config& root, bool participant) {
  CaseSpec s;
  s.file = root.file();
  s.participant = participant;
  if (participant) {
    root.check_keys({"fluid", "grid", "boundary", "inflow", "time", "body", "reference",
                     "participant", "output", "initial", "perturbation"});
    if (root.has("output")) {
      root.fail("output", "a coupled run writes to the run folder; use `participant.fields_every` "
                          "(windows between field snapshots) instead of `[output]`");
    }
  } else {
    root.check_keys({"fluid", "grid", "boundary", "inflow", "time", "body", "output", "reference",
                     "initial", "perturbation"});
  }
  if (auto pt = root.optional_table("perturbation")) {
    pt->check_keys({"acceleration", "center", "radius", "start", "duration"});
    Perturbation q;
    q.acceleration = pair(*pt, "acceleration");
    q.center = pair(*pt, "center");
    for (double a : {q.acceleration[0], q.acceleration[1], q.center[0], q.center[1]}) {
      if (!std::isfinite(a)) pt->fail("acceleration", "and `center` must be finite numbers");
    }
    q.radius = pt->number("radius", kPositive);
    q.start = pt->number("start", at_least(0.0));
    q.duration = pt->number("duration", kPositive);
    s.perturbation = q;
  }

  const auto fl = root.table("fluid");
  fl.check_keys({"density", "kinematic_viscosity", "gravity"});
  s.density = fl.number("density", kPositive);
  s.viscosity = fl.number("kinematic_viscosity", kPositive);
  if (fl.has("gravity")) {
    s.gravity = pair(fl, "gravity");
    if (!(std::isfinite(s.gravity[0]) && std::isfinite(s.gravity[1])))
      fl.fail("gravity", "must be two finite numbers [gx, gy] in m/s^2");
  }

  const auto gr = root.table("grid");
  gr.check_keys({"origin", "size", "cells", "spacing", "block_x", "block_y", "growth",
                 "max_spacing", "pressure_solver", "helmholtz_solver", "max_cells"});
  s.max_cells = gr.number("max_cells", kDefaultMaxCells, at_least(4.0));
  const std::string helmholtz = gr.choice("helmholtz_solver", {"auto", "cholmod", "cg"}, "auto");
  s.helmholtz_method = helmholtz == "cg"        ? HelmholtzMethod::jacobi_cg
                       : helmholtz == "cholmod" ? HelmholtzMethod::cholmod
                                                : HelmholtzMethod::automatic;
  s.pressure_method = gr.choice("pressure_solver", {"cholmod", "fft"}, "cholmod") == "fft"
                          ? PressureMethod::fft
                          : PressureMethod::cholmod;
  const auto o = pair(gr, "origin");
  const auto l = pair(gr, "size");
  s.x0 = o[0];
  s.y0 = o[1];
  s.lx = l[0];
  s.ly = l[1];
  if (!(s.lx > 0 && s.ly > 0)) gr.fail("size", "lengths must be positive (m)");
  if (gr.has("cells") == gr.has("spacing")) {
    gr.fail(gr.has("cells") ? "spacing" : "cells",
            "give either `cells = [nx, ny]` (a uniform grid) or `spacing` with `block_x` and "
            "`block_y` (a grid stretched toward the bodies), not both and not neither");
  }
  if (gr.has("cells")) {
    for (const char* k : {"block_x", "block_y", "growth", "max_spacing"}) {
      if (gr.has(k)) gr.fail(k, "belongs to a stretched grid (`spacing`); remove it or `cells`");
    }
    const auto n = pair(gr, "cells");
    if (n[0] < 2 || n[1] < 2 || n[0] != std::floor(n[0]) || n[1] != std::floor(n[1])) {
      gr.fail("cells", "needs two integers >= 2");
    }
    check_grid_size(n[0], n[1], s.max_cells, [&](const std::string& m) { gr.fail("cells", m); });
    s.nx = static_cast<int>(n[0]);
    s.ny = static_cast<int>(n[1]);
  } else {
    Stretch sx, sy;
    sx.h = sy.h = gr.number("spacing", kPositive);
    sx.growth = sy.growth = gr.number("growth", 1.05, between(1.0, 1.5, false));
    // One cap for both directions, or [x, y]: a wake wants long cells downstream while the
    // walls keep fine ones.
    if (gr.is_array("max_spacing")) {
      const auto m = pair(gr, "max_spacing");
      if (!(m[0] >= sx.h && m[1] >= sx.h)) {
        gr.fail("max_spacing", "both caps [x, y] must be at least `spacing` (m)");
      }
      sx.max_spacing = m[0];
      sy.max_spacing = m[1];
    } else {
      sx.max_spacing = sy.max_spacing =
          gr.number("max_spacing", std::max(s.lx, s.ly), at_least(sx.h));
    }
    const auto bx = pair(gr, "block_x");
    const auto by = pair(gr, "block_y");
    sx.block_lo = bx[0];
    sx.block_hi = bx[1];
    sy.block_lo = by[0];
    sy.block_hi = by[1];
    s.stretch_x = sx;
    s.stretch_y = sy;
    const auto too_many = [&](const std::string& m) { gr.fail("spacing", m); };
    check_block_cells(s, too_many);
    try {
      const auto g = make_grid(s);
      s.nx = g.nx();
      s.ny = g.ny();
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      gr.fail(m.find(", y:") != std::string::npos ? "block_y" : "block_x", m);
    }
    check_grid_size(s.nx, s.ny, s.max_cells, too_many);
  }

  const auto [wall_scale, pressure_scale] = read_boundary(root, s);
  const auto bd = root.table("boundary");
  if (auto in = root.optional_table("initial")) {
    in->check_keys({"velocity"});
    s.initial_velocity = pair(*in, "velocity");
    for (double u : s.initial_velocity)
      if (!std::isfinite(u)) in->fail("velocity", "must be finite (m/s)");
    for (const char* side : {"west", "east", "south", "north"}) {
      if (side_kind(bd, side) != BoundaryKind::periodic) {
        in->fail("velocity", std::string("a uniform initial velocity is a solution of the box "
                                         "only when every side is periodic; boundary.") +
                                 side + " is not: make the box periodic or remove [initial]");
      }
    }
  }

  const auto tm = participant && !root.has("time") ? Config::parse("", root.file().string())
                                                   : root.table("time");
  tm.check_keys({"end", "dt", "cfl", "max_cfl", "velocity_scale", "steady_tolerance",
                 "viscous_number", "convection"});
  if (participant) {
    for (const char* k : {"end", "dt", "steady_tolerance"}) {
      if (tm.has(k)) {
        tm.fail(k, "conflicts with the coupler, which owns time in a coupled run (`run.end_time`, "
                   "`run.window_size` of the case; substeps per window: `participant.substeps` or "
                   "the CFL limit `time.cfl`); remove it");
      }
    }
  } else {
    s.end_time = tm.number("end", kPositive);
  }
  if (tm.has("dt")) s.fixed_dt = tm.number("dt", kPositive);
  // AB2's Courant limit is 1 (central differences); the semi-implicit step has none, and its
  // bound of 10 only keeps a typo from stepping over the flow's time scales.
  const bool semi = tm.choice("convection", {"ab2", "semi-implicit"}, "ab2") == "semi-implicit";
  s.convection = semi ? ConvectionScheme::semi_implicit : ConvectionScheme::ab2;
  s.max_cfl = tm.number("max_cfl", semi ? 4.0 : 0.8, between(0.0, semi ? 10.0 : 1.0, true));
  s.cfl = tm.number("cfl", std::min(semi ? 2.0 : 0.5, s.max_cfl), between(0.0, s.max_cfl, true));
  // The speed that bounds the first steps (before the flow has one): the inflow's peak, the
  // Bernoulli speed sqrt(2 |p0| / rho) of a pressure inlet, the fastest wall, or the initial
  // velocity. Nothing of these (a box driven by a body force): the user must say.
  const double scale = std::max({1.5 * s.mean_inflow, pressure_scale, wall_scale,
                                 std::hypot(s.initial_velocity[0], s.initial_velocity[1])});
  // (Checked last, after the other tables' errors.)
  const bool needs_scale = !(scale > 0.0 || tm.has("velocity_scale") || s.fixed_dt || participant);
  s.velocity_scale = tm.number("velocity_scale", std::max(scale, 1e-12), kPositive);
  s.steady_tolerance = tm.number("steady_tolerance", 0.0, at_least(0.0));
  s.viscous_number = tm.number("viscous_number", 0.0, at_least(0.0));

  for (const auto& b : root.tables("body")) {
    b.check_keys({"shape", "forcing", "center", "radius", "kernel", "forcing_iterations",
                  "point_spacing",
                  "retraction", "flag_length", "flag_thickness", "vertices", "coupling",
                  "geometry", "group", "mesh_size", "mesh_order", "mesh_cells", "solid_density",
                  "continuity", "interpolation", "traction", "traction_probe",
                  "traction_inertia"});
    const auto shape = b.choice("shape", {"circle", "cylinder_flag", "polygon", "gmsh"});
    CircleBody c;
    if (shape != "gmsh") {
      for (const char* k : {"geometry", "group", "mesh_size", "mesh_order", "mesh_cells"}) {
        if (b.has(k)) b.fail(k, "applies to `shape = \"gmsh\"` only");
      }
    }
    if (shape == "gmsh") {
      read_gmsh_body(b, c);
    } else if (shape == "polygon") {
      for (const char* k : {"center", "radius", "flag_length", "flag_thickness"}) {
        if (b.has(k)) b.fail(k, "does not apply to `shape = \"polygon\"`; give `vertices` only");
      }
      const auto xy = b.numbers("vertices");
      if (xy.size() % 2 != 0) {
        b.fail("vertices", "needs x, y pairs: [x1, y1, x2, y2, ...] in m (" +
                               std::to_string(xy.size()) + " numbers given)");
      }
      std::vector<std::array<double, 2>> v;
      for (std::size_t k = 0; k + 1 < xy.size(); k += 2) v.push_back({xy[k], xy[k + 1]});
      try {
        c.vertices = simple_polygon_ccw(std::move(v), "polygon body");
      } catch (const ConfigError& e) {
        b.fail("vertices", e.what());
      }
    } else {
      if (b.has("vertices")) b.fail("vertices", "applies to `shape = \"polygon\"` only");
      if (shape == "cylinder_flag") {
        c.flag_length = b.number("flag_length", kPositive);
        c.flag_thickness = b.number("flag_thickness", kPositive);
      }
      const auto ctr = pair(b, "center");
      c.cx = ctr[0];
      c.cy = ctr[1];
      c.radius = b.number("radius", kPositive);
      if (c.flag_thickness >= 2.0 * c.radius) {
        b.fail("flag_thickness", "must be below the diameter");
      }
    }
    c.sharp = b.choice("forcing", {"diffuse", "sharp"}, "diffuse") == "sharp";
    if (b.has("continuity") && !c.sharp) {
      b.fail("continuity", "applies to `forcing = \"sharp\"` only (the cut faces of a body held "
                           "on the grid faces)");
    }
    c.cut_continuity = b.choice("continuity", {"cut", "faces"}, "cut") == "cut";
    if (b.has("interpolation") && !c.sharp) {
      b.fail("interpolation", "applies to `forcing = \"sharp\"` only (the reconstruction of the "
                              "faces next to a body held on the grid faces)");
    }
    c.quadratic = b.choice("interpolation", {"quadratic", "linear"}, "quadratic") == "quadratic";
    if (c.sharp) {
      for (const char* k : {"kernel", "forcing_iterations", "point_spacing", "retraction"}) {
        if (b.has(k)) {
          b.fail(k, "applies to `forcing = \"diffuse\"` (delta-function points) only; a sharp "
                    "body is imposed on the grid faces (docs/fluid_ns2d.md, \"Sharp bodies\")");
        }
      }
      if (b.has("solid_density")) {
        b.fail("solid_density", "does not apply to a sharp body (the mixture density of the "
                                "semi-implicit IFEM needs delta-function volume points)");
      }
      // A sharp body couples by velocity only (the participant moves its outline with the
      // partner's motion, Solver::move_sharp_body); its traction is the stress at its outline
      // (Solver::sharp_traction), so `traction` and `traction_probe` have nothing to choose.
      if (b.has("coupling") && b.string("coupling", "none") == "force") {
        b.fail("coupling", "= \"force\" does not apply to a sharp body (the IFEM spreads forces "
                           "with delta functions); use `coupling = \"velocity\"` or "
                           "`forcing = \"diffuse\"`");
      }
      for (const char* k : {"traction", "traction_probe"}) {
        if (b.has(k)) {
          b.fail(k, "does not apply to a sharp body: its traction is always the stress at its "
                    "outline (Solver::sharp_traction, docs/fluid_ns2d.md, \"A sharp coupled "
                    "body\"); remove it");
        }
      }
    }
    c.kernel = delta_kernel_from_name(b.choice("kernel", {"roma3", "peskin4"}, "roma3"));
    c.forcing_iterations =
        static_cast<int>(b.integer("forcing_iterations", 3, between(0, 50, false)));
    c.point_spacing = b.number("point_spacing", 1.0, between(0.25, 4.0, false));
    c.retraction = b.number("retraction", 0.0, between(0.0, 1.0, false));
    if (b.has("coupling")) {
      const auto how = b.choice("coupling", {"none", "velocity", "force"});
      if (!participant && how != "none") {
        b.fail("coupling", "applies to coupled runs (`fsi run`, partita-fluid2d as a participant); "
                           "a standalone body is held at rest: remove it");
      }
      c.coupling = how == "velocity" ? BodyCoupling::velocity
                   : how == "force"  ? BodyCoupling::force
                                     : BodyCoupling::none;
    }
    if (b.has("solid_density")) {
      if (c.coupling != BodyCoupling::force || c.volume_points.x.empty()) {
        b.fail("solid_density", "applies to a force-coupled body of a gmsh surface group only "
                                "(`coupling = \"force\"`, `shape = \"gmsh\"`, a surface `group`: "
                                "its nodes carry the solid's volume); remove it or couple the body "
                                "by force");
      }
      c.solid_density = b.number("solid_density", kPositive);
    }
    if ((b.has("traction") || b.has("traction_probe")) && c.coupling != BodyCoupling::velocity) {
      b.fail(b.has("traction") ? "traction" : "traction_probe",
             "applies to a body with `coupling = \"velocity\"` only (the traction it writes to "
             "the solid); remove it or couple the body by velocity");
    }
    c.stress_traction = b.choice("traction", {"forcing", "stress"}, "forcing") == "stress";
    if (b.has("traction_probe") && !c.stress_traction) {
      b.fail("traction_probe", "applies to `traction = \"stress\"` only (the distance of the "
                               "stress probes outside the outline)");
    }
    // Beyond the kernel's half width (1.5 h for roma3, 2 h for peskin4) the field is no longer
    // smeared by the spreading directly; past 4 h the probe misses the wall's boundary layer.
    c.traction_probe = b.number("traction_probe", 2.0, between(1.0, 4.0, false));
    if (b.has("traction_inertia") && !c.stress_traction) {
      b.fail("traction_inertia", "applies to `traction = \"stress\"` only (the inertia of the "
                                 "fluid between the outline and the stress probes)");
    }
    const std::string inertia =
        b.choice("traction_inertia", {"none", "layer", "layer-flux"}, "none");
    c.traction_layer_inertia = inertia != "none";
    c.traction_layer_flux = inertia == "layer-flux";
    s.bodies.push_back(c);
  }
  {
    bool mixture = false, sharp = false;
    for (const auto& c : s.bodies) mixture = mixture || c.solid_density.has_value();
    for (const auto& c : s.bodies) sharp = sharp || c.sharp;
    if (mixture && sharp) {
      throw ConfigError(s.file.string() + ": a body with `solid_density` (the mixture density of "
                        "the semi-implicit IFEM) and a body with `forcing = \"sharp\"` cannot "
                        "share a fluid; make the fixed body `forcing = \"diffuse\"`");
    }
    if ((s.gravity[0] != 0.0 || s.gravity[1] != 0.0) && !mixture) {
      fl.fail("gravity", "acts only through the excess weight of a body with `solid_density` (the "
                         "fluid's own weight is the hydrostatic pressure, left out of p); no body "
                         "has one: remove `gravity` or give the force-coupled body `solid_density`");
    }
  }

  if (auto out = root.optional_table("output")) {
    out->check_keys({"folder", "forces_every", "fields_every"});
    s.output = out->file_path("folder", false);
    s.forces_every = static_cast<int>(out->integer("forces_every", 1, at_least(1)));
    s.fields_every = static_cast<int>(out->integer("fields_every", 0, at_least(0)));
  } else {
    s.output = root.file().parent_path() / "out";
  }
  if (auto ref = root.optional_table("reference")) {
    // The amplitudes and frequency of a periodic reference are for stats.py-like tools; the
    // program itself compares its final forces with the means.
    ref->check_keys({"drag", "lift", "source", "drag_amplitude", "lift_amplitude", "lift_frequency"});
    if (ref->has("drag")) s.reference_drag = ref->number("drag");
    if (ref->has("lift")) s.reference_lift = ref->number("lift");
  }
  if (needs_scale) {
    tm.fail("velocity_scale", "is needed: nothing in the case (no inflow, pressure inlet, moving "
                              "wall or initial velocity) gives the speed that bounds the first "
                              "time steps; give the flow's expected largest speed in m/s, or a "
                              "fixed `dt`");
  }
  return s;
}

void check_grid_size(double nx, double ny, double max_cells,
                     const std::function<void(const std::string&)>& fail) {
  const double cells = nx * ny;
  // Unknowns: u on (nx + 1) x ny faces, v on nx x (ny + 1), p in the cells. The operators are
  // Eigen sparse matrices with int indices, and a Laplacian holds 5 entries per row: every
  // entry count must stay below 2^31 (beyond, the indices overflowed into a SIGSEGV).
  const double unknowns = (nx + 1) * ny + nx * (ny + 1) + cells;
  const double max_unknowns = static_cast<double>(std::numeric_limits<int>::max()) / 5.0;
  std::ostringstream os;
  os << std::setprecision(15) << "gives " << nx << " x " << ny << std::setprecision(3) << " = "
     << cells << " cells";
  if (!(unknowns <= max_unknowns)) {
    os << " and " << unknowns << " unknowns, beyond what the operators index (int indices, 5 "
       << "entries per row: at most " << max_unknowns << " unknowns, about "
       << max_unknowns / 3.0 << " cells); use a coarser grid";
    fail(os.str());
  }
  if (!(cells <= max_cells)) {
    os << ", about " << cells * kBytesPerCell / 1e9 << " GB (about " << kBytesPerCell / 1e3
       << " kB per cell); at most " << max_cells << " cells (`grid.max_cells`, default "
       << kDefaultMaxCells << "): use a coarser grid, or raise `grid.max_cells` if the machine "
       << "has the memory";
    fail(os.str());
  }
}

void override_cells(CaseSpec& spec, const std::string& text) {
  // Strictly NXxNY: digits, one `x`, digits (std::stoi took "250zzx41abc" as 250 x 41).
  const auto x = text.find('x');
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 12 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  const std::string a = x == std::string::npos ? "" : text.substr(0, x);
  const std::string b = x == std::string::npos ? "" : text.substr(x + 1);
  if (!digits(a) || !digits(b) || std::stod(a) < 2 || std::stod(b) < 2) {
    throw ConfigError("--cells `" + printable(text) +
                      "`: expected NXxNY with integers >= 2, e.g. 500x82");
  }
  const double nx = std::stod(a), ny = std::stod(b);
  check_grid_size(nx, ny, spec.max_cells, [&](const std::string& m) {
    throw ConfigError("--cells `" + text + "`: " + m);
  });
  spec.nx = static_cast<int>(nx);
  spec.ny = static_cast<int>(ny);
  spec.stretch_x.reset();  // a uniform grid replaces a stretched one
  spec.stretch_y.reset();
}

void override_spacing(CaseSpec& spec, const std::string& text) {
  if (!spec.stretch_x) {
    throw ConfigError("--spacing `" + text + "`: " + spec.file.string() +
                      " has a uniform grid (`[grid] cells`); use --cells, or give the case "
                      "`[grid] spacing`, `block_x` and `block_y`");
  }
  double h = 0.0;
  try {
    std::size_t used = 0;
    h = std::stod(text, &used);
    if (used != text.size() || !(h > 0.0)) throw std::invalid_argument("bad");
  } catch (const std::exception&) {
    throw ConfigError("--spacing `" + text + "`: expected a positive length in m, e.g. 0.0025");
  }
  spec.stretch_x->h = spec.stretch_y->h = h;
  spec.stretch_x->max_spacing = std::max(spec.stretch_x->max_spacing, h);
  spec.stretch_y->max_spacing = std::max(spec.stretch_y->max_spacing, h);
  const auto fail = [&](const std::string& m) {
    throw ConfigError("--spacing `" + text + "`: " + m);
  };
  check_block_cells(spec, fail);
  const auto g = make_grid(spec);
  spec.nx = g.nx();
  spec.ny = g.ny();
  check_grid_size(spec.nx, spec.ny, spec.max_cells, fail);
}

Grid make_grid(const CaseSpec& spec) {
  if (!spec.stretch_x) return Grid::uniform(spec.nx, spec.ny, spec.x0, spec.y0, spec.lx, spec.ly);
  return Grid::from_faces(stretched_faces(spec.x0, spec.lx, *spec.stretch_x, "x"),
                          stretched_faces(spec.y0, spec.ly, *spec.stretch_y, "y"));
}

double body_spacing(const CaseSpec& spec) {
  if (spec.stretch_x) return spec.stretch_x->h;
  return std::min(spec.lx / spec.nx, spec.ly / spec.ny);
}

std::unique_ptr<Solver> make_solver(const CaseSpec& spec) {
  auto layout = MacLayout(make_grid(spec), spec.bc);
  if (spec.pressure_method == PressureMethod::fft) {
    // Checked here, not in read_case, so that --cells can make a stretched case uniform.
    if (const auto why = FastPressureSolver::unsuitable(layout); !why.empty()) {
      throw ConfigError(spec.file.string() + ": `grid.pressure_solver` = \"fft\": " + why);
    }
  }
  auto s = std::make_unique<Solver>(std::move(layout), spec.viscosity, spec.pressure_method);
  s->set_viscous_number(spec.viscous_number);
  s->set_helmholtz_method(spec.helmholtz_method);
  s->set_convection(spec.convection);
  const auto [u0, v0] = spec.initial_velocity;
  s->set_initial([u0](double, double) { return u0; }, [v0](double, double) { return v0; });
  if (spec.perturbation) {
    const Perturbation q = *spec.perturbation;
    // Inside the disk, during [start, start + duration): a uniform acceleration.
    auto on = [q](double x, double y, double t) {
      return t >= q.start && t < q.start + q.duration &&
             std::hypot(x - q.center[0], y - q.center[1]) < q.radius;
    };
    s->set_body_force([q, on](double x, double y, double t) { return on(x, y, t) ? q.acceleration[0] : 0.0; },
                      [q, on](double x, double y, double t) { return on(x, y, t) ? q.acceleration[1] : 0.0; });
  }
  const double h = body_spacing(spec);
  for (const auto& b : spec.bodies) {
    if (b.sharp) {  // the outline, its arcs resolved to h/4 (chord error h^2/(128 r))
      auto outline = !b.vertices.empty() ? b.vertices
                     : b.flag_length > 0.0
                         ? cylinder_flag_outline(b.cx, b.cy, b.radius, b.flag_length,
                                                 b.flag_thickness, 0.25 * h)
                         : circle_outline(b.cx, b.cy, b.radius, 0.25 * h);
      s->add_sharp_body(std::move(outline), b.quadratic).set_cut_continuity(b.cut_continuity);
      continue;
    }
    // dV = arc length x h (the forcing shell is one cell thick), whatever the point spacing.
    if (!b.vertices.empty()) {
      s->add_body(curve_points(b.vertices, b.point_spacing * h, h, b.retraction * h), b.kernel,
                  b.forcing_iterations, polygon_area(b.vertices));
    } else if (b.flag_length > 0.0) {
      const auto outline =
          cylinder_flag_outline(b.cx, b.cy, b.radius, b.flag_length, b.flag_thickness, 0.1 * h);
      s->add_body(curve_points(outline, b.point_spacing * h, h, b.retraction * h), b.kernel,
                  b.forcing_iterations, polygon_area(outline));
    } else {
      auto pts = circle_points(b.cx, b.cy, b.radius - b.retraction * h, b.point_spacing * h);
      for (auto& dv : pts.dv) dv *= 1.0 / b.point_spacing;
      s->add_body(std::move(pts), b.kernel, b.forcing_iterations,
                  std::numbers::pi * b.radius * b.radius);
    }
  }
  return s;
}

}  // namespace partita::ns2d

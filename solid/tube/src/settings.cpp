// The tube wall's settings table (keys documented in solid/tube/README.md).
#include <cmath>

#include "partita/common/config.hpp"
#include "partita/tube/wall.hpp"

namespace partita::tube {

WallSettings read_wall_settings(const Config& c) {
  const std::vector<std::string> common = {
      "model", "length", "cells", "r0", "young_modulus", "wall_thickness", "fluid_density", "p0"};
  WallSettings s;
  const std::string model = c.choice("model", {"tube-law", "ring"});
  s.kind = model == "ring" ? WallKind::ring : WallKind::tube_law;
  std::vector<std::string> allowed = common;
  if (s.kind == WallKind::ring) allowed.emplace_back("wall_density");
  c.check_keys(allowed);

  const Range positive = Range::above(0.0);
  s.length = c.number("length", positive);
  s.cells = static_cast<int>(c.integer("cells", Range::between(2, 1e6)));
  const double r0 = c.number("r0", positive);
  const double e = c.number("young_modulus", positive);
  const double h = c.number("wall_thickness", 1.0, positive);
  const double rho_f = c.number("fluid_density", 1.0, positive);
  const double p0 = c.number("p0", 0.0);
  if (s.kind == WallKind::tube_law) {
    s.tube_law = {
        .r0 = r0, .young_modulus = e, .wall_thickness = h, .fluid_density = rho_f, .p0 = p0};
    const double c2 = s.tube_law.wave_speed_squared();
    if (!(p0 < 2.0 * c2)) {
      c.fail("p0", "must lie below 2 c^2 = E h / (rho_f r0) = " + std::to_string(2.0 * c2) +
                       " m^2/s^2, the tube law's range.");
    }
  } else {
    s.ring = {.r0 = r0,
              .young_modulus = e,
              .wall_thickness = h,
              .wall_density = c.number("wall_density", Range::at_least(0.0)),
              .fluid_density = rho_f,
              .p0 = p0};
  }
  return s;
}

}  // namespace partita::tube

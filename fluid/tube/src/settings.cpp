// The tube fluid's settings table (keys documented in fluid/tube/README.md).
#include "partita/common/config.hpp"
#include "partita/tube/fluid.hpp"

namespace partita::tube {

FluidOptions read_fluid_options(const Config& c) {
  c.check_keys({"length", "cells", "inlet_velocity_mean", "inlet_velocity_amplitude",
                "inlet_velocity_frequency", "outlet", "outlet_pressure", "outlet_wave_speed",
                "initial_area", "initial_velocity", "initial_pressure", "newton_tolerance",
                "newton_max_iterations"});
  const Range positive = Range::above(0.0);
  FluidOptions o;
  o.length = c.number("length", positive);
  o.cells = static_cast<int>(c.integer("cells", Range::between(2, 1e6)));
  o.inlet.mean = c.number("inlet_velocity_mean", o.inlet.mean);
  o.inlet.amplitude = c.number("inlet_velocity_amplitude", o.inlet.amplitude);
  o.inlet.frequency = c.number("inlet_velocity_frequency", o.inlet.frequency, Range::at_least(0.0));
  const std::string outlet = c.choice("outlet", {"non-reflecting", "fixed-pressure"});
  o.outlet = outlet == "non-reflecting" ? Outlet::non_reflecting : Outlet::fixed_pressure;
  o.outlet_pressure = c.number("outlet_pressure", 0.0);
  if (o.outlet == Outlet::non_reflecting) {
    if (!c.has("outlet_wave_speed")) {
      c.fail("outlet_wave_speed",
             "is required with outlet = \"non-reflecting\": the wave speed c (m/s) of the "
             "characteristic condition p_L - c v_N = const, e.g. sqrt(E h / (2 rho r0)) of the "
             "wall.");
    }
    o.outlet_wave_speed = c.number("outlet_wave_speed", positive);
  } else if (c.has("outlet_wave_speed")) {
    c.fail("outlet_wave_speed", "applies only to outlet = \"non-reflecting\"; remove it.");
  }
  o.initial_area = c.number("initial_area", o.initial_area, positive);
  o.initial_velocity = c.number("initial_velocity", o.initial_velocity);
  o.initial_pressure = c.number("initial_pressure", o.initial_pressure);
  o.newton_tolerance = c.number("newton_tolerance", o.newton_tolerance, Range::between(1e-15, 1e-2));
  o.newton_max_iterations = static_cast<int>(
      c.integer("newton_max_iterations", o.newton_max_iterations, Range::between(1, 1000)));
  return o;
}

}  // namespace partita::tube

#pragma once
// Mixture density of the semi-implicit IFEM (Wang, Wang & Zhang 2012; docs/fluid_ns2d.md,
// "Mixture density"): the fluid solves over the whole domain with
//     rho_bar(x) = rho_f + (rho_s - rho_f) I(x),
// I the solid indicator. I is the spread of unit volume from the solid's volume points
// (Lagrangian points X_k carrying the areas dV_k, e.g. partita-solid's HRZ-lumped nodal areas),
// evaluated on the u- and v-faces:
//     I(x_f) = sum_k dV_k delta_h(x_f - X_k)      (delta_h of immersed.hpp)
// so that sum_f I(x_f) hx hy = sum_k dV_k exactly (the kernels' zeroth moment), on either
// face family. I >= 0 (the kernels are non-negative). It is NOT clipped to [0, 1]: clipping
// would break that sum, i.e. the solid's mass in rho_bar; points spaced at h/m with
// dV = (h/m)^2 on a lattice give I = 1 exactly deep inside (the zeroth moment holds for every
// shift), irregular points (FE nodes) make I scatter about 1 by their irregularity.
#include "partita/ns2d/immersed.hpp"

namespace partita::ns2d {

struct Indicator {
  Vec u, v;  // on the stored x-faces and y-faces (n_u, n_v), dimensionless
};

// Throws partita::Error naming the point when a position or area is not finite, an area is
// not positive, or a point's kernel leaves the uniform block or touches a wall (the message
// then says how far from walls / how large a block the solid needs).
Indicator solid_indicator(const MacLayout& layout, const LagrangianPoints& points,
                          DeltaKernel kernel);

}  // namespace partita::ns2d

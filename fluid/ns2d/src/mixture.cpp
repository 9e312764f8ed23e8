#include "partita/ns2d/mixture.hpp"

#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::ns2d {

Indicator solid_indicator(const MacLayout& layout, const LagrangianPoints& p, DeltaKernel kernel) {
  if (p.y.size() != p.x.size() || p.dv.size() != p.x.size()) {
    throw Error("ns2d solid indicator: " + std::to_string(p.x.size()) + " x, " +
                std::to_string(p.y.size()) + " y and " + std::to_string(p.dv.size()) +
                " areas given; each volume point needs one of each");
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]) || !std::isfinite(p.dv[k]) ||
        !(p.dv[k] > 0.0)) {
      std::ostringstream os;
      os << "ns2d solid indicator: volume point " << k << " has position (" << p.x[k] << ", "
         << p.y[k] << ") m and area dV = " << p.dv[k]
         << " m^2; positions must be finite and areas finite and positive (the solid's "
            "lumped nodal areas)";
      throw Error(os.str());
    }
  }
  Indicator ind;
  try {
    const Transfer t(layout, p, kernel);
    const Vec one = Vec::Ones(static_cast<Eigen::Index>(p.size()));
    t.spread(one, one, ind.u, ind.v);  // sum_k 1 * dV_k/(hx hy) * phi phi
  } catch (const Error& e) {
    throw Error(std::string("ns2d solid indicator: ") + e.what() +
                " (every solid volume point must lie in the uniform block, its kernel clear "
                "of walls)");
  }
  return ind;
}

}  // namespace partita::ns2d

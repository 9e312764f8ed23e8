// Convection term div(u u) on the MAC grid with ghost values from the boundary conditions
// (the control volumes and their fluxes: padded.hpp, convection_terms).
#include "padded.hpp"
#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

void convection(const MacLayout& m, const Vec& u, const Vec& v, double t, Vec& nu, Vec& nv) {
  Vec uu = u;
  Vec vv = v;
  apply_dirichlet(m, t, uu, vv);
  const auto U = detail::pad_u<double>(m, [&](int i, int j) { return uu[m.u_index(i, j)]; });
  const auto V = detail::pad_v<double>(m, [&](int i, int j) { return vv[m.v_index(i, j)]; });
  nu = Vec::Zero(m.n_u());
  nv = Vec::Zero(m.n_v());
  auto put = [](Vec& out) {
    return [&out](int index, const detail::FluxTerms<double>& f) { out[index] = f.value(); };
  };
  detail::convection_terms(m, U, V, U, V, put(nu), put(nv));
}

}  // namespace partita::ns2d

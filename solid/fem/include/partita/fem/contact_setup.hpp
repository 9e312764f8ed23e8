#pragma once
// The `[[contact]]` tables of a solid's settings (docs/solid_fem.md, "Contact"), read by
// setup_solid_case after the materials and before Model::finalize.
#include "partita/common/config.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {

// penalty = penalty_scale * E / h by default (E the largest small-strain Young's modulus of the
// regions, h the mean facet size of the contact groups): a penetration of h/10 under a
// pressure E (a strain of one), the usual order (Wriggers, Computational Contact Mechanics,
// sec. 10.3: eps a few to 100 times E/h).
inline constexpr double kDefaultPenaltyScale = 10.0;
// augmented Lagrange: the default tolerance is this times h (m).
inline constexpr double kDefaultGapTolerance = 1e-4;
// surface-to-surface: the default search_distance is this times h.
inline constexpr double kDefaultSearchFactor = 2.0;

// Adds a Contact to `model` per [[contact]] table of `settings`; dynamic: the analysis is
// dynamic (augmented Lagrange is refused there).
void add_contact_tables(const Config& settings, Model& model, bool dynamic);

}  // namespace partita::fem

#pragma once
// Fields between non-matching interfaces (docs/mapping.md). The scheme keeps every field on the
// points of the participant that writes it: it is measured, accelerated and stored there. A
// MappedLink stands in front of the reader's Link and maps each field it reads from the
// writer's points to the reader's own as the Step leaves (coupler/mapping/), so neither the
// scheme nor the participants know that a mapping happens.
//
// The mappings are computed once, on the interface points as declared (the reference
// configuration: both sides declare material points of the same surface, so the map between
// them does not change as it moves), and applied in every coupling iteration.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coupler/config/case_spec.hpp"
#include "coupler/mapping/mapping.hpp"
#include "coupler/scheme/link.hpp"

namespace partita::coupler {

// One participant's declared interface mesh (its Hello's mesh of the case's name).
struct InterfaceMesh {
  int dim = 1;
  std::vector<double> coords;  // point-major
  int cell_vertices = 0;       // 0, 2 (segments) or 3 (triangles)
  std::vector<std::uint32_t> cells;
  std::size_t points() const { return coords.size() / static_cast<std::size_t>(dim); }
  // Same dimension and the same points in the same order, to kSamePointsTolerance of the
  // coordinates' size: |x_i - y_i| <= 1e-10 max(1, max |x_i|) for every coordinate.
  bool same_points(const InterfaceMesh& other) const;
};
inline constexpr double kSamePointsTolerance = 1e-10;

// Why the points of `a` (participant `a_name`) and `b` are not the same points, for an error
// message: dimensions, counts, or (counts equal) the point that differs most, by how much and
// the tolerance; "" when same_points().
std::string point_mismatch(const InterfaceMesh& a, const std::string& a_name,
                           const InterfaceMesh& b, const std::string& b_name);

// reader participant -> field -> mapping from the writer's points to the reader's.
using MappingPlan = std::map<std::string, std::map<std::string, std::shared_ptr<const mapping::Mapping>>>;

// The mappings the case asks for. An exchange with `mapping` gets one (even between identical
// points); an exchange without it needs identical points, else a ConfigError names the
// exchange, both point counts and the keys that fix it. Errors of the mapping itself (a
// projection onto a mesh without cells, coincident points for an RBF) are ConfigErrors that name
// the exchange and the participants.
MappingPlan plan_mappings(const CaseSpec& spec, const std::map<std::string, InterfaceMesh>& meshes);

class MappedLink final : public Link {
 public:
  MappedLink(Link& inner, std::map<std::string, std::shared_ptr<const mapping::Mapping>> maps)
      : inner_(inner), maps_(std::move(maps)) {}
  // Maps every field of the Step that has a mapping, then posts it.
  void post(const wire::Step& step) override;
  wire::Advance collect() override { return inner_.collect(); }
  double apply_seconds() const { return apply_seconds_; }  // wall time in Mapping::apply
  std::uint64_t applications() const { return applications_; }

 private:
  Link& inner_;
  std::map<std::string, std::shared_ptr<const mapping::Mapping>> maps_;
  wire::Step mapped_;
  double apply_seconds_ = 0.0;
  std::uint64_t applications_ = 0;
};

}  // namespace partita::coupler

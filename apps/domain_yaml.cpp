// solver.domain and solver.max_removed_fraction (apps/domain_yaml.h).
#include "apps/domain_yaml.h"

#include <sstream>

namespace app::yaml_detail {

void readSolverDomain(MapReader& r, SolverSpec& s, Problems& problems) {
  s.maxRemovedFraction =
      r.quantity("max_removed_fraction", dim::kDimensionless, Range{0.0, 1.0, false, false}, s.maxRemovedFraction);
  const YamlNode* n = r.map("domain", false);
  if (n == nullptr) return;
  MapReader dr(*n, "solver.domain", problems);
  const std::optional<dem::Vec3> lo = dr.vec3("min", dim::kLength, true);
  const std::optional<dem::Vec3> hi = dr.vec3("max", dim::kLength, true);
  dr.finish();
  if (!lo || !hi) return;
  s.domainRef = SourceRef{n->file, n->line, "solver.domain"};
  bool ok = true;
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if ((*lo)[a] < (*hi)[a]) continue;
    std::ostringstream rule;
    rule << "min[" << a << "] = " << (*lo)[a] << " m: must be < max[" << a << "] = " << (*hi)[a]
         << " m (the box must have a length along " << axis[a] << ")";
    problems.addValue(*n->find("min"), "solver.domain.min", rule.str());
    ok = false;
  }
  if (ok) s.domain = std::make_pair(*lo, *hi);
}

}  // namespace app::yaml_detail

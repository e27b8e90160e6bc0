// The cut's phase keys of `test:` (apps/cut_phases_yaml.h).
#include "apps/cut_phases_yaml.h"

namespace app::yaml_detail {

void readCutPhaseKeys(MapReader& r, const YamlNode& n, const SpecimenSpec& specimen, TestSpec& t, Problems& problems) {
  const std::optional<dem::Vec3> edge = r.vec3("edge", dim::kLength, false);
  const std::optional<double> depth = r.quantity("blade_depth", dim::kLength, kNonNegative, false);
  const std::optional<std::string> end = r.choice("end", {"duration", "full_pass"}, false);
  const std::optional<double> margin = r.quantity("full_pass_margin", dim::kLength, kNonNegative, false);
  if (edge) {
    const YamlNode& at = *n.find("edge");
    if (t.kind != TestKind::Cutting)
      problems.addValue(at, "test.edge", "only for test.kind: cutting (the blade edge whose travel splits the cut into phases)");
    else if (specimen.kind != SpecimenKind::Internode)
      problems.addValue(at, "test.edge",
                        "needs an internode specimen (its centre, axis and diameter give the stalk's outline)");
    else {
      // The depth across the stalk is measured along test.direction less its part along the axis.
      const dem::Vec3 axis = specimen.axis.normalized();
      if ((t.direction - t.direction.dot(axis) * axis).norm() < 1e-6)
        problems.addValue(at, "test.edge",
                          "test.direction runs along the specimen's axis: the edge's travel across the stalk is "
                          "measured along test.direction, which must cross the axis");
      else
        t.edge = *edge;
    }
  }
  if (depth) {
    if (!edge) problems.addValue(*n.find("blade_depth"), "test.blade_depth", "only with test.edge (the edge it is measured from)");
    t.bladeDepth = *depth;
  }
  if (end && *end == "full_pass") {
    if (!edge)
      problems.addValue(*n.find("end"), "test.end",
                        "full_pass needs test.edge (the blade edge, in the part's frame)");
    if (!margin && n.find("full_pass_margin") == nullptr)
      problems.addMissing(n, {"full_pass_margin"}, "test.full_pass_margin",
                          "missing required key with test.end: full_pass (how far the blade's full thickness goes "
                          "past the stalk's far side before the run ends)");
    t.endAtFullPass = true;
  }
  if (margin) {
    if (!t.endAtFullPass)
      problems.addValue(*n.find("full_pass_margin"), "test.full_pass_margin", "only with test.end: full_pass");
    t.fullPassMargin = *margin;
  }
}

}  // namespace app::yaml_detail

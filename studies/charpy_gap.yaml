# The Charpy cut (scenarios/charpy_cutting.yaml) with the fixing unit's position written out, so
# that a study can move it by its key path: parts.fixing_unit.position[2] is the unit's shift
# along z from the drawn pose, in which it holds the stalk from 1 mm above the blade's top face
# (meshes/README.md). The base of studies/charpy_speed_gap.yaml.
include: ../scenarios/charpy_cutting.yaml
parts:
  fixing_unit:
    position: [0, 0, 0]

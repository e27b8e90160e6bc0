// The exception of the coupling module: thrown at set-up only (a bad SimulationDef, a body
// that cannot become a wall), never from Simulation::advance.
#pragma once

#include <stdexcept>
#include <string>

namespace coupling {

/// Bad input to the coupling module. The message names the item, the field, the value and the
/// rule, one problem per line, e.g.
/// `parts[1] (body "blade"): wallMaterial = 3: must name one of the 2 world materials (0..1)`.
class CouplingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace coupling

// Exceptions of the machine module: thrown at load time only (bad meshes, bad body
// definitions), never from Machine::step.
#pragma once

#include <stdexcept>
#include <string>

namespace machine {

/// Bad input to the machine module (a body definition, a motion, a joint). The message names
/// the body, the field, the value and the rule, e.g.
/// `body "arm": hinge.axis = (0, 0, 0): must have a non-zero length`.
class MachineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace machine

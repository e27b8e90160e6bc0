// Checkpoint of a dem::World: its whole evolving state as a byte blob, and back into a World
// built from the same WorldDef, so that the restored World steps on bit-identically to the one
// that was saved (docs/dem.md, "Checkpoint"). What the definition fixes (masses, templates,
// wall meshes, bond constants) is rebuilt by the World's constructor and not saved.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "dem/dem.h"

namespace dem {

/// A checkpoint that cannot be restored: not one (wrong magic), another format version, a
/// corrupted or truncated blob, or one of a World with other particles, spheres, walls or
/// bonds. The message says which, with the figures of the blob and of the World.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The evolving state of `world` (particles, spheres, neighbour and wall-candidate lists with
/// their contact history, walls' poses, bonds' states and history, counters, energy
/// accumulators, warnings): a blob with a magic, a format version, the World's counts and a
/// checksum. The thread count and the stage timers are not part of it.
std::vector<uint8_t> saveWorldState(const World& world);

/// Puts the state of `blob` into `world`, which must have been built from the WorldDef of the
/// saved World (its counts are checked; the rest of the definition is the caller's
/// responsibility). Throws CheckpointError and leaves `world` as it was if the blob cannot be
/// restored.
void restoreWorldState(World& world, std::span<const uint8_t> blob);

}  // namespace dem

// The broken bonds' lanes out of the blocks (compactBondLanes, dem/bond_internal.h). A break
// leaves its lane Inactive: the lane kernels still gather, compute and drop it every step (on
// the Charpy cut 238 of 830 lanes by the end). Taking the dead lanes out keeps the blocks full
// of intact bonds.
//
// The later lanes move down IN ORDER (no lane overtakes another), so the bonds keep their
// relative order in the blocks: the scatter adds each particle's bond loads in the same order
// as before, and generalBond takes its hand-overs in the same order, so the forces and torques
// on every particle are the same to the bit whether or not, and whenever, the lanes were
// compacted (BondKernels.CompactedLanesGiveTheSameBits). Only the bond stage's energy sums
// (BondTable -> EnergyTerms::bondElastic, dissipatedBondDamping), which are summed over groups
// of four lanes and per block, regroup and may move in their last digits.
#include <algorithm>

#include "dem/bond_internal.h"

namespace dem {

namespace {

/// Lane `from` of `src` copied into lane `to` of `dst` (every per-lane array of the block).
void copyLane(const BondBlock& src, int from, BondBlock& dst, int to) {
  dst.lane[to] = src.lane[from];
  dst.bond[to] = src.bond[from];
  dst.particleA[to] = src.particleA[from];
  dst.particleB[to] = src.particleB[from];
  for (int r = 0; r < kBondFieldCount; ++r) dst.field[r][to] = src.field[r][from];
  dst.keep[to] = src.keep[from];
  dst.dampingPower[to] = src.dampingPower[from];
}

/// The counts of a block (BondBlock's header) from its lanes, as fillBondBlocks sets them.
void recountBlock(const BondTable& bt, BondBlock& blk) {
  blk.parallelLaneCount = blk.timoshenkoLaneCount = blk.generalCount = blk.offsetCount = 0;
  blk.maxParticle = 0;
  for (int c = 0; c < blk.laneCount; ++c) {
    const BondLane kind = blk.lane[c];
    const bool lanes = kind == BondLane::ParallelLanes || kind == BondLane::TimoshenkoLanes;
    if (kind == BondLane::ParallelLanes) ++blk.parallelLaneCount;
    if (kind == BondLane::TimoshenkoLanes) ++blk.timoshenkoLaneCount;
    if (kind == BondLane::ParallelGeneral || kind == BondLane::TimoshenkoGeneral) ++blk.generalCount;
    const size_t k = static_cast<size_t>(blk.bond[c]);
    if (lanes && (bt.localAttachA[k] != Vec3::Zero() || bt.localAttachB[k] != Vec3::Zero())) ++blk.offsetCount;
    blk.maxParticle = std::max({blk.maxParticle, blk.particleA[c], blk.particleB[c]});
  }
}

}  // namespace

void retireBondLane(BondTable& bt, BondBlock& blk, int lane) {
  if (blk.lane[lane] == BondLane::ParallelLanes) --blk.parallelLaneCount;
  if (blk.lane[lane] == BondLane::TimoshenkoLanes) --blk.timoshenkoLaneCount;
  if (blk.lane[lane] == BondLane::ParallelGeneral || blk.lane[lane] == BondLane::TimoshenkoGeneral) --blk.generalCount;
  blk.lane[lane] = BondLane::Inactive;
  ++bt.inactiveLanes;
}

void compactBondLanes(BondTable& bt) {
  if (!bt.compactLanes || bt.inactiveLanes < kBondCompactionLanes) return;
  const int slots = bt.blocks.empty()
                        ? 0
                        : (static_cast<int>(bt.blocks.size()) - 1) * kBondBlockSize + bt.blocks.back().laneCount;
  const auto blockOf = [&](int slot) -> BondBlock& { return bt.blocks[static_cast<size_t>(slot / kBondBlockSize)]; };
  // The first dead lane: the lanes before it stay where they are.
  int to = 0;
  while (to < slots && blockOf(to).lane[to % kBondBlockSize] != BondLane::Inactive) ++to;
  const int firstChanged = to;
  for (int from = to; from < slots; ++from) {
    const BondBlock& src = blockOf(from);
    const int c = from % kBondBlockSize;
    const size_t k = static_cast<size_t>(src.bond[c]);
    if (src.lane[c] == BondLane::Inactive) {
      bt.slotOfBond[k] = -1;
      continue;
    }
    if (from != to) copyLane(src, c, blockOf(to), to % kBondBlockSize);
    bt.slotOfBond[k] = to;
    ++to;
  }
  // `to` lanes in use: whole blocks, then the last one's part; its lanes past the last bond as
  // at creation (zero), which the kernels compute as padding and drop.
  const size_t blockCount = static_cast<size_t>((to + kBondBlockSize - 1) / kBondBlockSize);
  bt.blocks.resize(blockCount);
  static const BondBlock empty;
  for (size_t b = static_cast<size_t>(firstChanged / kBondBlockSize); b < blockCount; ++b) {
    BondBlock& blk = bt.blocks[b];
    blk.laneCount = std::min(kBondBlockSize, to - static_cast<int>(b) * kBondBlockSize);
    for (int c = blk.laneCount; c < kBondBlockSize; ++c) copyLane(empty, 0, blk, c);
    recountBlock(bt, blk);
  }
  bt.inactiveLanes = 0;
}

}  // namespace dem

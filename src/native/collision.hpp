// The one collision model of primalctl (docs/collision-model.md), used by the environment, the path
// validator and, through `first_refusal`, the expert's checks.
//
// All agents move at once. A move is refused (the agent stays and counts a collision) when
//   1. its target is blocked (obstacle or off the map);
//   2. its target is claimed by another agent (one staying there, or another mover): every mover
//      claiming that cell is refused;
//   3. it swaps cells with another mover: both are refused;
//   4. it belongs to a rotation cycle of three or more movers each entering the cell of the next: all
//      of the cycle are refused.
// Rules 2-4 are applied in rounds until nothing changes, each round judging every agent against the
// state left by the previous round, so refusals propagate along chains of followers and the outcome
// does not depend on agent order. A mover may follow another into the cell it leaves.
//
// With `priority` (index priority for contested cells, in the spirit of POGEMA's "priority" system and of
// PRIMAL's test script, which both move agents one at a time) rule 2 changes for a cell that only movers
// claim: the mover with the lowest index takes it and the others are refused. A cell an agent stays on
// still refuses every mover, and rules 3-4 are unchanged, so the outcome is still a valid joint move under
// the rules above. Unlike one-at-a-time stepping, agents still move at once: a lower-index agent may follow
// a higher-index one into the cell it leaves.
//
// `Rule::sequential` is PRIMAL's test protocol itself (`primal_testing.py`): the agents move one at a time in
// index order, each against the cells as the agents before it left them. A move is refused when its target is
// blocked or held by an agent right now: a later agent may enter a cell an earlier one has just left, an earlier
// agent never enters the cell of a later one, whose move has not happened yet, and of several movers claiming a
// free cell the first takes it. Swaps and rotation cycles cannot arise (the first mover of either finds its
// target held), so every outcome is also a joint move that rules 1-4 allow.
#pragma once

#include <cstdint>
#include <vector>

#include "grid.hpp"

namespace primalctl {

enum class Rule : int { block_both = 0, priority = 1, sequential = 2 };

struct ResolveResult {
    int64_t refused = 0;  // number of refused movers
    int64_t rounds = 0;
};

// cells[n]: current padded cells, updated in place. targets[n]: intended cells (== cells for a stay).
// occ: padded-volume map cell -> agent index + 1 (0 = free) for the current cells, updated in place.
// cnt: padded-volume int32 scratch, all zero on entry and on exit.
// collided[n], moved[n]: outputs (0/1).
ResolveResult resolve_moves(const Grid& g, int64_t n, int64_t* cells, const int64_t* targets, int32_t* occ,
                            int32_t* cnt, uint8_t* collided, uint8_t* moved, Rule rule = Rule::block_both);

}  // namespace primalctl

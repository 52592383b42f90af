// The collision shield: PIBT (priority inheritance with backtracking; Okumura et al., IJCAI 2019 and AIJ 2022)
// run on each agent's preference order over its actions, as CS-PIBT does with a learned policy's
// (Veerapaneni et al., ICAPS 2024), under primalctl's collision model (docs/collision-model.md).
//
// Agents are planned in priority order. An agent takes the first cell of its preferences that nobody has
// reserved for the next step; if another agent stands there and has not been planned yet, that agent is
// planned at once with the first agent's priority (inheritance) and must leave, or the first agent tries its
// next cell (backtracking). An agent that finds no cell stays. Published PIBT allows rotations; this model
// refuses them, so before an agent takes a cell whose occupant is already planned to move, the chain of
// planned moves from that cell is followed, and the cell is skipped when the chain comes back to the agent
// (it would close a rotation cycle). Swaps are skipped as in PIBT. The joint move that results never puts
// two agents in one cell, never swaps and never rotates: the collision model accepts every move of it.
#pragma once

#include <cstdint>

#include "grid.hpp"

namespace primalctl {

struct ShieldStats {
    int64_t calls = 0;      // agents planned (each at most once)
    int64_t rejected = 0;   // candidate cells tried and given up (taken, swap, rotation, failed push)
    int64_t swaps = 0;      // agents that backed away to let another pass (with SwapTables)
    bool valid = true;      // false only with `fixed` moves that no joint move can respect (see below)
};

// PIBT's swap (Okumura, "Engineering LaCAM*", AAMAS 2024; LaCAM3): when agent i's first choice is the cell of an
// agent j that wants to get past i, and pushing j ahead along the corridor would only jam it into a dead end, while
// behind i the corridor branches, i backs away first and pulls j along into its cell, until they reach the branch
// and can pass. Its "clear" case (from Push and Swap, Luna & Bekris 2011): when a neighbour k would follow i into
// its first choice and then have to get past i in the corridor ahead, i backs away at once and pulls k into its
// cell, so that k goes in first. Needs each agent's distances to its goal and the goals.
struct SwapTables {
    const int32_t* dist;   // n x volume, -1 where unreachable
    const int64_t* goals;  // n goal cells
};

// cells[n]: current padded cells. occ: padded volume, cell -> agent + 1 (0 free) for those cells.
// prefs[n * width]: each agent's actions, most preferred first; entries past its last choice are -1.
// order[n]: agents by descending priority (a permutation of 0..n-1).
// reserved: padded-volume int32 scratch, all zero on entry and on exit.
// actions[n]: output, one action per agent (0 where it stays).
// fixed[n] (may be null): cells some agents must move to (-1: free), planned before everyone else, as LaCAM's
// constraints require; when they conflict with each other or leave an agent no cell, the result is not valid.
ShieldStats pibt_shield(const Grid& g, int64_t n, const int64_t* cells, const int32_t* occ, const int64_t* prefs,
                        int64_t width, const int64_t* order, int32_t* reserved, int64_t* actions,
                        const int64_t* fixed = nullptr, const SwapTables* swap = nullptr);

}  // namespace primalctl

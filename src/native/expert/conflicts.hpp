// The conflicts of one joint move under primalctl's collision model (../collision.hpp): a joint move is
// legal exactly when resolve_moves would refuse no agent, that is when no two agents end in one cell
// (a stayer counts as ending in its own cell), no two movers swap cells, and no three or more movers
// form a rotation cycle. Following an agent into the cell it leaves is legal.
//
// Two checkers: `ConflictChecker` judges a complete joint move in O(k) with cell maps (used by rM*'s
// split expansions, any number of agents); `od_conflict` judges the newest assignment of an operator-
// decomposition node against the agents assigned before it by linear scans (small base-case planners).
#pragma once

#include <cstdint>
#include <vector>

#include "colset.hpp"
#include "problem.hpp"

namespace primalctl::expert {

class ConflictChecker {
public:
    explicit ConflictChecker(int64_t volume);
    // Joins every conflicting group of the move from -> to (k agents) into `out` (cleared first).
    // Returns true when the move is illegal.
    bool check(int k, const Enc* from, const Enc* to, ColSet& out);

private:
    std::vector<uint32_t> stamp_;
    std::vector<int32_t> at_, into_;  // cell -> agent standing there / first agent ending there
    std::vector<int32_t> next_, path_;
    std::vector<uint8_t> walk_;
    uint32_t now_ = 0;
};

// from: the joint state of the OD root; to[0..d]: the moves assigned so far, to[d] the newest.
// Returns -1 when agent d's move is compatible with agents 0..d-1, else one agent it conflicts with
// (for a rotation cycle, any cycle member).
int od_conflict(int k, int d, const Enc* from, const Enc* to);

}  // namespace primalctl::expert

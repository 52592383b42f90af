// Guide paths by space utilisation optimisation (SUO: Han and Yu, "Optimizing Space Utilization for More
// Effective Multi-Robot Path Planning", ICRA 2022), as LaCAM3 (Okumura, "Engineering LaCAM*", AAMAS 2024) uses
// them to steer PIBT: every agent gets a path of at most its distance plus `margin` steps that meets the other
// agents' paths as rarely as it can, and PIBT then prefers, on a cell of that path, the path's next move.
//
// Each path is found by a best-first search over cells (no waiting, each cell entered once) that minimises first
// the collisions with the paths already laid (the same cell at the same step, two agents crossing one edge, or a
// path passing over a goal after its agent has arrived there), then the path's length (among equals, the latest
// found first). The agents are planned in
// a random order, pass after pass, each against all the others' latest paths, while the total of collisions
// falls (at least two passes); the paths of the pass with the fewest collisions are kept.
#pragma once

#include <cstdint>
#include <vector>

#include "grid.hpp"

namespace primalctl {

struct GuidePaths {
    std::vector<int64_t> keys;    // agent * volume + cell on the agent's guide path (its goal excluded), ascending
    std::vector<int8_t> actions;  // the action that follows the path from that cell
    int64_t passes = 0;           // passes over the team made
    int64_t collisions = 0;       // of the paths kept
};

// starts, goals: n cells; dist: n x volume distances to the goals (-1: unreachable). At most `max_passes` passes
// (< 0: no bound).
GuidePaths guide_paths(const Grid& g, int64_t n, const int64_t* starts, const int64_t* goals, const int32_t* dist,
                       int64_t margin, uint64_t seed, int64_t max_passes = -1);

// The guide's action for agent i on `cell`, or -1 where the cell is not on its path (binary search of the keys).
inline int guide_action(const int64_t* keys, const int8_t* actions, int64_t size, int64_t key) {
    int64_t lo = 0, hi = size;
    while (lo < hi) {
        const int64_t mid = (lo + hi) / 2;
        if (keys[mid] < key) lo = mid + 1;
        else hi = mid;
    }
    return lo < size && keys[lo] == key ? actions[lo] : -1;
}

}  // namespace primalctl

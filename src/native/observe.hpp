// Batched per-agent observations (paper section 5.1): binary view channels, goal vector, valid actions.
#pragma once

#include <cstdint>
#include <vector>

#include "grid.hpp"

namespace primalctl {

// Precomputed offsets of the first cell of every view row (the last view axis is contiguous).
struct ViewGeometry {
    int64_t radius = 0, side = 0, cells = 0;
    std::vector<int64_t> row_offsets;
    ViewGeometry(const Grid& g, int64_t radius);
};

struct ObserveArgs {
    const int32_t* occ;         // cell -> agent + 1
    const int32_t* goal_owner;  // cell -> agent + 1 whose goal it is
    const int64_t* cells;       // n current cells
    const int64_t* goals;       // n goal cells
    const int64_t* prev;        // n cells of the previous step, or nullptr (no back-move rule)
    int64_t n;
    int64_t channels;           // channels per agent in `view` (>= 4)
    uint8_t* view;              // n x channels x side^ndim, channels 0..3 written
    float* goal_vec;            // n x (ndim + 1): unit direction to goal, Euclidean distance
    uint8_t* valid;             // n x n_actions
    // channel 2: false = every goal cell inside the view (other agents'); true = PRIMAL's "neighbours' goals":
    // the goal of every other agent standing in the view, clamped onto the view border when it lies outside
    bool neighbour_goals = false;
};

void observe(const Grid& g, const ViewGeometry& v, const ObserveArgs& a);

// Rasterises, for every agent i and step k, the cells marks[j, k] of all other agents j inside i's view
// into channel ch0 + k of `view`. Marks < 0 are ignored. scratch: padded-volume int32, zero on entry/exit.
void mark_views(const Grid& g, const ViewGeometry& v, int64_t n, const int64_t* cells, const int64_t* marks,
                int64_t steps, int32_t* scratch, uint8_t* view, int64_t channels, int64_t ch0);

// PRIMAL's blocking label: agent i resting on its goal blocks if some other agent j in its view would see
// its shortest path grow by more than `threshold` steps, or its goal become unreachable, with i in place.
void blocking(const Grid& g, const ViewGeometry& v, const int32_t* occ, int64_t n, const int64_t* cells,
              const int64_t* goals, int64_t threshold, uint8_t* out);

// Heuristic channels (as in DHC and PRIMAL2, not in PRIMAL): for every agent i and every cell c of its view
// from which i's goal is reachable, channel ch0 + a - 1 (a = 1 .. 2*ndim, the move actions) is 1 when the
// move a from c lies on a shortest path to i's goal: dist_i[c + offset(a)] == dist_i[c] - 1. Blocked and
// unreachable cells (dist -1) and the goal itself are 0 in every heuristic channel. dist: n x volume.
void heuristic_views(const Grid& g, const ViewGeometry& v, int64_t n, const int64_t* cells, const int32_t* dist,
                     uint8_t* view, int64_t channels, int64_t ch0);

}  // namespace primalctl

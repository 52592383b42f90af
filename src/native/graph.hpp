// Breadth-first searches on the padded grid: connected components and shortest-path distances.
#pragma once

#include <cstdint>
#include <vector>

#include "grid.hpp"

namespace primalctl {

// Reusable BFS state; stamps avoid clearing the padded-volume arrays between searches.
class BfsWorkspace {
public:
    explicit BfsWorkspace(const Grid& g);
    // Shortest 4/6-connected distance from src to dst, or -1; `extra_blocked` (>= 0) is treated as an obstacle.
    int64_t distance(int64_t src, int64_t dst, int64_t extra_blocked);
    // Distances from src to every cell (-1 where unreachable) into out[volume].
    void distance_map(int64_t src, int32_t* out);

private:
    const Grid& g_;
    std::vector<uint32_t> stamp_;
    std::vector<int32_t> dist_;
    std::vector<int64_t> queue_;
    std::vector<int64_t> offsets_;
    uint32_t current_ = 0;
};

// Distance maps to each of goals[n] into out[n x volume] (-1 where unreachable), computed by `threads` threads
// (>= 1; each map is one thread's, so the maps do not depend on the count). Same values as distance_map.
void goal_distance_maps(const Grid& g, int64_t n, const int64_t* goals, int32_t* out, int threads);

// Labels the free cells by 4- (2D) or 6-connected (3D) component; blocked cells get -1. Returns the count.
int64_t label_components(const Grid& g, int32_t* labels);

}  // namespace primalctl

// The planning problem shared by every (sub-)planner of one ODrM* search: the grid, each agent's goal and
// individual policy (a backward BFS distance map from its goal), and the search budget (time, memory).
//
// A joint state stores one `Enc` per agent: its padded cell shifted left by one, plus a "parked" bit. An
// agent on its goal may park: it then stays there for good and pays nothing from then on. An unparked
// agent pays 1 per step, even on its goal. The goal state is "every agent parked"; so the cost of a plan
// is exactly primalctl's sum of costs (each agent pays until its last arrival).
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "../grid.hpp"

namespace primalctl::expert {

using Enc = int32_t;

inline int64_t enc_cell(Enc e) { return static_cast<int64_t>(e >> 1); }
inline bool enc_parked(Enc e) { return (e & 1) != 0; }
inline Enc make_enc(int64_t cell, bool parked) { return static_cast<Enc>((cell << 1) | (parked ? 1 : 0)); }

enum class Status { ok, no_solution, timeout, memory };

const char* status_name(Status s);

// Time and memory budget of one solve, shared by all planners; expansions are counted here.
class Budget {
public:
    Budget(double time_limit_s, int64_t memory_limit_bytes);
    // Counts one expansion; every 256 expansions checks the clock. False once the budget is spent.
    bool tick();
    // Accounts `bytes` of planner state (negative to release). False once over the memory limit.
    bool charge(int64_t bytes);
    Status failure() const { return failure_; }
    int64_t expansions() const { return expansions_; }
    int64_t memory_used() const { return used_; }

private:
    std::chrono::steady_clock::time_point deadline_;
    int64_t limit_;
    int64_t used_ = 0;
    int64_t expansions_ = 0;
    Status failure_ = Status::ok;
};

class Problem {
public:
    // starts/goals: padded cells, one per agent. Computes one distance map per goal.
    Problem(const Grid& g, const std::vector<int64_t>& starts, const std::vector<int64_t>& goals);

    int num_agents() const { return static_cast<int>(goals_.size()); }
    const Grid& grid() const { return grid_; }
    Enc start(int agent) const { return make_enc(starts_[agent], false); }
    int64_t goal(int agent) const { return goals_[agent]; }
    int64_t memory_bytes() const { return static_cast<int64_t>((dist_.size() + coords_.size()) * sizeof(int32_t)); }

    // The agent's distance map (padded volume; -1 where unreachable).
    const int32_t* dist(int agent) const { return dist_.data() + static_cast<size_t>(agent) * grid_.volume; }
    const std::vector<int64_t>& offsets() const { return offsets_; }
    // A lower bound of the distance between two cells (Manhattan distance of their coordinates).
    // Coordinates come from a per-cell table (no divisions in the hot loops of the walled heuristic).
    int64_t manhattan(int64_t a, int64_t b) const {
        const int32_t* u = coords_.data() + a * 3;
        const int32_t* v = coords_.data() + b * 3;
        const int32_t d0 = u[0] - v[0], d1 = u[1] - v[1], d2 = u[2] - v[2];
        return (d0 < 0 ? -d0 : d0) + (d1 < 0 ? -d1 : d1) + (d2 < 0 ? -d2 : d2);
    }
    // Admissible cost-to-go of one agent: its distance to goal, 0 once parked.
    int32_t h(int agent, Enc e) const {
        return enc_parked(e) ? 0 : dist_[static_cast<size_t>(agent) * grid_.volume + enc_cell(e)];
    }
    // The individual policy: park on the goal, else the first action (in action order) that gets closer.
    Enc policy(int agent, Enc e) const;
    // Every successor of one agent alone: writes up to 2*ndim+2 encodings, returns their number.
    int options(int agent, Enc e, Enc* out) const;

private:
    const Grid& grid_;
    std::vector<int64_t> starts_, goals_;
    std::vector<int64_t> offsets_;  // the moving actions' cell offsets, in action order
    std::vector<int32_t> dist_;     // num_agents x volume
    std::vector<int32_t> coords_;   // volume x 3 padded coordinates (unused axes 0)
};

}  // namespace primalctl::expert

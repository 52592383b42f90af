// One ODrM* solve: builds the problem and the shared context, plans with the planner of all agents and
// returns the joint path as padded cells.
#pragma once

#include <cstdint>
#include <vector>

#include "../grid.hpp"
#include "problem.hpp"

namespace primalctl::expert {

struct SolveResult {
    Status status = Status::no_solution;
    std::vector<int64_t> cells;  // (steps x n) padded cells when solved, t = 0 first
    int64_t steps = 0;           // rows of `cells` (T + 1)
    int64_t cost = 0;            // sum of costs of the plan
    int64_t expansions = 0;
    int64_t memory = 0;          // bytes of planner state accounted at the end
    int64_t planners = 0;        // (sub-)planners created
};

// starts/goals: padded cells. memory_limit < 0: none.
SolveResult solve(const Grid& g, const std::vector<int64_t>& starts, const std::vector<int64_t>& goals,
                  double inflation, double time_limit, int64_t memory_limit);

}  // namespace primalctl::expert

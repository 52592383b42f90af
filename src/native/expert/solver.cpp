#include "solver.hpp"

#include <numeric>

#include "planner.hpp"

namespace primalctl::expert {

namespace {

// Joint path (encodings) -> cells, dropping the trailing rows that only park agents already in place.
void to_cells(const std::vector<Enc>& path, int n, SolveResult& r) {
    int64_t steps = static_cast<int64_t>(path.size()) / (n > 0 ? n : 1);
    if (n == 0) steps = 1;
    auto same_cells = [&](int64_t t) {
        for (int a = 0; a < n; ++a)
            if (enc_cell(path[t * n + a]) != enc_cell(path[(t - 1) * n + a])) return false;
        return true;
    };
    while (steps > 1 && same_cells(steps - 1)) --steps;
    r.steps = steps;
    r.cells.resize(static_cast<size_t>(steps * n));
    for (int64_t i = 0; i < steps * n; ++i) r.cells[i] = enc_cell(path[i]);
}

}  // namespace

SolveResult solve(const Grid& g, const std::vector<int64_t>& starts, const std::vector<int64_t>& goals,
                  double inflation, double time_limit, int64_t memory_limit) {
    SolveResult r;
    Budget budget(time_limit, memory_limit);
    const int n = static_cast<int>(starts.size());
    if (!budget.charge(static_cast<int64_t>(n + 3) * g.volume * static_cast<int64_t>(sizeof(int32_t)))) {
        r.status = budget.failure();
        r.memory = budget.memory_used();
        return r;
    }
    Problem pb(g, starts, goals);
    Context ctx(pb, budget, inflation);
    std::vector<int32_t> all(static_cast<size_t>(n));
    std::iota(all.begin(), all.end(), 0);
    std::vector<Enc> start(static_cast<size_t>(n)), path;
    for (int a = 0; a < n; ++a) start[a] = pb.start(a);
    r.status = ctx.planner(all).plan(start.data(), path, &r.cost);
    if (r.status == Status::ok) to_cells(path, n, r);
    r.expansions = budget.expansions();
    r.memory = budget.memory_used();
    r.planners = static_cast<int64_t>(ctx.planners.size());
    return r;
}

}  // namespace primalctl::expert

#include "collision.hpp"

#include <algorithm>

namespace primalctl {
namespace {

// Marks every mover that lies on a rotation cycle (follow pointer: the mover standing on my target).
bool refuse_cycles(int64_t n, const int64_t* targets, const int32_t* occ, std::vector<uint8_t>& moving,
                   std::vector<uint8_t>& refuse) {
    std::vector<uint8_t> state(static_cast<size_t>(n), 0);  // 0 new, 1 on current walk, 2 finished
    std::vector<int64_t> walk;
    bool any = false;
    for (int64_t s = 0; s < n; ++s) {
        if (!moving[s] || state[s]) continue;
        walk.clear();
        int64_t i = s;
        while (i >= 0 && moving[i] && state[i] == 0) {
            state[i] = 1;
            walk.push_back(i);
            i = static_cast<int64_t>(occ[targets[i]]) - 1;
        }
        if (i >= 0 && moving[i] && state[i] == 1) {  // closed a loop: i .. end of walk is the cycle
            bool in_cycle = false;
            for (int64_t w : walk) {
                if (w == i) in_cycle = true;
                if (in_cycle) { refuse[w] = 1; any = true; }
            }
        }
        for (int64_t w : walk) state[w] = 2;
    }
    return any;
}

// Rule::sequential: one agent at a time, in index order, against the cells as the earlier agents left them.
ResolveResult step_in_order(const Grid& g, int64_t n, int64_t* cells, const int64_t* targets, int32_t* occ,
                            uint8_t* collided, uint8_t* moved) {
    ResolveResult res;
    res.rounds = 1;
    for (int64_t i = 0; i < n; ++i) {
        moved[i] = 0;
        collided[i] = 0;
        const int64_t t = targets[i];
        if (t == cells[i]) continue;
        if (g.blocked[t] || occ[t] != 0) {
            collided[i] = 1;
            res.refused += !g.blocked[t];
            continue;
        }
        occ[cells[i]] = 0;
        occ[t] = static_cast<int32_t>(i + 1);
        cells[i] = t;
        moved[i] = 1;
    }
    return res;
}

}  // namespace

ResolveResult resolve_moves(const Grid& g, int64_t n, int64_t* cells, const int64_t* targets, int32_t* occ,
                            int32_t* cnt, uint8_t* collided, uint8_t* moved, Rule rule) {
    if (rule == Rule::sequential) return step_in_order(g, n, cells, targets, occ, collided, moved);
    const bool priority = rule == Rule::priority;
    ResolveResult res;
    std::vector<uint8_t> moving(static_cast<size_t>(n)), refuse(static_cast<size_t>(n), 0);
    std::vector<int64_t> taken;  // priority: contested cells already given to a lower-index mover this round
    for (int64_t i = 0; i < n; ++i) {
        moved[i] = 0;
        collided[i] = 0;
        moving[i] = targets[i] != cells[i];
        if (moving[i] && g.blocked[targets[i]]) {
            moving[i] = 0;
            collided[i] = 1;
        }
    }
    for (;;) {
        ++res.rounds;
        bool any = false;
        for (int64_t i = 0; i < n; ++i) ++cnt[moving[i] ? targets[i] : cells[i]];
        taken.clear();
        for (int64_t i = 0; i < n; ++i) {
            if (!moving[i]) continue;
            const int64_t t = targets[i];
            const int64_t j = static_cast<int64_t>(occ[t]) - 1;  // who stands on the target now
            bool refused = false;
            if (cnt[t] > 1) {
                // priority: agents are visited in index order, so the first mover claiming a cell nobody
                // stays on takes it
                refused = !priority || (j >= 0 && !moving[j]) ||
                          std::find(taken.begin(), taken.end(), t) != taken.end();
                if (!refused) taken.push_back(t);
            }
            refused = refused || (j >= 0 && moving[j] && targets[j] == cells[i]);  // swap
            if (refused) { refuse[i] = 1; any = true; }
        }
        for (int64_t i = 0; i < n; ++i) --cnt[moving[i] ? targets[i] : cells[i]];
        if (!any) any = refuse_cycles(n, targets, occ, moving, refuse);
        if (!any) break;
        for (int64_t i = 0; i < n; ++i) {
            if (refuse[i]) { moving[i] = 0; collided[i] = 1; refuse[i] = 0; ++res.refused; }
        }
    }
    for (int64_t i = 0; i < n; ++i)
        if (moving[i]) occ[cells[i]] = 0;
    for (int64_t i = 0; i < n; ++i) {
        if (!moving[i]) continue;
        occ[targets[i]] = static_cast<int32_t>(i + 1);
        cells[i] = targets[i];
        moved[i] = 1;
    }
    return res;
}

}  // namespace primalctl

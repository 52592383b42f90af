#include "shield.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace primalctl {
namespace {

class Pibt {
public:
    Pibt(const Grid& g, int64_t n, const int64_t* cells, const int32_t* occ, const int64_t* prefs, int64_t width,
         int32_t* reserved, const SwapTables* swap)
        : g_(g), n_(n), cells_(cells), occ_(occ), prefs_(prefs), width_(width), reserved_(reserved), swap_(swap),
          next_(static_cast<size_t>(n), -1) {}

    // Plans agent i (not planned yet); false when it found no cell and stays.
    bool plan(int64_t i) {
        ++stats.calls;
        const int64_t here = cells_[i];
        int64_t cand[8];
        int64_t m = 0;
        for (int64_t k = 0; k < width_ && m < 8 && prefs_[i * width_ + k] >= 0; ++k) {
            const int64_t a = prefs_[i * width_ + k];  // walls are never candidates: a reversed list (a swap) must
            if (!g_.blocked[here + g_.action_offset(a)]) cand[m++] = a;  // start with the last cell i can take
        }
        const int64_t pulled = swap_ ? swap_partner(i, cand, m) : -1;
        if (pulled >= 0) {  // i backs away, and the agent it would have to pass follows it (see the header)
            std::reverse(cand, cand + m);
            ++stats.swaps;
        }
        for (int64_t k = 0; k < m; ++k) {
            const int64_t v = here + g_.action_offset(cand[k]);
            if (g_.blocked[v] || reserved_[v]) continue;  // a wall, or taken for the next step
            const int64_t j = static_cast<int64_t>(occ_[v]) - 1;  // who stands there now (-1: nobody)
            if (j >= 0 && j != i && next_[j] >= 0 && (next_[j] == here || closes_cycle(j, here))) {
                ++stats.rejected;  // a swap with j, or a rotation through j's planned moves
                continue;
            }
            next_[i] = v;
            reserved_[v] = static_cast<int32_t>(i + 1);
            if (j >= 0 && j != i && next_[j] < 0 && !plan(j)) {  // j must make room; it could not, and stays on v
                next_[i] = -1;
                ++stats.rejected;
                continue;
            }
            if (k == 0 && pulled >= 0 && next_[pulled] < 0 && !reserved_[here] && v != cells_[pulled] &&
                !closes_cycle(i, cells_[pulled])) {
                next_[pulled] = here;
                reserved_[here] = static_cast<int32_t>(pulled + 1);
            }
            return true;
        }
        next_[i] = here;  // stay; overrides a reservation of this cell by the agent that pushed i
        reserved_[here] = static_cast<int32_t>(i + 1);
        return false;
    }

    // Plans agent i onto cell v (a constraint); false when v is not a neighbour or the cell itself, is a wall,
    // is taken, or would make a swap or a rotation with the agents planned so far.
    bool fix(int64_t i, int64_t v) {
        const int64_t here = cells_[i];
        bool adjacent = v == here;
        for (int64_t a = 1; a < g_.n_actions(); ++a) adjacent = adjacent || v == here + g_.action_offset(a);
        if (!adjacent || g_.blocked[v] || reserved_[v] || next_[i] >= 0) return false;
        const int64_t j = static_cast<int64_t>(occ_[v]) - 1;
        if (j >= 0 && j != i && next_[j] >= 0 && (next_[j] == here || closes_cycle(j, here))) return false;
        next_[i] = v;
        reserved_[v] = static_cast<int32_t>(i + 1);
        return true;
    }

    bool planned(int64_t i) const { return next_[i] >= 0; }

    // Actions from the planned cells; clears the scratch map. False when two agents ended on one cell (an agent
    // that found no cell stayed where a constraint had sent another agent).
    bool finish(int64_t n, int64_t* actions) {
        bool valid = true;
        for (int64_t i = 0; i < n; ++i) {
            actions[i] = 0;
            if (next_[i] < 0) {  // only after a failed constraint: nothing planned
                valid = false;
                continue;
            }
            for (int64_t a = 1; a < g_.n_actions(); ++a)
                if (cells_[i] + g_.action_offset(a) == next_[i]) actions[i] = a;
            valid = valid && reserved_[next_[i]] == static_cast<int32_t>(i + 1);
        }
        for (int64_t i = 0; i < n; ++i)
            if (next_[i] >= 0) reserved_[next_[i]] = 0;
        return valid;
    }

    ShieldStats stats;

private:
    int64_t dist(int64_t agent, int64_t cell) const {
        const int32_t d = swap_->dist[agent * g_.volume + cell];
        return d < 0 ? INT64_MAX / 4 : d;
    }

    // A cell nobody will clear: a dead end (one free neighbour) on which its own agent stands at its goal.
    bool settled(int64_t u) const {
        const int64_t a = static_cast<int64_t>(occ_[u]) - 1;
        if (a < 0 || swap_->goals[a] != u) return false;
        int64_t free = 0;
        for (int64_t d = 1; d < g_.n_actions(); ++d) free += !g_.blocked[u + g_.action_offset(d)];
        return free == 1;
    }

    // The cells an agent at `at` could step to, other than `from` and settled dead ends: their count, and one.
    int64_t ways_on(int64_t at, int64_t from, int64_t& one) const {
        int64_t count = 0;
        for (int64_t d = 1; d < g_.n_actions(); ++d) {
            const int64_t u = at + g_.action_offset(d);
            if (g_.blocked[u] || u == from || settled(u)) continue;
            ++count;
            one = u;
        }
        return count;
    }

    // Would pushing `puller` (at vq) on from `pusher` (at vp) jam? The push is followed along the corridor while the
    // pusher keeps getting closer to its goal; a branch on the way (two ways on) lets the puller step aside. True
    // when no branch comes, the puller wants to get past the pusher, and the pusher still wants to go on (or is home).
    bool swap_required(int64_t pusher, int64_t puller, int64_t vp, int64_t vq) const {
        while (dist(pusher, vq) < dist(pusher, vp)) {
            int64_t one = -1;
            const int64_t ways = ways_on(vq, vp, one);
            if (ways >= 2) return false;
            if (ways == 0) break;
            vp = vq;
            vq = one;
        }
        return dist(puller, vp) < dist(puller, vq) && (dist(pusher, vp) == 0 || dist(pusher, vq) < dist(pusher, vp));
    }

    // Is there room to pass behind the agent at vq, backing away from vp: a branch along its corridor?
    bool swap_possible(int64_t vp, int64_t vq) const {
        const int64_t origin = vp;
        for (int64_t steps = 0; steps < g_.volume; ++steps) {
            int64_t one = -1;
            const int64_t ways = ways_on(vq, vp, one);
            if (ways >= 2) return true;
            if (ways == 0) return false;
            vp = vq;
            vq = one;
            if (vq == origin) return false;
        }
        return false;
    }

    // The agent i should pull along instead of pushing (PIBT's swap, as in LaCAM3), when there is room behind i:
    // the one on its first choice, when pushing it would jam; or else (the "clear" case of Push and Swap) a
    // neighbour that would follow i into its first choice and then have to get past it in the corridor ahead:
    // i backs away at once and lets it through. -1 when none.
    int64_t swap_partner(int64_t i, const int64_t* cand, int64_t m) const {
        const int64_t here = cells_[i];
        if (m == 0 || cand[0] == 0) return -1;
        const int64_t first = here + g_.action_offset(cand[0]);
        if (g_.blocked[first]) return -1;
        const int64_t j = static_cast<int64_t>(occ_[first]) - 1;
        if (j >= 0 && next_[j] < 0 && swap_required(i, j, here, first) && swap_possible(first, here)) return j;
        for (int64_t d = 1; d < g_.n_actions(); ++d) {  // the clear case: seen from one step ahead
            const int64_t u = here + g_.action_offset(d);
            const int64_t k = static_cast<int64_t>(occ_[u]) - 1;
            if (g_.blocked[u] || u == first || k < 0) continue;
            if (swap_required(k, i, here, first) && swap_possible(first, here)) return k;
        }
        return -1;
    }

    // Follows planned moves from agent j's cell onwards: j moves to next[j], whoever stands there moves on, ...
    // True when the chain reaches `home` (the cell of the agent about to enter j's cell): a rotation cycle.
    bool closes_cycle(int64_t j, int64_t home) const {
        for (int64_t a = j, steps = 0; steps < n_; ++steps) {
            const int64_t to = next_[a];
            if (to == home) return true;
            if (to == cells_[a]) return false;  // a stays: the chain ends in a stayer
            const int64_t b = static_cast<int64_t>(occ_[to]) - 1;
            if (b < 0 || next_[b] < 0) return false;  // a free cell, or an agent not planned yet
            a = b;
        }
        return false;  // not reached: planned moves never form a cycle
    }

    const Grid& g_;
    int64_t n_;
    const int64_t* cells_;
    const int32_t* occ_;
    const int64_t* prefs_;
    int64_t width_;
    int32_t* reserved_;
    const SwapTables* swap_;
    std::vector<int64_t> next_;  // planned cell per agent (-1: not planned)
};

}  // namespace

ShieldStats pibt_shield(const Grid& g, int64_t n, const int64_t* cells, const int32_t* occ, const int64_t* prefs,
                        int64_t width, const int64_t* order, int32_t* reserved, int64_t* actions,
                        const int64_t* fixed, const SwapTables* swap) {
    Pibt pibt(g, n, cells, occ, prefs, width, reserved, swap);
    bool valid = true;
    if (fixed) {
        for (int64_t k = 0; k < n && valid; ++k) {
            const int64_t i = order[k];
            if (fixed[i] >= 0) valid = pibt.fix(i, fixed[i]);
        }
    }
    for (int64_t k = 0; k < n && valid; ++k) {
        const int64_t i = order[k];
        if (!pibt.planned(i)) pibt.plan(i);
    }
    pibt.stats.valid = pibt.finish(n, actions) && valid;
    return pibt.stats;
}

}  // namespace primalctl

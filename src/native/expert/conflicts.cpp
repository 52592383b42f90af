#include "conflicts.hpp"

#include <algorithm>

namespace primalctl::expert {

ConflictChecker::ConflictChecker(int64_t volume)
    : stamp_(static_cast<size_t>(volume), 0), at_(static_cast<size_t>(volume), -1),
      into_(static_cast<size_t>(volume), -1) {}

bool ConflictChecker::check(int k, const Enc* from, const Enc* to, ColSet& out) {
    out.clear();
    if (++now_ == 0) {  // stamp wrapped: clear once every 2^32 checks
        std::fill(stamp_.begin(), stamp_.end(), 0);
        now_ = 1;
    }
    const uint32_t now = now_;
    auto mark = [&](int64_t cell) {
        if (stamp_[cell] != now) {
            stamp_[cell] = now;
            at_[cell] = -1;
            into_[cell] = -1;
        }
    };
    for (int a = 0; a < k; ++a) {
        mark(enc_cell(from[a]));
        at_[enc_cell(from[a])] = a;
    }
    for (int a = 0; a < k; ++a) {  // vertex conflicts, stayers included
        const int64_t t = enc_cell(to[a]);
        mark(t);
        if (into_[t] >= 0) colset_join(out, k, a, into_[t]);
        else into_[t] = a;
    }
    next_.assign(static_cast<size_t>(k), -1);  // the mover standing on my target, if it moves too
    for (int a = 0; a < k; ++a) {
        const int64_t f = enc_cell(from[a]), t = enc_cell(to[a]);
        if (f == t) continue;
        const int32_t b = at_[t];
        if (b < 0 || enc_cell(to[b]) == enc_cell(from[b])) continue;
        next_[a] = b;
        if (enc_cell(to[b]) == f) colset_join(out, k, a, b);  // swap
    }
    walk_.assign(static_cast<size_t>(k), 0);  // 0 new, 1 on the current walk, 2 done
    std::vector<int32_t>& path = path_;
    for (int s = 0; s < k; ++s) {
        if (walk_[s] || next_[s] < 0) continue;
        path.clear();
        int32_t i = s;
        while (i >= 0 && walk_[i] == 0) {
            walk_[i] = 1;
            path.push_back(i);
            i = next_[i];
        }
        if (i >= 0 && walk_[i] == 1) {  // closed a loop: from i to the end of the path
            bool in = false;
            for (int32_t w : path) {
                if (w == i) in = true;
                if (in) colset_join(out, k, i, w);
            }
        }
        for (int32_t w : path) walk_[w] = 2;
    }
    return !out.empty();
}

int od_conflict(int k, int d, const Enc* from, const Enc* to) {
    const int64_t f = enc_cell(from[d]), t = enc_cell(to[d]);
    for (int j = 0; j < d; ++j) {
        const int64_t tj = enc_cell(to[j]);
        if (tj == t) return j;
        if (f != t && tj == f && enc_cell(from[j]) == t) return j;
    }
    if (f == t) return -1;
    // Rotation: follow "the assigned mover standing on my target" until it returns to d or stops.
    int x = d;
    for (int steps = 0; steps <= d; ++steps) {
        const int64_t tx = enc_cell(to[x]);
        int j = -1;
        for (int i = 0; i < k; ++i)
            if (enc_cell(from[i]) == tx) { j = i; break; }
        if (j == d) return x;
        if (j < 0 || j > d || enc_cell(to[j]) == enc_cell(from[j])) return -1;
        x = j;
    }
    return -1;
}

}  // namespace primalctl::expert

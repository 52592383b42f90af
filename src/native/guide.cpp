#include "guide.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

namespace primalctl {
namespace {

// The laid paths: per cell its (step, agent) entries in ascending step order, and per goal cell the step at which
// its agent's path arrives there (-1: its path is not laid).
class Table {
public:
    Table(const Grid& g, int64_t n, const int64_t* goals)
        : body_(static_cast<size_t>(g.volume)), arrival_(static_cast<size_t>(g.volume), -1),
          owner_(static_cast<size_t>(g.volume), -1), goals_(goals) {
        for (int64_t i = 0; i < n; ++i) owner_[goals[i]] = static_cast<int32_t>(i);
    }

    // Collisions of agent i stepping from `from` (step t) to `to` (step t + 1) with the laid paths.
    int64_t step_cost(int64_t i, int64_t from, int64_t to, int64_t t) const {
        int64_t c = 0;
        for (auto it = first(to, t + 1); it != body_[to].end() && it->first == t + 1; ++it) c += it->second != i;
        if (from != to)
            for (auto it = first(from, t + 1); it != body_[from].end() && it->first == t + 1; ++it)
                if (it->second != i && at(it->second, to, t)) ++c;  // crossing the edge the other way
        const int32_t k = owner_[to];
        if (k >= 0 && k != i && arrival_[to] >= 0 && t + 1 > arrival_[to]) ++c;  // over a goal, its agent there
        return c;
    }

    // Collisions of agent i's whole path with the laid paths (i's own not laid).
    int64_t path_cost(int64_t i, const std::vector<int64_t>& path) const {
        int64_t c = 0;
        for (size_t t = 1; t < path.size(); ++t) c += step_cost(i, path[t - 1], path[t], static_cast<int64_t>(t) - 1);
        const int64_t goal = path.back(), done = static_cast<int64_t>(path.size()) - 1;
        for (auto it = first(goal, done + 1); it != body_[goal].end(); ++it) c += it->second != i;  // passing over it
        return c;
    }

    void lay(int64_t i, const std::vector<int64_t>& path) {
        for (size_t t = 0; t < path.size(); ++t) {
            auto& cell = body_[path[t]];
            const std::pair<int64_t, int64_t> e{static_cast<int64_t>(t), i};
            cell.insert(std::lower_bound(cell.begin(), cell.end(), e), e);
        }
        if (!path.empty() && path.back() == goals_[i]) arrival_[path.back()] = static_cast<int64_t>(path.size()) - 1;
    }

    void lift(int64_t i, const std::vector<int64_t>& path) {
        for (size_t t = 0; t < path.size(); ++t) {
            auto& cell = body_[path[t]];
            const std::pair<int64_t, int64_t> e{static_cast<int64_t>(t), i};
            const auto it = std::lower_bound(cell.begin(), cell.end(), e);
            if (it != cell.end() && *it == e) cell.erase(it);
        }
        if (!path.empty() && path.back() == goals_[i]) arrival_[path.back()] = -1;
    }

private:
    using Entries = std::vector<std::pair<int64_t, int64_t>>;
    Entries::const_iterator first(int64_t cell, int64_t t) const {
        const auto& v = body_[cell];
        return std::lower_bound(v.begin(), v.end(), std::pair<int64_t, int64_t>{t, -1});
    }
    bool at(int64_t j, int64_t cell, int64_t t) const {
        const auto it = std::lower_bound(body_[cell].begin(), body_[cell].end(), std::pair<int64_t, int64_t>{t, j});
        return it != body_[cell].end() && it->first == t && it->second == j;
    }

    std::vector<Entries> body_;
    std::vector<int64_t> arrival_;
    std::vector<int32_t> owner_;
    const int64_t* goals_;
};

}  // namespace

GuidePaths guide_paths(const Grid& g, int64_t n, const int64_t* starts, const int64_t* goals, const int32_t* dist,
                       int64_t margin, uint64_t seed, int64_t max_passes) {
    if (margin < 0) throw std::invalid_argument("the guide paths' margin must be >= 0");
    std::vector<int64_t> offsets(g.n_actions());
    for (int a = 0; a < g.n_actions(); ++a) offsets[a] = g.action_offset(a);
    Table table(g, n, goals);
    std::vector<std::vector<int64_t>> paths(n), best;
    std::vector<int64_t> parent(static_cast<size_t>(g.volume), -2), used;  // -2: not closed
    std::mt19937_64 rng(seed);
    std::vector<int64_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    // The open list: one bucket per (collisions, length estimate), least collisions first, then the least estimate
    // (it takes one of margin + 1 values), each bucket a stack (the latest, deepest entry first). A child's key
    // is never below its parent's (collisions only add up, the distance heuristic is consistent), so the buckets
    // are taken in order.
    struct Item {
        int64_t cell, from, steps;
    };
    std::vector<std::vector<Item>> buckets;
    GuidePaths out;
    int64_t total = 0, last = -1, fewest = -1;
    while ((out.passes < 2 || total < last) && (max_passes < 0 || out.passes < max_passes)) {
        last = out.passes == 0 ? -1 : total;
        std::shuffle(order.begin(), order.end(), rng);
        for (int64_t i : order) {
            const int32_t* d = dist + i * g.volume;
            const int64_t s = starts[i], goal = goals[i];
            if (d[s] < 0) continue;
            const int64_t bound = d[s] + margin;
            if (!paths[i].empty()) {
                table.lift(i, paths[i]);
                total -= table.path_cost(i, paths[i]);
            }
            auto push = [&](int64_t c, int64_t f, const Item& item) {
                const size_t k = static_cast<size_t>(c * (margin + 1) + (f - d[s]));
                if (k >= buckets.size()) buckets.resize(k + 1);
                buckets[k].push_back(item);
            };
            push(0, d[s], {s, -1, 0});
            bool found = false;
            for (size_t k = 0; k < buckets.size() && !found; ++k) {
                const int64_t c = static_cast<int64_t>(k) / (margin + 1);
                while (!buckets[k].empty()) {
                    const Item cur = buckets[k].back();
                    buckets[k].pop_back();
                    if (parent[cur.cell] != -2) continue;
                    parent[cur.cell] = cur.from;
                    used.push_back(cur.cell);
                    if (cur.cell == goal) {
                        found = true;
                        break;
                    }
                    for (size_t a = 1; a < offsets.size(); ++a) {
                        const int64_t next = cur.cell + offsets[a];
                        if (g.blocked[next] || next == s || parent[next] != -2 || d[next] < 0) continue;
                        const int64_t f = cur.steps + 1 + d[next];
                        if (f > bound) continue;
                        push(c + table.step_cost(i, cur.cell, next, cur.steps), f, {next, cur.cell, cur.steps + 1});
                    }
                }
            }
            for (auto& b : buckets) b.clear();
            if (found) {
                std::vector<int64_t> path;
                for (int64_t cell = goal; cell >= 0; cell = parent[cell]) path.push_back(cell);
                std::reverse(path.begin(), path.end());
                paths[i] = std::move(path);
            }
            for (int64_t cell : used) parent[cell] = -2;
            used.clear();
            if (!paths[i].empty()) {
                total += table.path_cost(i, paths[i]);
                table.lay(i, paths[i]);
            }
        }
        ++out.passes;
        if (fewest < 0 || total < fewest) {
            fewest = total;
            best = paths;
        }
        if (total == 0) break;
    }
    out.collisions = fewest < 0 ? 0 : fewest;
    std::vector<std::pair<int64_t, int8_t>> guide;
    for (int64_t i = 0; i < n; ++i)
        for (size_t t = 0; t + 1 < best[i].size(); ++t) {
            const int64_t step = best[i][t + 1] - best[i][t];
            for (size_t a = 1; a < offsets.size(); ++a)
                if (offsets[a] == step) guide.push_back({i * g.volume + best[i][t], static_cast<int8_t>(a)});
        }
    std::sort(guide.begin(), guide.end());
    out.keys.reserve(guide.size());
    out.actions.reserve(guide.size());
    for (const auto& [k, a] : guide) {
        out.keys.push_back(k);
        out.actions.push_back(a);
    }
    return out;
}

}  // namespace primalctl

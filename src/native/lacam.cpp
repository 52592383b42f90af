#include "lacam.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "guide.hpp"
#include "shield.hpp"

namespace primalctl {
namespace {

// planning.shield.distance_preferences: each agent's actions by the distance from their cell to its goal (inf for
// walls and cut-off cells) plus half a uniform draw, nearest first. The draws come agent by agent, action by
// action, as numpy fills an (n, actions) array; equal keys (walls) keep their action order.
class DistanceRanker {
public:
    DistanceRanker(const LacamProblem& p, Pcg64& rng) : g_(*p.grid), n_(p.n), dist_(p.dist), rng_(rng), p_(p) {}

    void rank(const int64_t* cells, int8_t* prefs) {
        const int64_t m = g_.n_actions();
        double key[8];
        int8_t idx[8];
        for (int64_t i = 0; i < n_; ++i) {
            if (i + kAhead < n_)  // the distance maps are large: ask early for the cells an agent further on needs
                for (int64_t a = 0; a < m; ++a)
                    __builtin_prefetch(dist_ + (i + kAhead) * g_.volume + cells[i + kAhead] + g_.action_offset(a));
            for (int64_t a = 0; a < m; ++a) {
                const int32_t d = dist_[i * g_.volume + cells[i] + g_.action_offset(a)];
                const double far = d < 0 ? std::numeric_limits<double>::infinity() : static_cast<double>(d);
                key[a] = far + 0.5 * rng_.next_double();
                idx[a] = static_cast<int8_t>(a);
            }
            for (int64_t a = 1; a < m; ++a)  // insertion sort: stable
                for (int64_t b = a; b > 0 && key[idx[b - 1]] > key[idx[b]]; --b) std::swap(idx[b - 1], idx[b]);
            if (p_.guide_size > 0) {  // the guide path's move first, the others in their order
                const int ga = guide_action(p_.guide_keys, p_.guide_actions, p_.guide_size, i * g_.volume + cells[i]);
                for (int64_t b = 0; ga >= 0 && b < m; ++b)
                    if (idx[b] == ga) {
                        std::rotate(idx, idx + b, idx + b + 1);
                        break;
                    }
            }
            std::copy(idx, idx + m, prefs + i * m);
        }
    }

private:
    static constexpr int64_t kAhead = 8;  // agents between a prefetch and its use
    const Grid& g_;
    int64_t n_;
    const int32_t* dist_;
    Pcg64& rng_;
    const LacamProblem& p_;
};

struct Node {
    int64_t parent = -1;
    int64_t depth = 0;           // steps from the start along the parent links
    int64_t home = 0;            // agents on their goals
    int64_t same_hash = -1;      // the next configuration with the same hash
    std::vector<int64_t> cells;  // n
    std::vector<double> priority;
    std::vector<int64_t> order;  // agents by descending priority, ties by index
    std::vector<int8_t> prefs;   // n x actions
    std::vector<int64_t> tree;   // constraints, those from `next` on not tried yet
    size_t next = 0;
};

// One constraint of a tree: its parent's, and agent `agent` (the depth-th in priority order) to `cell`.
struct Constraint {
    int64_t parent;
    int64_t depth;
    int64_t agent;
    int64_t cell;
};

// Agent a before agent b: a higher priority, or the same and a lower index.
struct Before {
    const double* priority;
    bool operator()(int64_t a, int64_t b) const {
        return priority[a] > priority[b] || (priority[a] == priority[b] && a < b);
    }
};

class Search {
public:
    Search(const LacamProblem& p, Pcg64& rng)
        : p_(p), g_(*p.grid), n_(p.n), m_(g_.n_actions()), ranker_(p, rng),
          swap_{p.dist, p.goals}, occ_(static_cast<size_t>(g_.volume), 0), reserved_(occ_.size(), 0),
          fixed_(static_cast<size_t>(n_), -1), prefs_(static_cast<size_t>(n_ * m_)), actions_(fixed_.size()),
          placed_(p.start, p.start + n_), drawn_(p.samples > 1 ? static_cast<size_t>(n_ * m_) : 0) {
        constraints_.push_back({-1, 0, -1, -1});  // the root of every tree: no constraint
        for (int64_t i = 0; i < n_; ++i) occ_[placed_[i]] = static_cast<int32_t>(i + 1);
    }

    LacamResult run() {
        using Clock = std::chrono::steady_clock;
        const bool timed = p_.seconds >= 0.0;
        const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(timed ? p_.seconds : 0.0));
        const bool bounded = p_.max_nodes >= 0;
        std::vector<int64_t> cells(static_cast<size_t>(n_));
        const int64_t root = make_node(p_.start, -1);
        remember(root);
        std::vector<int64_t> stack{root};
        int64_t best = root, generated = 1, found = -1, tried = 0;
        bool cut = false;  // a configuration left with constraints untried because of the step limit
        while (!stack.empty() && (!bounded || (generated < p_.max_nodes && tried < p_.steps_per_node * p_.max_nodes))) {
            if (timed && Clock::now() >= deadline) break;
            const int64_t id = stack.back();
            Node& top = nodes_[id];
            if (top.home == n_) {
                found = id;
                break;
            }
            if (top.next == top.tree.size() || top.depth >= p_.max_depth) {
                cut = cut || top.next < top.tree.size();
                stack.pop_back();
                continue;
            }
            const bool valid = successor(top, cells.data());
            ++tried;
            if (!valid) continue;
            const int64_t known = lookup(cells.data());
            if (known >= 0) {  // seen before: search on from there (LaCAM*'s re-insertion)
                stack.push_back(known);
                continue;
            }
            const int64_t child = make_node(cells.data(), id);
            remember(child);
            ++generated;
            stack.push_back(child);
            if (nodes_[child].home > nodes_[best].home) best = child;
        }
        LacamResult r = result(found >= 0 ? found : best, found >= 0, generated);
        r.exhausted = found < 0 && stack.empty() && !cut;
        return r;
    }

private:
    int64_t make_node(const int64_t* cells, int64_t parent) {
        nodes_.emplace_back();
        Node& v = nodes_.back();
        v.parent = parent;
        v.depth = parent < 0 ? 0 : nodes_[parent].depth + 1;
        v.cells.assign(cells, cells + n_);
        v.prefs.resize(static_cast<size_t>(n_ * m_));
        ranker_.rank(cells, v.prefs.data());
        const double* before = parent < 0 ? p_.priority : nodes_[parent].priority.data();
        v.priority.resize(static_cast<size_t>(n_));
        for (int64_t i = 0; i < n_; ++i) {
            const bool home = cells[i] == p_.goals[i];
            v.priority[i] = home ? p_.base[i] : before[i] + 1.0;
            v.home += home;
        }
        v.order = parent < 0 ? first_order(v.priority) : next_order(nodes_[parent], v);
        v.tree.push_back(0);
        return static_cast<int64_t>(nodes_.size()) - 1;
    }

    // numpy's stable argsort of -priority: agents by descending priority, ties by index. That is a total order, so
    // any way of sorting gives it; from a parent's order, the agents still off their goals (each 1 up) keep theirs
    // and so do those that stay home (back to their bases), leaving only the agents just home to sort afresh.
    std::vector<int64_t> first_order(const std::vector<double>& priority) const {
        std::vector<int64_t> order(static_cast<size_t>(n_));
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), Before{priority.data()});
        return order;
    }

    std::vector<int64_t> next_order(const Node& parent, const Node& v) {
        const Before earlier{v.priority.data()};
        away_.clear();
        stayed_.clear();
        arrived_.clear();
        for (const int64_t i : parent.order) {
            if (v.cells[i] != p_.goals[i]) away_.push_back(i);
            else (parent.cells[i] == p_.goals[i] ? stayed_ : arrived_).push_back(i);
        }
        insertion_sort(away_, earlier);  // sorted already, but for priorities that one addition of 1 made equal
        insertion_sort(stayed_, earlier);
        std::sort(arrived_.begin(), arrived_.end(), earlier);
        home_.resize(stayed_.size() + arrived_.size());
        std::merge(stayed_.begin(), stayed_.end(), arrived_.begin(), arrived_.end(), home_.begin(), earlier);
        std::vector<int64_t> order(static_cast<size_t>(n_));
        std::merge(away_.begin(), away_.end(), home_.begin(), home_.end(), order.begin(), earlier);
        return order;
    }

    // Insertion sort: linear on a sorted list.
    static void insertion_sort(std::vector<int64_t>& list, Before less) {
        for (size_t k = 1; k < list.size(); ++k)
            for (size_t j = k; j > 0 && less(list[j], list[j - 1]); --j) std::swap(list[j], list[j - 1]);
    }

    // The configuration PIBT reaches from `top` under its next constraint into `out` (false: that constraint admits
    // none); grows `top`'s constraint tree by one level below it first.
    bool successor(Node& top, int64_t* out) {
        const int64_t c = top.tree[top.next++];
        const int64_t depth = constraints_[c].depth;
        if (depth < n_) {  // the next agent in priority order, to each cell it would take, in its order
            const int64_t agent = top.order[depth];
            for (int64_t k = 0; k < m_; ++k) {
                const int64_t cell = top.cells[agent] + g_.action_offset(top.prefs[agent * m_ + k]);
                if (g_.blocked[cell]) continue;
                constraints_.push_back({c, depth + 1, agent, cell});
                top.tree.push_back(static_cast<int64_t>(constraints_.size()) - 1);
            }
        }
        for (int64_t k = c; constraints_[k].depth > 0; k = constraints_[k].parent)
            fixed_[constraints_[k].agent] = constraints_[k].cell;
        place(top.cells);
        // sample 0 ranks by the configuration's own preferences; each further one by a fresh draw of the ranker's
        // (its ties broken anew), and the valid result of least cost (``successor_cost``) is kept, the first on ties
        bool found = false;
        int64_t best = 0;
        for (int64_t k = 0; k < p_.samples; ++k) {
            if (k == 0) {
                std::copy(top.prefs.begin(), top.prefs.end(), prefs_.begin());
            } else {
                ranker_.rank(top.cells.data(), drawn_.data());
                std::copy(drawn_.begin(), drawn_.end(), prefs_.begin());
            }
            const ShieldStats s = pibt_shield(g_, n_, top.cells.data(), occ_.data(), prefs_.data(), m_,
                                              top.order.data(), reserved_.data(), actions_.data(), fixed_.data(), &swap_);
            if (!s.valid) continue;
            const int64_t cost = p_.samples == 1 ? 0 : successor_cost(top.cells.data());  // one run: no choice
            if (!found || cost < best) {
                found = true;
                best = cost;
                for (int64_t i = 0; i < n_; ++i) out[i] = top.cells[i] + g_.action_offset(actions_[i]);
            }
        }
        for (int64_t k = c; constraints_[k].depth > 0; k = constraints_[k].parent) fixed_[constraints_[k].agent] = -1;
        return found;
    }

    // A successor's cost as LaCAM3's configuration generation scores it: the agents not resting on their goals
    // over the step (the edge's cost) plus the sum of distances to the goals after it (its heuristic).
    int64_t successor_cost(const int64_t* from) const {
        int64_t cost = 0;
        for (int64_t i = 0; i < n_; ++i) {
            const int64_t to = from[i] + g_.action_offset(actions_[i]);
            const int32_t d = p_.dist[i * g_.volume + to];  // -1: a cell cut off from the goal, the dearest
            cost += (from[i] != p_.goals[i] || to != p_.goals[i]) + (d < 0 ? g_.volume : d);
        }
        return cost;
    }

    // The occupancy map (agent + 1 on each agent's cell) moved to `cells`.
    void place(const std::vector<int64_t>& cells) {
        for (int64_t i = 0; i < n_; ++i) occ_[placed_[i]] = 0;
        for (int64_t i = 0; i < n_; ++i) occ_[cells[i]] = static_cast<int32_t>(i + 1);
        placed_ = cells;
    }

    uint64_t hash(const int64_t* cells) const {
        uint64_t h = 1469598103934665603ULL;
        for (int64_t i = 0; i < n_; ++i) h = (h ^ static_cast<uint64_t>(cells[i])) * 1099511628211ULL;
        return h ^ (h >> 29);
    }

    int64_t lookup(const int64_t* cells) const {
        const auto it = index_.find(hash(cells));
        for (int64_t id = it == index_.end() ? -1 : it->second; id >= 0; id = nodes_[id].same_hash)
            if (std::memcmp(nodes_[id].cells.data(), cells, static_cast<size_t>(n_) * sizeof(int64_t)) == 0) return id;
        return -1;
    }

    void remember(int64_t id) {
        auto [it, fresh] = index_.try_emplace(hash(nodes_[id].cells.data()), id);
        if (!fresh) {
            nodes_[id].same_hash = it->second;
            it->second = id;
        }
    }

    LacamResult result(int64_t end, bool solved, int64_t generated) const {
        std::vector<int64_t> path;
        for (int64_t id = end; id >= 0; id = nodes_[id].parent) path.push_back(id);
        LacamResult r;
        r.solved = solved;
        r.nodes = generated;
        r.steps = static_cast<int64_t>(path.size()) - 1;
        r.plan.reserve(path.size() * static_cast<size_t>(n_));
        for (auto it = path.rbegin(); it != path.rend(); ++it)
            r.plan.insert(r.plan.end(), nodes_[*it].cells.begin(), nodes_[*it].cells.end());
        return r;
    }

    const LacamProblem& p_;
    const Grid& g_;
    int64_t n_, m_;
    DistanceRanker ranker_;
    SwapTables swap_;
    std::deque<Node> nodes_;  // a deque: references stay valid as it grows
    std::vector<Constraint> constraints_;
    std::unordered_map<uint64_t, int64_t> index_;  // configuration hash -> the last node with it
    std::vector<int32_t> occ_, reserved_;
    std::vector<int64_t> fixed_, prefs_, actions_, placed_;
    std::vector<int64_t> away_, stayed_, arrived_, home_;  // next_order's lists
    std::vector<int8_t> drawn_;  // a further sample's preferences
};

}  // namespace

LacamResult lacam_search(const LacamProblem& p, Pcg64& rng) { return Search(p, rng).run(); }

}  // namespace primalctl

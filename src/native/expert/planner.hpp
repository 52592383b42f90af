// One (sub-)planner of recursive M* with operator decomposition (ODrM*), over a fixed set of agents.
//
// A planner searches the joint space of its agents with A* ranked by g + w*h. At a vertex whose collision
// set is one group holding all its agents it expands with operator decomposition (one agent's move at a
// time, through intermediate nodes). Otherwise every group of the collision set asks the sub-planner of
// exactly those agents (shared cache in the Context, keyed by global agent ids) for its next step, and
// the agents outside every group follow their individual policies. A conflicting successor adds its
// conflict to the collision set and back-propagates it to every predecessor (each vertex's
// back-propagation set), re-opening them. Found paths are cached as forward pointers with the exact
// remaining cost, so later queries from any vertex on a cached path answer at once.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <queue>
#include <unordered_map>
#include <vector>

#include "colset.hpp"
#include "conflicts.hpp"
#include "problem.hpp"
#include "state_table.hpp"

namespace primalctl::expert {

struct Context;

class Planner {
public:
    Planner(Context& ctx, std::vector<int32_t> agents);

    int size() const { return k_; }
    int32_t vertex_count() const { return table_.size(); }
    // Counters for profiling: expansions (vertices and intermediates), searches, failed searches.
    int64_t expansions = 0, searches = 0, failed = 0, failed_exp = 0, inter_exp = 0;
    const std::vector<int32_t>& agents() const { return agents_; }
    // The next joint state of this planner's agents after `state` along its cached path (searching for
    // one when there is none yet); `out` gets k encodings.
    Status step(const Enc* state, Enc* out);
    // The whole cached path from `state` to the goal (states appended to `path`) and its cost.
    Status plan(const Enc* state, std::vector<Enc>& path, int64_t* cost);

private:
    struct Vertex {
        int32_t g = 0, h = 0, parent = -1;
        uint32_t search = 0, version = 0;
        int32_t fwd = -1, ctg = 0;  // cached path: next vertex and its remaining cost
        bool goal = false, dead = false;
        ColSet col;                 // collision set (persists across searches)
        std::vector<int32_t> back;  // back-propagation set of the current search
    };
    struct Inter {  // an operator-decomposition node: agents [0, depth) have moved
        int32_t root, root_g, depth, g, h;
        uint32_t pmask;  // parked agents of the root (see hval)
    };
    struct Entry {
        double f;
        int32_t h;
        uint32_t seq;
        int32_t id;  // >= 0: vertex; < 0: intermediate ~id
        uint32_t version;
        bool operator<(const Entry& o) const {  // priority_queue pops the largest: invert
            if (f != o.f) return f > o.f;
            if (h != o.h) return h > o.h;
            return seq < o.seq;
        }
    };

    int32_t vertex(const Enc* s);
    // Parked agents never move again, so they are walls for the others. In planners of at most
    // kMaskAgents agents the heuristic of an unparked agent is its distance to goal around the cells of
    // the planner's parked agents (`mask`, bit i for local agent i), -1 when walled off (no plan exists
    // from such a state: pruned); the individual policies follow that distance. Admissible and consistent
    // (parking only adds walls). In split expansions, walls that the mover of an agent (its policy or its
    // group's sub-planner) did not know and that raise its distance are a conflict (see expand_split).
    // The walled distance equals the plain one unless a wall can lie on a shortest path (Manhattan test);
    // otherwise it is a point A* search, cached per (cell, mask, agent).
    static constexpr int kMaskAgents = 24;
    uint32_t parked_mask(const Enc* s) const;
    int32_t hval(int a, uint32_t mask, Enc e) { return enc_parked(e) ? 0 : walled(a, mask, enc_cell(e)); }
    int32_t walled(int a, uint32_t mask, int64_t cell);
    // The individual policy of local agent a around the walls of `mask`.
    Enc policy(int a, uint32_t mask, Enc e);
    // The agents of `mask` (a minimal subset, found greedily) that keep local agent a at distance `d` from
    // its goal at cell `cell` (d < 0: walled off).
    uint32_t walls_of(int a, uint32_t mask, int64_t cell, int32_t d);
    void touch(int32_t v);
    void push(int32_t v);
    void push_inter(const Inter& in, const Enc* partial);
    Status search(int32_t start);
    void reset_open();
    void cache_path(int32_t u);

    Status expand(int32_t v);
    Status expand_split(int32_t v);
    void od_extend(const Inter& in, const Enc* partial);
    void add_successor(int32_t v, const Enc* next, int32_t g_new);
    void add_conflict(int32_t v, const ColSet& phi);
    void backprop(int32_t to, int32_t from);
    void grow_col(int32_t v, const ColSet& src);
    void inherit_col(int32_t v, int32_t u);

    Context& ctx_;
    const Problem& pb_;
    std::vector<int32_t> agents_;  // global ids, ascending
    int k_;
    StateTable table_;
    std::vector<Vertex> verts_;
    std::priority_queue<Entry> open_;
    std::vector<Inter> inters_;
    std::vector<Enc> inter_states_;
    uint32_t search_ = 0, seq_ = 0;
    int64_t transient_bytes_ = 0;  // open list and intermediates of the current search
    std::vector<std::pair<int32_t, int32_t>> work_;  // back-propagation worklist
    std::unordered_map<uint64_t, int32_t> walled_cache_;  // (cell << 29 | mask << 5 | a) -> distance
    std::vector<Enc> buf_from_, buf_next_, split_next_, od_from_, od_buf_;  // scratch (no self-recursion)
    std::vector<Enc> split_in_, split_out_;
    std::vector<int32_t> split_ids_, split_members_, split_bounds_;
    ColSet split_col_, split_phi_, backprop_src_;
};

// Everything one solve shares: the problem, the budget, the inflation and the cache of sub-planners.
struct Context {
    Context(const Problem& problem, Budget& budget_, double inflation);
    Planner& planner(const std::vector<int32_t>& global_ids);
    // Distance of global agent `agent` from `cell` to its goal with the cells walls[0..n) blocked too
    // (-1: unreachable); an A* search guided by the plain distance.
    int32_t walled_distance(int32_t agent, const int64_t* walls, int n, int64_t cell);

    const Problem& pb;
    Budget& budget;
    double w;
    ConflictChecker checker;
    std::map<std::vector<int32_t>, std::unique_ptr<Planner>> planners;  // owns them (ordered)
    struct IdsHash {
        size_t operator()(const std::vector<int32_t>& ids) const;
    };
    std::unordered_map<std::vector<int32_t>, Planner*, IdsHash> index;  // fast lookup of the same planners
    std::vector<uint32_t> seen_, wall_;  // walled_distance scratch: stamps per cell
    std::vector<int32_t> best_;
    std::vector<std::pair<int64_t, int64_t>> heap_;
    uint32_t stamp_ = 0;
};

}  // namespace primalctl::expert

// Successor generation of a planner: rM*'s split expansion (sub-planners + individual policies) and
// operator decomposition in the base case.
#include <algorithm>

#include "planner.hpp"

namespace primalctl::expert {

Status Planner::expand(int32_t v) {
    if (colset_full(verts_[v].col, k_)) {
        const Inter root{v, verts_[v].g, 0, verts_[v].g, verts_[v].h, parked_mask(table_.state(v))};
        std::copy_n(table_.state(v), k_, buf_next_.begin());
        od_extend(root, buf_next_.data());
        return ctx_.budget.failure();
    }
    return expand_split(v);
}

Status Planner::expand_split(int32_t v) {
    std::vector<Enc>& from = buf_from_;
    std::vector<Enc>& next = split_next_;
    from.assign(table_.state(v), table_.state(v) + k_);
    next = from;
    ColSet& col = split_col_;  // a copy: add_conflict below grows verts_[v].col
    col = verts_[v].col;
    const uint32_t mask_v = parked_mask(from.data());
    for (int a = 0; a < k_; ++a)
        if (col.empty() || col[a] < 0) next[a] = policy(a, mask_v, from[a]);
    std::vector<int32_t>& ids = split_ids_;
    std::vector<Enc>& sub_in = split_in_;
    std::vector<Enc>& sub_out = split_out_;
    colset_groups(col, split_members_, split_bounds_);
    for (size_t g = 0; g + 1 < split_bounds_.size(); ++g) {
        const int32_t* group = split_members_.data() + split_bounds_[g];
        const size_t n = static_cast<size_t>(split_bounds_[g + 1] - split_bounds_[g]);
        ids.clear();
        sub_in.clear();
        for (size_t i = 0; i < n; ++i) {
            ids.push_back(agents_[group[i]]);
            sub_in.push_back(from[group[i]]);
        }
        sub_out.resize(n);
        const Status st = ctx_.planner(ids).step(sub_in.data(), sub_out.data());
        if (st == Status::no_solution) return Status::ok;  // a dead end: no successor
        if (st != Status::ok) return st;
        for (size_t i = 0; i < n; ++i) next[group[i]] = sub_out[i];
    }
    ColSet& phi = split_phi_;
    phi.clear();
    if (ctx_.checker.check(k_, from.data(), next.data(), phi)) {
        add_conflict(v, phi);
        return ctx_.budget.failure();
    }
    // Parked agents are walls. Whoever moved an agent here knew only some of them: a policy move the
    // walls of v, a group's sub-planner the walls of its own group. When the walls it did not know raise
    // the agent's distance to goal (or wall it off), the agent and a minimal set of parked agents causing
    // that form a conflict and join the collision set, as a later collision with them would. That keeps
    // f from rising along the policies and sub-planner paths for a reason no collision set records
    // (which M*'s optimality needs). The set holds an agent the mover did not know, so the collision set
    // grows.
    const uint32_t mask_u = parked_mask(next.data());
    if (mask_u != 0) {
        uint32_t group_mask[32] = {};
        if (!col.empty())
            for (int a = 0; a < k_; ++a)
                if (col[a] >= 0) group_mask[col[a]] |= 1u << a;
        for (int a = 0; a < k_; ++a) {
            if (enc_parked(next[a])) continue;
            const uint32_t known = (!col.empty() && col[a] >= 0) ? (mask_u & group_mask[col[a]]) : mask_v;
            if ((mask_u & ~known & ~(1u << a)) == 0) continue;
            const int64_t x = enc_cell(next[a]);
            const int32_t du = walled(a, mask_u, x);
            if (du >= 0 && du == walled(a, known, x)) continue;
            const uint32_t walls = walls_of(a, mask_u, x, du);
            for (int b = 0; b < k_; ++b)
                if (walls & (1u << b)) colset_join(phi, k_, a, b);
        }
        if (!phi.empty()) {
            add_conflict(v, phi);
            return ctx_.budget.failure();
        }
    }
    int32_t cost = 0;
    for (int a = 0; a < k_; ++a) cost += enc_parked(next[a]) ? 0 : 1;
    add_successor(v, next.data(), verts_[v].g + cost);
    return ctx_.budget.failure();
}

void Planner::od_extend(const Inter& in, const Enc* partial) {
    const Problem& pb = ctx_.pb;
    const int d = in.depth;
    const int agent = agents_[d];
    std::vector<Enc>& from = od_from_;
    std::vector<Enc>& buf = od_buf_;
    from.assign(table_.state(in.root), table_.state(in.root) + k_);
    buf.assign(partial, partial + k_);
    Enc opts[8];
    const int n = pb.options(agent, from[d], opts);
    const int32_t h_old = hval(d, in.pmask, from[d]);
    for (int i = 0; i < n; ++i) {
        buf[d] = opts[i];
        if (od_conflict(k_, d, from.data(), buf.data()) >= 0) continue;
        const int32_t g = in.g + (enc_parked(opts[i]) ? 0 : 1);
        if (d + 1 == k_) {
            add_successor(in.root, buf.data(), g);
        } else {
            const int32_t h_new = hval(d, in.pmask, opts[i]);
            if (h_new < 0) continue;  // walled off by the root's parked agents: no plan this way
            const Inter child{in.root, in.root_g, d + 1, g, in.h - h_old + h_new, in.pmask};
            push_inter(child, buf.data());
        }
    }
}

// A new vertex starts with the collision set of the vertex that generated it (unless that set is the
// full base case): its groups then keep following their sub-planners' cached paths instead of falling
// back to the individual policies and rediscovering the same conflicts. A larger collision set only adds
// successors, so optimality and completeness are kept.
void Planner::inherit_col(int32_t v, int32_t u) {
    const ColSet& c = verts_[v].col;
    if (c.empty() || colset_full(c, k_)) return;
    verts_[u].col = c;
    ctx_.budget.charge(static_cast<int64_t>(k_ * sizeof(int32_t)));
}

void Planner::add_successor(int32_t v, const Enc* next, int32_t g_new) {
    const int32_t before = table_.size();
    const int32_t u = vertex(next);
    if (u == before) inherit_col(v, u);
    touch(u);
    auto& back = verts_[u].back;
    if (std::find(back.begin(), back.end(), v) == back.end()) {
        back.push_back(v);
        ctx_.budget.charge(static_cast<int64_t>(sizeof(int32_t)));
    }
    // A dead successor (no plan from it) still hands its collision set back: that is how its
    // predecessors learn which agents must branch to avoid it.
    if (!verts_[u].col.empty()) backprop(v, u);
    if (!verts_[u].dead && g_new < verts_[u].g) {
        verts_[u].g = g_new;
        verts_[u].parent = v;
        push(u);
    }
}

}  // namespace primalctl::expert

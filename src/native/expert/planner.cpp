#include "planner.hpp"

#include <algorithm>
#include <climits>

namespace primalctl::expert {

namespace {
constexpr int64_t kEntryBytes = sizeof(std::pair<double, int64_t>) + 16;
}

Context::Context(const Problem& problem, Budget& budget_, double inflation)
    : pb(problem), budget(budget_), w(inflation), checker(problem.grid().volume) {}

size_t Context::IdsHash::operator()(const std::vector<int32_t>& ids) const {
    uint64_t h = 0x9E3779B97F4A7C15ULL ^ ids.size();
    for (int32_t x : ids) {
        h ^= static_cast<uint32_t>(x);
        h *= 0xFF51AFD7ED558CCDULL;
        h ^= h >> 32;
    }
    return static_cast<size_t>(h);
}

Planner& Context::planner(const std::vector<int32_t>& global_ids) {
    auto it = index.find(global_ids);
    if (it != index.end()) return *it->second;
    budget.charge(static_cast<int64_t>(sizeof(Planner) + 128 + global_ids.size() * 8));
    auto made = std::make_unique<Planner>(*this, global_ids);
    Planner& ref = *made;
    planners.emplace(global_ids, std::move(made));
    index.emplace(global_ids, &ref);
    return ref;
}

int32_t Context::walled_distance(int32_t agent, const int64_t* walls, int n, int64_t cell) {
    const Grid& g = pb.grid();
    if (seen_.empty()) {
        seen_.assign(static_cast<size_t>(g.volume), 0);
        wall_.assign(static_cast<size_t>(g.volume), 0);
        best_.assign(static_cast<size_t>(g.volume), 0);
        budget.charge(g.volume * 12);
    }
    if (++stamp_ == 0) {
        std::fill(seen_.begin(), seen_.end(), 0);
        std::fill(wall_.begin(), wall_.end(), 0);
        stamp_ = 1;
    }
    const uint32_t now = stamp_;
    for (int i = 0; i < n; ++i) wall_[walls[i]] = now;
    if (wall_[cell] == now) return -1;
    const int32_t* d = pb.dist(agent);
    const int64_t goal = pb.goal(agent);
    // Min-heap on (f, -g) packed in one key; f = g + plain distance (consistent).
    auto key = [](int64_t f, int64_t gv) { return (f << 32) | (0xFFFFFFFFLL - gv); };
    auto cmp = [](const std::pair<int64_t, int64_t>& x, const std::pair<int64_t, int64_t>& y) { return x.first > y.first; };
    heap_.clear();
    seen_[cell] = now;
    best_[cell] = 0;
    heap_.emplace_back(key(d[cell], 0), cell);
    while (!heap_.empty()) {
        std::pop_heap(heap_.begin(), heap_.end(), cmp);
        const auto [k, c] = heap_.back();
        heap_.pop_back();
        const int64_t gc = 0xFFFFFFFFLL - (k & 0xFFFFFFFFLL);
        if (gc != best_[c]) continue;
        if (c == goal) return static_cast<int32_t>(gc);
        for (int64_t off : pb.offsets()) {
            const int64_t t = c + off;
            if (g.blocked[t] || wall_[t] == now) continue;
            if (seen_[t] == now && best_[t] <= gc + 1) continue;
            seen_[t] = now;
            best_[t] = static_cast<int32_t>(gc + 1);
            heap_.emplace_back(key(gc + 1 + d[t], gc + 1), t);
            std::push_heap(heap_.begin(), heap_.end(), cmp);
        }
    }
    return -1;
}

Planner::Planner(Context& ctx, std::vector<int32_t> agents)
    : ctx_(ctx), pb_(ctx.pb), agents_(std::move(agents)), k_(static_cast<int>(agents_.size())), table_(k_) {
    buf_from_.resize(k_);
    buf_next_.resize(k_);
}

uint32_t Planner::parked_mask(const Enc* s) const {
    if (k_ > kMaskAgents) return 0;
    uint32_t m = 0;
    for (int a = 0; a < k_; ++a)
        if (enc_parked(s[a])) m |= 1u << a;
    return m;
}

int32_t Planner::walled(int a, uint32_t mask, int64_t cell) {
    const int32_t* d = pb_.dist(agents_[a]);
    const int32_t base = d[cell];
    mask &= ~(1u << a);
    if (mask == 0 || base < 0) return base;
    bool relevant = false;  // can a wall lie on a shortest path from cell? (d_x(w) >= Manhattan)
    for (uint32_t m = mask; m != 0 && !relevant; m &= m - 1) {
        const int64_t w = pb_.goal(agents_[__builtin_ctz(m)]);
        relevant = d[w] >= 0 && pb_.manhattan(cell, w) + d[w] <= base;
    }
    if (!relevant) return base;
    const uint64_t key = (static_cast<uint64_t>(cell) << 29) | (static_cast<uint64_t>(mask) << 5) |
                         static_cast<uint64_t>(a);  // cell < 2^30, mask < 2^24, a < 32
    auto it = walled_cache_.find(key);
    if (it != walled_cache_.end()) return it->second;
    int64_t walls[32];
    int n = 0;
    for (uint32_t m = mask; m != 0; m &= m - 1) walls[n++] = pb_.goal(agents_[__builtin_ctz(m)]);
    const int32_t r = ctx_.walled_distance(agents_[a], walls, n, cell);
    walled_cache_.emplace(key, r);
    ctx_.budget.charge(48);
    return r;
}

Enc Planner::policy(int a, uint32_t mask, Enc e) {
    if ((mask & ~(1u << a)) == 0 || enc_parked(e)) return pb_.policy(agents_[a], e);
    const int64_t c = enc_cell(e);
    if (c == pb_.goal(agents_[a])) return make_enc(c, true);
    const int32_t here = walled(a, mask, c);
    if (here <= 0) return e;
    const int32_t* d = pb_.dist(agents_[a]);
    for (int64_t off : pb_.offsets()) {
        const int64_t t = c + off;
        // Walls only raise distances (or wall off: -1), so only a cell with a plain distance of at most
        // here - 1 can have a walled distance of exactly here - 1.
        if (pb_.grid().blocked[t] || d[t] < 0 || d[t] > here - 1) continue;
        if (walled(a, mask, t) == here - 1) return make_enc(t, false);
    }
    return e;
}

uint32_t Planner::walls_of(int a, uint32_t mask, int64_t cell, int32_t d) {
    mask &= ~(1u << a);
    for (int b = 0; b < k_; ++b) {
        const uint32_t without = mask & ~(1u << b);
        if (without == mask) continue;
        const int32_t dw = walled(a, without, cell);
        if (d < 0 ? dw < 0 : dw == d) mask = without;
    }
    return mask;
}

int32_t Planner::vertex(const Enc* s) {
    bool added = false;
    const int32_t id = table_.intern(s, &added);
    if (!added) return id;
    Vertex v;
    v.goal = true;
    const uint32_t mask = parked_mask(s);
    for (int a = 0; a < k_; ++a) {
        const int32_t h = hval(a, mask, s[a]);
        if (h < 0) v.dead = true;  // walled off from its goal by parked agents
        else v.h += h;
        v.goal = v.goal && enc_parked(s[a]);
    }
    verts_.push_back(std::move(v));
    ctx_.budget.charge(table_.bytes_per_state() + static_cast<int64_t>(sizeof(Vertex)));
    return id;
}

void Planner::touch(int32_t v) {
    Vertex& x = verts_[v];
    if (x.search == search_) return;
    x.search = search_;
    x.g = INT32_MAX;
    x.parent = -1;
    x.back.clear();
}

void Planner::push(int32_t v) {
    Vertex& x = verts_[v];
    ++x.version;
    const double f = x.fwd >= 0 ? x.g + static_cast<double>(x.ctg) : x.g + ctx_.w * x.h;
    open_.push(Entry{f, x.fwd >= 0 ? x.ctg : x.h, seq_++, v, x.version});
    transient_bytes_ += kEntryBytes;
    ctx_.budget.charge(kEntryBytes);
}

void Planner::push_inter(const Inter& in, const Enc* partial) {
    const int32_t idx = static_cast<int32_t>(inters_.size());
    inters_.push_back(in);
    inter_states_.insert(inter_states_.end(), partial, partial + k_);
    open_.push(Entry{in.g + ctx_.w * in.h, in.h, seq_++, ~idx, 0});
    const int64_t bytes = kEntryBytes + static_cast<int64_t>(sizeof(Inter) + k_ * sizeof(Enc));
    transient_bytes_ += bytes;
    ctx_.budget.charge(bytes);
}

void Planner::reset_open() {
    open_ = std::priority_queue<Entry>();
    inters_.clear();
    inter_states_.clear();
    ctx_.budget.charge(-transient_bytes_);
    transient_bytes_ = 0;
}

Status Planner::search(int32_t start) {
    ++search_;
    ++searches;
    reset_open();
    touch(start);
    verts_[start].g = 0;
    push(start);
    const int64_t exp0 = expansions;
    Budget& budget = ctx_.budget;
    while (!open_.empty()) {
        const Entry e = open_.top();
        open_.pop();
        if (!budget.tick()) break;
        ++expansions;
        if (e.id >= 0) {
            const Vertex& v = verts_[e.id];
            if (v.version != e.version || v.dead) continue;
            if (v.goal || v.fwd >= 0) {
                cache_path(e.id);
                reset_open();
                return Status::ok;
            }
            if (expand(e.id) != Status::ok) break;
        } else {
            ++inter_exp;
            const Inter in = inters_[~e.id];
            if (verts_[in.root].g != in.root_g) continue;  // the root was reached more cheaply since
            std::copy_n(inter_states_.begin() + static_cast<size_t>(~e.id) * k_, k_, buf_next_.begin());
            od_extend(in, buf_next_.data());
        }
        if (budget.failure() != Status::ok) break;
    }
    reset_open();
    if (budget.failure() != Status::ok) return budget.failure();
    verts_[start].dead = true;
    ++failed; failed_exp += expansions - exp0;
    return Status::no_solution;
}

void Planner::cache_path(int32_t u) {
    if (verts_[u].goal) verts_[u].ctg = 0;
    for (int32_t x = u; verts_[x].parent >= 0;) {
        const int32_t p = verts_[x].parent;
        verts_[p].fwd = x;
        verts_[p].ctg = verts_[x].ctg + verts_[x].g - verts_[p].g;
        x = p;
    }
}

Status Planner::step(const Enc* state, Enc* out) {
    const int32_t v = vertex(state);
    if (verts_[v].goal) {
        std::copy_n(state, k_, out);
        return Status::ok;
    }
    if (verts_[v].fwd < 0) {
        if (verts_[v].dead) return Status::no_solution;
        const Status st = search(v);
        if (st != Status::ok) return st;
    }
    std::copy_n(table_.state(verts_[v].fwd), k_, out);
    return Status::ok;
}

Status Planner::plan(const Enc* state, std::vector<Enc>& path, int64_t* cost) {
    int32_t v = vertex(state);
    if (!verts_[v].goal && verts_[v].fwd < 0) {
        const Status st = verts_[v].dead ? Status::no_solution : search(v);
        if (st != Status::ok) return st;
    }
    *cost = verts_[v].ctg;
    for (; v >= 0; v = verts_[v].fwd) path.insert(path.end(), table_.state(v), table_.state(v) + k_);
    return Status::ok;
}

void Planner::grow_col(int32_t v, const ColSet& src) {
    const bool fresh = verts_[v].col.empty();
    if (!colset_merge(verts_[v].col, src, k_)) return;
    if (fresh) ctx_.budget.charge(static_cast<int64_t>(k_ * sizeof(int32_t)));
    push(v);
    for (int32_t p : verts_[v].back) work_.emplace_back(p, v);
}

void Planner::add_conflict(int32_t v, const ColSet& phi) {
    work_.clear();
    grow_col(v, phi);
    while (!work_.empty()) {
        const auto [to, from] = work_.back();
        work_.pop_back();
        if (to != from) grow_col(to, verts_[from].col);
    }
}

void Planner::backprop(int32_t to, int32_t from) {
    if (colset_subset(verts_[from].col, verts_[to].col)) return;
    backprop_src_ = verts_[from].col;  // a copy: add_conflict may grow verts_[from].col too
    add_conflict(to, backprop_src_);
}

}  // namespace primalctl::expert

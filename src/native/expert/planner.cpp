#include "planner.hpp"

#include <algorithm>
#include <climits>

namespace primalctl::expert {

namespace {
constexpr int64_t kEntryBytes = sizeof(std::pair<double, int64_t>) + 16;
}

Context::Context(const Problem& problem, Budget& budget_, double inflation)
    : pb(problem), budget(budget_), w(inflation), checker(problem.grid().volume) {}

Planner& Context::planner(const std::vector<int32_t>& global_ids) {
    auto it = planners.find(global_ids);
    if (it != planners.end()) return *it->second;
    budget.charge(static_cast<int64_t>(sizeof(Planner) + 64 + global_ids.size() * 4));
    auto made = std::make_unique<Planner>(*this, global_ids);
    Planner& ref = *made;
    planners.emplace(global_ids, std::move(made));
    return ref;
}

const int32_t* Context::parked_map(int32_t agent, const std::vector<int32_t>& parked) {
    std::vector<int32_t> key;
    key.reserve(parked.size() + 1);
    key.push_back(agent);
    key.insert(key.end(), parked.begin(), parked.end());
    auto it = map_index.find(key);
    if (it != map_index.end()) return it->second;
    const int64_t vol = pb.grid().volume;
    std::vector<int64_t> walls;
    for (int32_t p : parked) walls.push_back(pb.goal(p));
    std::vector<int32_t> m(static_cast<size_t>(vol));
    pb.distance_map_avoiding(agent, walls.data(), static_cast<int>(walls.size()), m.data());
    const int32_t* base = pb.dist(agent);
    const int32_t* out = base;
    if (!std::equal(m.begin(), m.end(), base)) {
        budget.charge(vol * static_cast<int64_t>(sizeof(int32_t)));
        out = walled_maps.emplace(key, std::move(m)).first->second.data();
    }
    budget.charge(static_cast<int64_t>(64 + key.size() * sizeof(int32_t)));
    map_index.emplace(std::move(key), out);
    return out;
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

const int32_t* Planner::hmap(int a, uint32_t mask) {
    mask &= ~(1u << a);
    if (mask == 0) return ctx_.pb.dist(agents_[a]);
    const uint32_t key = (mask << 4) | static_cast<uint32_t>(a);
    const int32_t** slot;
    if (k_ <= kFlatMaskAgents) {
        if (hmaps_.empty()) {
            hmaps_.assign(static_cast<size_t>(1) << (k_ + 4), nullptr);
            ctx_.budget.charge(static_cast<int64_t>(hmaps_.size() * sizeof(const int32_t*)));
        }
        slot = &hmaps_[key];
    } else {
        auto it = hmaps_big_.find(key);
        if (it == hmaps_big_.end()) {
            it = hmaps_big_.emplace(key, nullptr).first;
            ctx_.budget.charge(32);
        }
        slot = &it->second;
    }
    if (*slot == nullptr) {
        std::vector<int32_t> parked;
        for (int b = 0; b < k_; ++b)
            if (mask & (1u << b)) parked.push_back(agents_[b]);
        *slot = ctx_.parked_map(agents_[a], parked);
    }
    return *slot;
}

uint32_t Planner::walls_of(int a, uint32_t mask, int64_t cell, int32_t d) {
    mask &= ~(1u << a);
    for (int b = 0; b < k_; ++b) {
        const uint32_t without = mask & ~(1u << b);
        if (without == mask) continue;
        const int32_t dw = hmap(a, without)[cell];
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
    const ColSet src = verts_[from].col;
    add_conflict(to, src);
}

}  // namespace primalctl::expert

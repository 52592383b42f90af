#include "problem.hpp"

#include "../graph.hpp"

namespace primalctl::expert {

const char* status_name(Status s) {
    switch (s) {
        case Status::ok: return "solved";
        case Status::no_solution: return "no_solution";
        case Status::timeout: return "timeout";
        case Status::memory: return "memory";
    }
    return "unknown";
}

Budget::Budget(double time_limit_s, int64_t memory_limit_bytes) : limit_(memory_limit_bytes) {
    auto span = std::chrono::duration<double>(time_limit_s);
    deadline_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(span);
}

bool Budget::tick() {
    if (failure_ != Status::ok) return false;
    if ((++expansions_ & 255) == 0 && std::chrono::steady_clock::now() >= deadline_) failure_ = Status::timeout;
    return failure_ == Status::ok;
}

bool Budget::charge(int64_t bytes) {
    used_ += bytes;
    if (limit_ >= 0 && used_ > limit_ && failure_ == Status::ok) failure_ = Status::memory;
    return failure_ == Status::ok;
}

Problem::Problem(const Grid& g, const std::vector<int64_t>& starts, const std::vector<int64_t>& goals)
    : grid_(g), starts_(starts), goals_(goals) {
    for (int64_t a = 1; a < g.n_actions(); ++a) offsets_.push_back(g.action_offset(a));
    coords_.assign(static_cast<size_t>(g.volume) * 3, 0);
    for (int64_t c = 0; c < g.volume; ++c)
        for (int x = 0; x < g.ndim; ++x) coords_[c * 3 + x] = static_cast<int32_t>(g.coord(c, x));
    dist_.resize(goals.size() * static_cast<size_t>(g.volume));
    BfsWorkspace ws(g);
    for (size_t i = 0; i < goals.size(); ++i) ws.distance_map(goals[i], dist_.data() + i * g.volume);
}

Enc Problem::policy(int agent, Enc e) const {
    if (enc_parked(e)) return e;
    const int64_t c = enc_cell(e);
    if (c == goals_[agent]) return make_enc(c, true);
    const int32_t* d = dist(agent);
    for (int64_t off : offsets_)
        if (d[c + off] == d[c] - 1) return make_enc(c + off, false);
    return e;  // unreachable goal: cannot happen for validated worlds
}

int Problem::options(int agent, Enc e, Enc* out) const {
    if (enc_parked(e)) {
        out[0] = e;
        return 1;
    }
    // Park first (free), then the policy move, then the other moves, then waiting: cheap options first.
    const int64_t c = enc_cell(e);
    const Enc pol = policy(agent, e);
    int n = 0;
    if (c == goals_[agent]) out[n++] = pol;
    else if (pol != e) out[n++] = pol;
    for (int64_t off : offsets_) {
        const Enc t = make_enc(c + off, false);
        if (!grid_.blocked[c + off] && t != pol) out[n++] = t;
    }
    out[n++] = e;
    return n;
}

}  // namespace primalctl::expert

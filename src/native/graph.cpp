#include "graph.hpp"

namespace primalctl {

BfsWorkspace::BfsWorkspace(const Grid& g)
    : g_(g), stamp_(static_cast<size_t>(g.volume), 0), dist_(static_cast<size_t>(g.volume), 0) {
    queue_.reserve(1024);
    for (int64_t a = 1; a < g.n_actions(); ++a) offsets_.push_back(g.action_offset(a));
}

int64_t BfsWorkspace::distance(int64_t src, int64_t dst, int64_t extra_blocked) {
    if (src == dst) return 0;
    if (g_.blocked[src] || g_.blocked[dst] || dst == extra_blocked || src == extra_blocked) return -1;
    ++current_;
    queue_.clear();
    queue_.push_back(src);
    stamp_[src] = current_;
    dist_[src] = 0;
    for (size_t head = 0; head < queue_.size(); ++head) {
        const int64_t c = queue_[head];
        for (int64_t off : offsets_) {
            const int64_t t = c + off;
            if (g_.blocked[t] || stamp_[t] == current_ || t == extra_blocked) continue;
            stamp_[t] = current_;
            dist_[t] = dist_[c] + 1;
            if (t == dst) return dist_[t];
            queue_.push_back(t);
        }
    }
    return -1;
}

void BfsWorkspace::distance_map(int64_t src, int32_t* out) {
    for (int64_t c = 0; c < g_.volume; ++c) out[c] = -1;
    if (g_.blocked[src]) return;
    queue_.clear();
    queue_.push_back(src);
    out[src] = 0;
    for (size_t head = 0; head < queue_.size(); ++head) {
        const int64_t c = queue_[head];
        for (int64_t off : offsets_) {
            const int64_t t = c + off;
            if (g_.blocked[t] || out[t] >= 0) continue;
            out[t] = out[c] + 1;
            queue_.push_back(t);
        }
    }
}

int64_t label_components(const Grid& g, int32_t* labels) {
    std::vector<int64_t> offsets, queue;
    for (int64_t a = 1; a < g.n_actions(); ++a) offsets.push_back(g.action_offset(a));
    for (int64_t c = 0; c < g.volume; ++c) labels[c] = g.blocked[c] ? -1 : -2;  // -2: unvisited free
    int32_t next = 0;
    for (int64_t s = 0; s < g.volume; ++s) {
        if (labels[s] != -2) continue;
        queue.clear();
        queue.push_back(s);
        labels[s] = next;
        for (size_t head = 0; head < queue.size(); ++head) {
            const int64_t c = queue[head];
            for (int64_t off : offsets) {
                const int64_t t = c + off;
                if (labels[t] != -2) continue;
                labels[t] = next;
                queue.push_back(t);
            }
        }
        ++next;
    }
    return next;
}

}  // namespace primalctl

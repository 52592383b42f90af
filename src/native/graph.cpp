#include "graph.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <functional>
#include <limits>
#include <stdexcept>
#include <thread>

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

namespace {

// Many distance maps on one grid, one after the other. The search runs on a scratch map that stays in cache from
// one goal to the next (the outputs, n x volume, do not) and is copied out once: blocked cells start there as
// visited (kWall), so a neighbour needs one test, free cells as -1; the queue holds 32-bit cells, the moves are
// unrolled per dimension, and the search stops once every cell of the goal's component has its distance.
// A grid whose inside is free (no obstacle, only the padding) needs no search: there the distance is the
// Manhattan (L1) one, which the breadth-first search would find too.
class MapWorker {
public:
    MapWorker(const Grid& g, const std::vector<int32_t>& start, const std::vector<int32_t>& labels,
              const std::vector<int32_t>& sizes)
        : g_(g), start_(start), labels_(labels), sizes_(sizes), work_(start.size()), queue_(start.size()) {}

    void map(int64_t src, int32_t* out) {
        if (g_.blocked[src]) {
            std::fill(out, out + g_.volume, -1);
            return;
        }
        if (open_box()) return manhattan(src, out);
        std::copy(start_.begin(), start_.end(), work_.begin());
        const int64_t reach = sizes_[labels_[src]];
        if (g_.ndim == 2) search<2>(src, reach);
        else search<3>(src, reach);
        for (int64_t c = 0; c < g_.volume; ++c) out[c] = work_[c] == kWall ? -1 : work_[c];
    }

    static constexpr int32_t kWall = std::numeric_limits<int32_t>::max();

private:
    bool open_box() const { return sizes_.size() == 1 && sizes_[0] == inside(); }

    int64_t inside() const {
        int64_t v = 1;
        for (int a = 0; a < g_.ndim; ++a) v *= g_.shape[a] - 2 * g_.pad;
        return v;
    }

    // out[c] = |c - src| summed over the axes inside the box, -1 on the padding (rows run along the last axis).
    void manhattan(int64_t src, int32_t* out) const {
        const int last = g_.ndim - 1;
        const int64_t width = g_.shape[last], p = g_.pad, gx = g_.coord(src, last);
        for (int64_t row = 0; row < g_.volume; row += width) {
            int32_t* o = out + row;
            int64_t across = 0;  // distance along the other axes, -1 when the row is padding
            for (int a = 0; a < last && across >= 0; ++a) {
                const int64_t x = g_.coord(row, a);
                across = (x < p || x >= g_.shape[a] - p) ? -1 : across + std::abs(x - g_.coord(src, a));
            }
            if (across < 0) {
                std::fill(o, o + width, -1);
                continue;
            }
            std::fill(o, o + p, -1);
            for (int64_t x = p; x < width - p; ++x) o[x] = static_cast<int32_t>(across + std::abs(x - gx));
            std::fill(o + width - p, o + width, -1);
        }
    }

    template <int D>
    void search(int64_t src, int64_t reach) {
        int32_t off[2 * D];
        for (int a = 0; a < D; ++a) {
            off[2 * a] = static_cast<int32_t>(g_.stride[a]);
            off[2 * a + 1] = -static_cast<int32_t>(g_.stride[a]);
        }
        int32_t* w = work_.data();
        int32_t* q = queue_.data();
        int64_t tail = 0;
        q[tail++] = static_cast<int32_t>(src);
        w[src] = 0;
        for (int64_t head = 0; head < tail && tail < reach; ++head) {
            const int32_t c = q[head], d = w[c] + 1;
            for (int k = 0; k < 2 * D; ++k) {
                const int32_t t = c + off[k];
                if (w[t] >= 0) continue;  // a wall (kWall) or reached already
                w[t] = d;
                q[tail++] = t;
            }
        }
    }

    const Grid& g_;
    const std::vector<int32_t>& start_;   // kWall on blocked cells, -1 on free ones
    const std::vector<int32_t>& labels_;  // component of each free cell
    const std::vector<int32_t>& sizes_;   // cells of each component
    std::vector<int32_t> work_, queue_;
};

}  // namespace

void goal_distance_maps(const Grid& g, int64_t n, const int64_t* goals, int32_t* out, int threads) {
    if (threads < 1) throw std::invalid_argument("the thread count must be at least 1");
    if (g.volume >= std::numeric_limits<int32_t>::max()) {  // 32-bit cells would overflow: the plain search
        BfsWorkspace ws(g);
        for (int64_t i = 0; i < n; ++i) ws.distance_map(goals[i], out + i * g.volume);
        return;
    }
    std::vector<int32_t> labels(static_cast<size_t>(g.volume)), start(static_cast<size_t>(g.volume));
    std::vector<int32_t> sizes(static_cast<size_t>(label_components(g, labels.data())), 0);
    for (int64_t c = 0; c < g.volume; ++c) {
        start[c] = g.blocked[c] ? MapWorker::kWall : -1;
        if (labels[c] >= 0) ++sizes[labels[c]];
    }
    const int64_t count = std::max<int64_t>(1, std::min<int64_t>(threads, n));
    std::vector<MapWorker> workers;  // built here, so that no thread allocates (or throws)
    for (int64_t k = 0; k < count; ++k) workers.emplace_back(g, start, labels, sizes);
    std::atomic<int64_t> next{0};
    auto run = [&](MapWorker& w) {
        for (int64_t i = next++; i < n; i = next++) w.map(goals[i], out + i * g.volume);
    };
    std::vector<std::thread> pool;
    for (int64_t k = 1; k < count; ++k) pool.emplace_back(run, std::ref(workers[k]));
    run(workers[0]);
    for (auto& t : pool) t.join();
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

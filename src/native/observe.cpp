#include "observe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "graph.hpp"

namespace primalctl {

ViewGeometry::ViewGeometry(const Grid& g, int64_t r) : radius(r), side(2 * r + 1) {
    if (r < 1 || r > g.pad) throw std::invalid_argument("view radius must be between 1 and the grid padding");
    cells = side;
    for (int a = 1; a < g.ndim; ++a) cells *= side;
    if (g.ndim == 2) {
        for (int64_t u = 0; u < side; ++u) row_offsets.push_back((u - r) * g.stride[0] - r);
    } else {
        for (int64_t u = 0; u < side; ++u)
            for (int64_t w = 0; w < side; ++w)
                row_offsets.push_back((u - r) * g.stride[0] + (w - r) * g.stride[1] - r);
    }
}

namespace {

// Index inside the view of the cell at coordinate offset d (per axis) from the centre; -1 when outside.
int64_t view_index(const ViewGeometry& v, int ndim, const int64_t* d) {
    int64_t idx = 0;
    for (int a = 0; a < ndim; ++a) {
        if (d[a] < -v.radius || d[a] > v.radius) return -1;
        idx = idx * v.side + (d[a] + v.radius);
    }
    return idx;
}

void goal_features(const Grid& g, const ViewGeometry& v, int64_t cell, int64_t goal, float* vec, uint8_t* own,
                   uint8_t* others) {
    int64_t d[3] = {0, 0, 0}, m = 0;
    double norm2 = 0.0;
    for (int a = 0; a < g.ndim; ++a) {
        d[a] = g.coord(goal, a) - g.coord(cell, a);
        m = std::max<int64_t>(m, std::llabs(d[a]));
        norm2 += static_cast<double>(d[a] * d[a]);
    }
    double dist = std::sqrt(norm2);
    for (int a = 0; a < g.ndim; ++a) vec[a] = dist > 0 ? static_cast<float>(d[a] / dist) : 0.0f;
    vec[g.ndim] = static_cast<float>(dist);
    if (m <= v.radius) {
        int64_t idx = view_index(v, g.ndim, d);
        own[idx] = 1;
        others[idx] = 0;  // the own goal is not another agent's goal
        return;
    }
    int64_t p[3];  // project onto the view border along the direction to the goal
    for (int a = 0; a < g.ndim; ++a)
        p[a] = static_cast<int64_t>(std::lround(static_cast<double>(d[a]) * v.radius / static_cast<double>(m)));
    own[view_index(v, g.ndim, p)] = 1;
}

// Channel 2 as PRIMAL fills it: for every other agent j in agent i's view (its agents channel), j's goal,
// or, when that lies outside the view, the view cell nearest to it (each axis clamped to the border).
void mark_neighbour_goals(const Grid& g, const ViewGeometry& v, const ObserveArgs& a, int64_t i,
                          const uint8_t* ch_agents, uint8_t* ch_goals) {
    const int64_t c = a.cells[i];
    for (size_t r = 0; r < v.row_offsets.size(); ++r) {
        const int64_t base = c + v.row_offsets[r];
        const int64_t o = static_cast<int64_t>(r) * v.side;
        for (int64_t k = 0; k < v.side; ++k) {
            if (!ch_agents[o + k]) continue;
            const int64_t j = static_cast<int64_t>(a.occ[base + k]) - 1;
            if (j < 0 || j == i) continue;
            int64_t d[3] = {0, 0, 0};
            for (int ax = 0; ax < g.ndim; ++ax)
                d[ax] = std::clamp<int64_t>(g.coord(a.goals[j], ax) - g.coord(c, ax), -v.radius, v.radius);
            ch_goals[view_index(v, g.ndim, d)] = 1;
        }
    }
}

}  // namespace

void observe(const Grid& g, const ViewGeometry& v, const ObserveArgs& a) {
    const int64_t side = v.side, vc = v.cells, na = g.n_actions();
    const int64_t centre = vc / 2;
    for (int64_t i = 0; i < a.n; ++i) {
        const int64_t c = a.cells[i];
        uint8_t* obs = a.view + i * a.channels * vc;
        uint8_t* ch_obst = obs;
        uint8_t* ch_agents = obs + vc;
        uint8_t* ch_goals = obs + 2 * vc;
        uint8_t* ch_own = obs + 3 * vc;
        for (size_t r = 0; r < v.row_offsets.size(); ++r) {
            const int64_t base = c + v.row_offsets[r];
            const int64_t o = static_cast<int64_t>(r) * side;
            std::memcpy(ch_obst + o, g.blocked + base, static_cast<size_t>(side));
            for (int64_t k = 0; k < side; ++k) {
                ch_agents[o + k] = a.occ[base + k] != 0;
                ch_goals[o + k] = !a.neighbour_goals && a.goal_owner[base + k] != 0;
            }
        }
        ch_agents[centre] = 0;
        std::memset(ch_own, 0, static_cast<size_t>(vc));
        goal_features(g, v, c, a.goals[i], a.goal_vec + i * (g.ndim + 1), ch_own, ch_goals);
        if (a.neighbour_goals) mark_neighbour_goals(g, v, a, i, ch_agents, ch_goals);
        uint8_t* valid = a.valid + i * na;
        valid[0] = 1;
        for (int64_t act = 1; act < na; ++act) {
            const int64_t t = c + g.action_offset(act);
            valid[act] = !g.blocked[t] && a.occ[t] == 0 && !(a.prev && a.prev[i] == t);
        }
    }
}

void mark_views(const Grid& g, const ViewGeometry& v, int64_t n, const int64_t* cells, const int64_t* marks,
                int64_t steps, int32_t* scratch, uint8_t* view, int64_t channels, int64_t ch0) {
    const int64_t side = v.side, vc = v.cells;
    for (int64_t k = 0; k < steps; ++k) {
        for (int64_t j = 0; j < n; ++j) {
            const int64_t m = marks[j * steps + k];
            if (m >= 0) ++scratch[m];
        }
        for (int64_t i = 0; i < n; ++i) {
            const int64_t c = cells[i];
            uint8_t* out = view + (i * channels + ch0 + k) * vc;
            for (size_t r = 0; r < v.row_offsets.size(); ++r) {
                const int64_t base = c + v.row_offsets[r];
                for (int64_t q = 0; q < side; ++q) out[r * side + q] = scratch[base + q] != 0;
            }
            const int64_t own = marks[i * steps + k];
            if (own >= 0 && scratch[own] == 1) {  // remove the agent's own mark, if it is the only one there
                int64_t d[3];
                for (int a = 0; a < g.ndim; ++a) d[a] = g.coord(own, a) - g.coord(c, a);
                const int64_t idx = view_index(v, g.ndim, d);
                if (idx >= 0) out[idx] = 0;
            }
        }
        for (int64_t j = 0; j < n; ++j) {
            const int64_t m = marks[j * steps + k];
            if (m >= 0) --scratch[m];
        }
    }
}

void blocking(const Grid& g, const ViewGeometry& v, const int32_t* occ, int64_t n, const int64_t* cells,
              const int64_t* goals, int64_t threshold, uint8_t* out) {
    BfsWorkspace ws(g);
    std::vector<int64_t> base_dist(static_cast<size_t>(n), -2);  // -2: not computed yet
    for (int64_t i = 0; i < n; ++i) {
        out[i] = 0;
        if (cells[i] != goals[i]) continue;
        for (size_t r = 0; r < v.row_offsets.size() && !out[i]; ++r) {
            const int64_t base = cells[i] + v.row_offsets[r];
            for (int64_t q = 0; q < v.side && !out[i]; ++q) {
                const int64_t j = static_cast<int64_t>(occ[base + q]) - 1;
                if (j < 0 || j == i || cells[j] == goals[j]) continue;
                if (base_dist[j] == -2) base_dist[j] = ws.distance(cells[j], goals[j], -1);
                if (base_dist[j] < 0) continue;
                const int64_t with_i = ws.distance(cells[j], goals[j], cells[i]);
                if (with_i < 0 || with_i - base_dist[j] > threshold) out[i] = 1;
            }
        }
    }
}

void heuristic_views(const Grid& g, const ViewGeometry& v, int64_t n, const int64_t* cells, const int32_t* dist,
                     uint8_t* view, int64_t channels, int64_t ch0) {
    const int64_t side = v.side, vc = v.cells, moves = 2 * g.ndim;
    std::vector<int64_t> offs;
    for (int64_t a = 1; a <= moves; ++a) offs.push_back(g.action_offset(a));
    for (int64_t i = 0; i < n; ++i) {
        const int32_t* d = dist + i * g.volume;
        uint8_t* ch = view + (i * channels + ch0) * vc;
        std::memset(ch, 0, static_cast<size_t>(moves * vc));
        for (size_t r = 0; r < v.row_offsets.size(); ++r) {
            const int64_t base = cells[i] + v.row_offsets[r];
            const int64_t o = static_cast<int64_t>(r) * side;
            for (int64_t k = 0; k < side; ++k) {
                const int32_t here = d[base + k];
                if (here <= 0) continue;  // blocked, unreachable, or the goal: a free cell's neighbours are in the grid
                for (int64_t a = 0; a < moves; ++a)
                    ch[a * vc + o + k] = d[base + k + offs[static_cast<size_t>(a)]] == here - 1;
            }
        }
    }
}

}  // namespace primalctl

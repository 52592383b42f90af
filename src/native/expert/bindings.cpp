// Python bindings of the ODrM* expert (functions expert_solve and expert_conflicts of primalctl._native).
// primalctl.expert validates everything first; here only array sizes and cell ranges are checked.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <string>
#include <vector>

#include "conflicts.hpp"
#include "solver.hpp"

namespace nb = nanobind;

namespace primalctl {
namespace {

template <typename T>
using Arr = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

Grid grid_of(const Arr<const uint8_t>& blocked, int64_t pad) {
    size_t shape[3] = {1, 1, 1};
    for (size_t a = 0; a < blocked.ndim() && a < 3; ++a) shape[a] = blocked.shape(a);
    Grid g(blocked.data(), static_cast<int>(blocked.ndim()), shape, pad);
    if (g.volume >= (int64_t{1} << 30)) throw std::invalid_argument("grid too large for the expert (2^30 cells)");
    return g;
}

std::vector<int64_t> cells_of(const Grid& g, const Arr<const int64_t>& a, const char* name) {
    std::vector<int64_t> out(a.data(), a.data() + a.size());
    for (int64_t c : out)
        if (!g.in_padded(c) || g.blocked[c])
            throw std::invalid_argument(std::string(name) + " holds a blocked cell or one outside the grid");
    return out;
}

nb::tuple expert_solve(Arr<const uint8_t> blocked, int64_t pad, Arr<const int64_t> starts, Arr<const int64_t> goals,
                       double inflation, double time_limit, int64_t memory_limit) {
    Grid g = grid_of(blocked, pad);
    std::vector<int64_t> s = cells_of(g, starts, "starts"), t = cells_of(g, goals, "goals");
    if (s.size() != t.size()) throw std::invalid_argument("starts and goals differ in length");
    if (!(inflation >= 1.0)) throw std::invalid_argument("inflation must be at least 1");
    if (!(time_limit > 0.0)) throw std::invalid_argument("time limit must be positive");
    expert::SolveResult r;
    {
        nb::gil_scoped_release release;
        r = expert::solve(g, s, t, inflation, time_limit, memory_limit);
    }
    nb::object paths = nb::none();
    if (r.status == expert::Status::ok) {
        auto* data = new std::vector<int64_t>(std::move(r.cells));
        nb::capsule owner(data, [](void* p) noexcept { delete static_cast<std::vector<int64_t>*>(p); });
        const size_t shape[2] = {static_cast<size_t>(r.steps), s.size()};
        paths = nb::ndarray<nb::numpy, int64_t, nb::ndim<2>>(data->data(), 2, shape, owner).cast();
    }
    return nb::make_tuple(nb::str(expert::status_name(r.status)), paths, r.cost, r.expansions, r.memory,
                          r.planners);
}

// Conflict groups of one joint move (labels: -1 none, else the group's smallest agent index).
nb::list expert_conflicts(Arr<const uint8_t> blocked, int64_t pad, Arr<const int64_t> from, Arr<const int64_t> to) {
    Grid g = grid_of(blocked, pad);
    if (from.size() != to.size()) throw std::invalid_argument("from and to differ in length");
    const int k = static_cast<int>(from.size());
    std::vector<expert::Enc> f(k), t(k);
    for (int a = 0; a < k; ++a) {
        f[a] = expert::make_enc(from.data()[a], false);
        t[a] = expert::make_enc(to.data()[a], false);
    }
    expert::ConflictChecker checker(g.volume);
    expert::ColSet labels;
    checker.check(k, f.data(), t.data(), labels);
    nb::list out;
    for (int a = 0; a < k; ++a) out.append(labels.empty() ? -1 : labels[a]);
    return out;
}

// OD's incremental check, assigning agents 0..k-1 in order: index of the first refused assignment or -1.
int64_t expert_od_conflicts(Arr<const int64_t> from, Arr<const int64_t> to) {
    const int k = static_cast<int>(from.size());
    std::vector<expert::Enc> f(k), t(k);
    for (int a = 0; a < k; ++a) {
        f[a] = expert::make_enc(from.data()[a], false);
        t[a] = expert::make_enc(to.data()[a], false);
    }
    for (int d = 0; d < k; ++d)
        if (expert::od_conflict(k, d, f.data(), t.data()) >= 0) return d;
    return -1;
}

}  // namespace

void bind_expert(nb::module_& m) {
    m.def("expert_solve", &expert_solve, nb::arg("blocked"), nb::arg("pad"), nb::arg("starts"), nb::arg("goals"),
          nb::arg("inflation"), nb::arg("time_limit"), nb::arg("memory_limit"),
          "ODrM* on padded cells: (status, paths (T+1, N) cells or None, cost, expansions, memory, planners).");
    m.def("expert_conflicts", &expert_conflicts, "Conflict-group labels of one joint move (tests).");
    m.def("expert_od_conflicts", &expert_od_conflicts, "First refused OD assignment of one joint move (tests).");
}

}  // namespace primalctl

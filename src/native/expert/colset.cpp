#include "colset.hpp"

namespace primalctl::expert {

void colset_join(ColSet& c, int k, int32_t a, int32_t b) {
    if (c.empty()) c.assign(static_cast<size_t>(k), -1);
    const int32_t la = c[a] >= 0 ? c[a] : a;
    const int32_t lb = c[b] >= 0 ? c[b] : b;
    const int32_t keep = la < lb ? la : lb, drop = la < lb ? lb : la;
    if (keep != drop)
        for (auto& l : c)
            if (l == drop) l = keep;
    c[a] = keep;
    c[b] = keep;
    c[keep] = keep;
}

bool colset_subset(const ColSet& src, const ColSet& dst) {
    if (src.empty()) return true;
    if (dst.empty()) {
        for (int32_t l : src)
            if (l >= 0) return false;
        return true;
    }
    for (size_t a = 0; a < src.size(); ++a) {
        if (src[a] < 0) continue;
        if (dst[a] < 0 || dst[a] != dst[src[a]]) return false;
    }
    return true;
}

bool colset_merge(ColSet& dst, const ColSet& src, int k) {
    if (colset_subset(src, dst)) return false;
    for (size_t a = 0; a < src.size(); ++a)
        if (src[a] >= 0) colset_join(dst, k, static_cast<int32_t>(a), src[a]);
    return true;
}

bool colset_full(const ColSet& c, int k) {
    if (c.empty() || k < 1) return false;
    for (int32_t l : c)
        if (l != 0) return false;
    return true;
}

std::vector<std::vector<int32_t>> colset_groups(const ColSet& c) {
    std::vector<std::vector<int32_t>> groups;
    std::vector<int32_t> slot(c.size(), -1);  // label -> index in groups
    for (size_t a = 0; a < c.size(); ++a) {
        const int32_t l = c[a];
        if (l < 0) continue;
        if (slot[l] < 0) {
            slot[l] = static_cast<int32_t>(groups.size());
            groups.emplace_back();
        }
        groups[slot[l]].push_back(static_cast<int32_t>(a));
    }
    return groups;
}

}  // namespace primalctl::expert

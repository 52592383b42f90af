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
    if (src.empty()) return false;
    if (dst.empty()) {  // the union is src itself (its labels are already canonical)
        for (int32_t l : src)
            if (l >= 0) {
                dst = src;
                return true;
            }
        return false;
    }
    // The subset test: agents before the first that breaks it add nothing to the union below.
    int a0 = 0;
    while (a0 < k && (src[a0] < 0 || (dst[a0] >= 0 && dst[a0] == dst[src[a0]]))) ++a0;
    if (a0 == k) return false;
    // Union-find over the labels (each the smallest member of its group). Linking the larger root below
    // the smaller keeps parent[x] <= x, so one forward pass compresses every path; then one relabelling
    // pass. O(k) in all, and the same result as joining the agents of src one by one.
    thread_local std::vector<int32_t> parent;
    parent.resize(static_cast<size_t>(k));
    for (int a = 0; a < k; ++a) parent[a] = a;
    auto find = [&](int32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (int a = a0; a < k; ++a) {
        if (src[a] < 0) continue;
        const int32_t la = find(dst[a] >= 0 ? dst[a] : a);
        const int32_t lb = find(dst[src[a]] >= 0 ? dst[src[a]] : src[a]);
        if (la < lb) parent[lb] = la;
        else parent[la] = lb;
    }
    for (int x = 0; x < k; ++x) parent[x] = parent[parent[x]];
    for (int a = 0; a < k; ++a) {
        if (dst[a] >= 0) dst[a] = parent[dst[a]];
        else if (src[a] >= 0) dst[a] = parent[a];
    }
    return true;
}

bool colset_full(const ColSet& c, int k) {
    if (c.empty() || k < 1) return false;
    for (int32_t l : c)
        if (l != 0) return false;
    return true;
}

void colset_groups(const ColSet& c, std::vector<int32_t>& members, std::vector<int32_t>& bounds) {
    const size_t k = c.size();
    members.clear();
    bounds.clear();
    if (k == 0) return;
    thread_local std::vector<int32_t> slot;  // label -> start of its group in members, then fill cursor
    slot.assign(k, 0);
    for (size_t a = 0; a < k; ++a)
        if (c[a] >= 0) ++slot[c[a]];
    int32_t total = 0;
    for (size_t l = 0; l < k; ++l) {  // labels ascend with their groups' smallest members
        if (slot[l] == 0) continue;
        bounds.push_back(total);
        const int32_t n = slot[l];
        slot[l] = total;
        total += n;
    }
    bounds.push_back(total);
    members.resize(static_cast<size_t>(total));
    for (size_t a = 0; a < k; ++a)
        if (c[a] >= 0) members[slot[c[a]]++] = static_cast<int32_t>(a);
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

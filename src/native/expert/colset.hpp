// Collision sets of recursive M*: a family of disjoint groups of a planner's agents (local indices).
//
// Stored as one label per agent: -1 when the agent is in no group, else the smallest local index of its
// group. An empty vector is the empty collision set. Labels make merging (union of the groups that
// intersect, the others kept apart) and the subset test O(k), and their order is deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace primalctl::expert {

using ColSet = std::vector<int32_t>;

// Puts agents a and b into one group (a == b: a alone joins the set), merging their groups.
void colset_join(ColSet& c, int k, int32_t a, int32_t b);

// True when every group of `src` lies inside one group of `dst`.
bool colset_subset(const ColSet& src, const ColSet& dst);

// Merges `src` into `dst`; true when `dst` changed.
bool colset_merge(ColSet& dst, const ColSet& src, int k);

// True when `c` is one group holding all k agents (the base case of rM*, searched with OD).
bool colset_full(const ColSet& c, int k);

// The groups of `c` as lists of local indices, ordered by their smallest member.
std::vector<std::vector<int32_t>> colset_groups(const ColSet& c);

// The same groups flattened: group g is members[bounds[g] .. bounds[g+1]) (ascending); no allocation once
// the buffers have grown.
void colset_groups(const ColSet& c, std::vector<int32_t>& members, std::vector<int32_t>& bounds);

}  // namespace primalctl::expert

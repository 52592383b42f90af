// Interned joint states of one planner: an open-addressing hash table over a flat pool of encodings.
// Ids are dense and stable (0, 1, 2, ... in insertion order); nothing depends on hash order.
#pragma once

#include <cstdint>
#include <vector>

#include "problem.hpp"

namespace primalctl::expert {

class StateTable {
public:
    explicit StateTable(int k);
    // The id of state s[0..k), inserting it when new (then *added = true).
    int32_t intern(const Enc* s, bool* added);
    const Enc* state(int32_t id) const { return pool_.data() + static_cast<size_t>(id) * k_; }
    int32_t size() const { return count_; }
    // Bytes held per stored state (pool and slots), for memory accounting.
    int64_t bytes_per_state() const { return static_cast<int64_t>(k_ * sizeof(Enc) + 2 * sizeof(int32_t)); }

private:
    uint64_t hash(const Enc* s) const;
    void grow();

    int k_;
    int32_t count_ = 0;
    std::vector<Enc> pool_;
    std::vector<int32_t> slots_;  // id or -1
};

}  // namespace primalctl::expert

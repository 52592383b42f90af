#include "state_table.hpp"

#include <algorithm>

namespace primalctl::expert {

StateTable::StateTable(int k) : k_(k), slots_(64, -1) {}

uint64_t StateTable::hash(const Enc* s) const {
    uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (int i = 0; i < k_; ++i) {
        h ^= static_cast<uint32_t>(s[i]);
        h *= 0xFF51AFD7ED558CCDULL;
        h ^= h >> 32;
    }
    return h;
}

void StateTable::grow() {
    std::vector<int32_t> slots(slots_.size() * 2, -1);
    const size_t mask = slots.size() - 1;
    for (int32_t id = 0; id < count_; ++id) {
        size_t i = hash(state(id)) & mask;
        while (slots[i] >= 0) i = (i + 1) & mask;
        slots[i] = id;
    }
    slots_.swap(slots);
}

int32_t StateTable::intern(const Enc* s, bool* added) {
    const size_t mask = slots_.size() - 1;
    size_t i = hash(s) & mask;
    while (slots_[i] >= 0) {
        if (std::equal(s, s + k_, state(slots_[i]))) {
            *added = false;
            return slots_[i];
        }
        i = (i + 1) & mask;
    }
    const int32_t id = count_++;
    slots_[i] = id;
    pool_.insert(pool_.end(), s, s + k_);
    *added = true;
    if (static_cast<size_t>(count_) * 2 > slots_.size()) grow();
    return id;
}

}  // namespace primalctl::expert

// Open-addressing tables keyed by space-time states (t * volume + cell, never negative) for the refinement's
// searches (refine.cpp): one slot holds key and value together, so a look-up costs one cache line, not the
// bucket and the node of a std::unordered_map. Linear probing on Fibonacci hashing; at most half full.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace primalctl {

inline size_t fib_slot(int64_t key, int shift) {
    return static_cast<size_t>((static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> shift);
}

// A set of keys, emptied in O(1) between searches (each slot remembers the search that filled it).
class StampSet {
public:
    StampSet() { resize(1024); }

    void clear() {
        if (++stamp_ == 0) {  // wrapped: forget every slot
            for (Slot& s : slots_) s.stamp = 0;
            stamp_ = 1;
        }
        size_ = 0;
    }

    // true if `key` was not in the set (and is now)
    bool insert(int64_t key) {
        if (2 * (size_ + 1) > slots_.size()) grow();
        const size_t mask = slots_.size() - 1;
        for (size_t h = fib_slot(key, shift_);; h = (h + 1) & mask) {
            Slot& s = slots_[h];
            if (s.stamp != stamp_) {
                s = Slot{key, stamp_};
                ++size_;
                return true;
            }
            if (s.key == key) return false;
        }
    }

private:
    struct Slot {
        int64_t key;
        uint32_t stamp;
    };

    void resize(size_t cap) {
        slots_.assign(cap, Slot{0, 0});
        shift_ = 64;
        for (size_t c = cap; c > 1; c >>= 1) --shift_;
        stamp_ = 1;
        size_ = 0;
    }

    void grow() {
        std::vector<int64_t> old;
        for (const Slot& s : slots_)
            if (s.stamp == stamp_) old.push_back(s.key);
        resize(2 * slots_.size());
        for (int64_t k : old) insert(k);
    }

    std::vector<Slot> slots_;
    int shift_ = 64;
    uint32_t stamp_ = 1;
    size_t size_ = 0;
};

// A map from keys to agents (-1: absent), with deletion by backward shift (no tombstones to slow probes down).
class StateMap {
public:
    StateMap() { rehash(1024); }

    void reserve(size_t n) {
        size_t cap = slots_.size();
        while (cap < 2 * n) cap <<= 1;
        if (cap > slots_.size()) rehash(cap);
    }

    int32_t find(int64_t key) const {
        const size_t mask = slots_.size() - 1;
        for (size_t h = fib_slot(key, shift_);; h = (h + 1) & mask) {
            const Slot& s = slots_[h];
            if (s.key == key) return s.value;
            if (s.key < 0) return -1;
        }
    }

    void set(int64_t key, int32_t value) {
        if (2 * (size_ + 1) > slots_.size()) rehash(2 * slots_.size());
        const size_t mask = slots_.size() - 1;
        size_t h = fib_slot(key, shift_);
        for (; slots_[h].key >= 0; h = (h + 1) & mask)
            if (slots_[h].key == key) {
                slots_[h].value = value;
                return;
            }
        slots_[h] = Slot{key, value};
        ++size_;
    }

    void erase(int64_t key) {
        const size_t mask = slots_.size() - 1;
        size_t h = fib_slot(key, shift_);
        for (; slots_[h].key != key; h = (h + 1) & mask)
            if (slots_[h].key < 0) return;
        // pull back every later key of the run whose home slot does not lie after the hole
        for (size_t j = (h + 1) & mask; slots_[j].key >= 0; j = (j + 1) & mask) {
            const size_t home = fib_slot(slots_[j].key, shift_);
            if (((j - home) & mask) >= ((j - h) & mask)) {
                slots_[h] = slots_[j];
                h = j;
            }
        }
        slots_[h].key = -1;
        --size_;
    }

private:
    struct Slot {
        int64_t key;
        int32_t value;
    };

    void rehash(size_t cap) {
        std::vector<Slot> old(cap, Slot{-1, -1});
        old.swap(slots_);
        shift_ = 64;
        for (size_t c = cap; c > 1; c >>= 1) --shift_;
        size_ = 0;
        for (const Slot& s : old)
            if (s.key >= 0) set(s.key, s.value);
    }

    std::vector<Slot> slots_;
    int shift_ = 64;
    size_t size_ = 0;
};

// One bit per key below `limit` (none when that would take more than kMaxBytes): a compact mirror of which
// keys a StateMap holds, so that the look-ups that find nobody, most of a search's, touch a few cache lines
// of bits instead of the map's slots.
class StateBits {
public:
    static constexpr int64_t kMaxBytes = int64_t{1} << 28;

    explicit StateBits(int64_t limit)
        : limit_(limit <= 8 * kMaxBytes ? limit : 0), words_(static_cast<size_t>((limit_ + 63) / 64), 0) {}

    // every key below the limit asked for has its bit (false when the bits were too many to keep)
    bool complete() const { return limit_ > 0; }
    // false: the key is surely absent; true: it may be present (or lies beyond the bits)
    bool maybe(int64_t key) const { return key >= limit_ || (words_[key >> 6] >> (key & 63)) & 1; }
    void set(int64_t key) {
        if (key < limit_) words_[key >> 6] |= uint64_t{1} << (key & 63);
    }
    void clear(int64_t key) {
        if (key < limit_) words_[key >> 6] &= ~(uint64_t{1} << (key & 63));
    }

private:
    int64_t limit_;
    std::vector<uint64_t> words_;
};

}  // namespace primalctl

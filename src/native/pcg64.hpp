// numpy's default bit generator, PCG64 (O'Neill, "PCG: A Family of Simple Fast Space-Efficient Statistically
// Good Algorithms for Random Number Generation", 2014: a 128-bit linear congruential generator with the XSL-RR
// output), and numpy's doubles from it, so that native code draws exactly what `numpy.random.Generator.random`
// draws from the same state (the state and increment of `bit_generator.state`).
#pragma once

#include <cstdint>

namespace primalctl {

__extension__ typedef unsigned __int128 uint128;

struct Pcg64 {
    uint128 state = 0;
    uint128 inc = 0;

    static uint128 join(uint64_t hi, uint64_t lo) { return (static_cast<uint128>(hi) << 64) | lo; }

    // The state advances first; the output is the high and low halves xored, rotated by the top six bits.
    uint64_t next64() {
        static const uint128 mult = join(0x2360ED051FC65DA4ULL, 0x4385DF649FCCF645ULL);
        state = state * mult + inc;
        const uint64_t x = static_cast<uint64_t>(state >> 64) ^ static_cast<uint64_t>(state);
        const unsigned rot = static_cast<unsigned>(state >> 122);
        return (x >> rot) | (x << ((64u - rot) & 63u));
    }

    // A double in [0, 1) from the top 53 bits of one draw.
    double next_double() { return static_cast<double>(next64() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace primalctl

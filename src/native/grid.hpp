// Padded grid geometry shared by every native kernel of primalctl.
//
// The Python side hands over obstacle grids padded with `pad` blocked cells on every side (pad >= 1), so
// a move off the map lands on a blocked cell and needs no bounds check. Cells are flat indices into that
// padded, C-ordered array. 2D grids have ndim 2, 3D grids ndim 3.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace primalctl {

struct Grid {
    int ndim = 0;
    int64_t shape[3] = {1, 1, 1};   // padded shape
    int64_t stride[3] = {0, 0, 0};  // element strides of the padded array
    int64_t volume = 0;
    int64_t pad = 0;
    const uint8_t* blocked = nullptr;  // 1 = obstacle or padding

    Grid() = default;
    Grid(const uint8_t* data, int nd, const size_t* shp, int64_t pad_) : ndim(nd), pad(pad_), blocked(data) {
        if (nd != 2 && nd != 3) throw std::invalid_argument("grid must be 2D or 3D");
        if (pad_ < 1) throw std::invalid_argument("grid padding must be at least 1");
        volume = 1;
        for (int a = nd - 1; a >= 0; --a) {
            shape[a] = static_cast<int64_t>(shp[a]);
            if (shape[a] <= 2 * pad_) throw std::invalid_argument("padded grid is smaller than its padding");
            stride[a] = volume;
            volume *= shape[a];
        }
    }

    int n_actions() const { return 2 * ndim + 1; }

    // Action 0 stays; action 2a+1 moves +1 along array axis a, action 2a+2 moves -1 along it.
    int64_t action_offset(int64_t action) const {
        if (action == 0) return 0;
        int64_t axis = (action - 1) / 2;
        return ((action - 1) % 2 == 0) ? stride[axis] : -stride[axis];
    }

    int64_t coord(int64_t cell, int axis) const { return (cell / stride[axis]) % shape[axis]; }

    bool in_padded(int64_t cell) const { return cell >= 0 && cell < volume; }
};

inline void check_action(int64_t action, int n_actions, int64_t agent) {
    if (action < 0 || action >= n_actions)
        throw std::invalid_argument("action " + std::to_string(action) + " of agent " + std::to_string(agent) +
                                    " is outside 0.." + std::to_string(n_actions - 1));
}

}  // namespace primalctl

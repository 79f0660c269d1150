// Composition of rendered panels: side by side (one video frame, a panel per
// policy) and the film strip (a row per policy, a column per n-th step).
#pragma once

#include <vector>

#include "symx/render/encoder.h"

namespace symx {

// panels of one height, left to right, with a gap of `gap` white pixels
Image SideBySide(const std::vector<const Image*>& panels, int gap = 2);

// rows[r][c] all of one size, laid out as a grid with `gap` white pixels between
Image Grid(const std::vector<std::vector<const Image*>>& rows, int gap = 2);

}  // namespace symx

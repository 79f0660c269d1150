#include "symx/render/film_strip.h"

#include <cstring>

namespace symx {

Image Grid(const std::vector<std::vector<const Image*>>& rows, int gap) {
  Image out;
  if (rows.empty() || rows[0].empty()) return out;
  const int w = rows[0][0]->width, h = rows[0][0]->height;
  const int cols = static_cast<int>(rows[0].size()), n = static_cast<int>(rows.size());
  out.width = cols * w + (cols - 1) * gap;
  out.height = n * h + (n - 1) * gap;
  out.rgb.assign(static_cast<std::size_t>(out.width) * out.height * 3, 255);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < cols && c < static_cast<int>(rows[r].size()); ++c) {
      const Image& p = *rows[r][c];
      for (int y = 0; y < h; ++y) {
        unsigned char* dst = out.rgb.data() + ((static_cast<std::size_t>(r) * (h + gap) + y) * out.width +
                                               static_cast<std::size_t>(c) * (w + gap)) * 3;
        std::memcpy(dst, p.rgb.data() + static_cast<std::size_t>(y) * w * 3, static_cast<std::size_t>(w) * 3);
      }
    }
  }
  return out;
}

Image SideBySide(const std::vector<const Image*>& panels, int gap) { return Grid({panels}, gap); }

}  // namespace symx

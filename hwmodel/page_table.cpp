#include "logpsm/hw/page_table.h"

#include "logpsm/core/error.h"

#include <algorithm>
#include <bit>
#include <string>

namespace logpsm::hw {

PageTable PageTable::for_map(int width, int height, int page_size) {
  if (page_size < 8 || page_size > 16384 || !std::has_single_bit(unsigned(page_size)))
    throw InputError("page table: page size " + std::to_string(page_size) +
                     " texels must be a power of two in [8, 16384]");
  if (width < 1 || height < 1)
    throw InputError("page table: a map of " + std::to_string(width) + " x " +
                     std::to_string(height) + " texels");
  PageTable t;
  t.page_size = page_size;
  t.pages_x = (width + page_size - 1) / page_size;
  t.pages_y = (height + page_size - 1) / page_size;
  t.marked.assign(size_t(t.pages_x) * size_t(t.pages_y), 0);
  return t;
}

uint64_t PageTable::marked_pages() const {
  return uint64_t(std::count(marked.begin(), marked.end(), uint8_t{1}));
}

uint64_t PageTable::marked_texels(int width, int height) const {
  uint64_t texels = 0;
  for (int py = 0; py < pages_y; ++py)
    for (int px = 0; px < pages_x; ++px) {
      if (!page_marked(px, py)) continue;
      const int w = std::min(page_size, width - px * page_size);
      const int h = std::min(page_size, height - py * page_size);
      texels += uint64_t(w) * uint64_t(h);
    }
  return texels;
}

}  // namespace logpsm::hw

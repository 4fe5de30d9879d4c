#pragma once
// A sparse map's page table, as in virtual shadow maps: the map is split into square pages of
// page_size texels, and a marking pass (the lookups the frame will make) marks the pages that
// will be read. A rasterizer given a page table (RasterOptions::pages) bins and traverses only
// the bins of marked pages: texels of marked pages are exactly those of the dense map, the rest
// stay at the clear value, and the counters, the trace and so the memory model see only the
// marked pages (docs/hardware-model.md, "Sparse maps").
#include <cstddef>
#include <cstdint>
#include <vector>

namespace logpsm::hw {

struct PageTable {
  int page_size = 0;  // texels per side (a power of two, at least the bin size); 0: dense
  int pages_x = 0, pages_y = 0;
  std::vector<uint8_t> marked;  // row-major, 1 = marked

  // An unmarked table for a map of width x height texels; InputError unless page_size is a
  // power of two in [8, 16384].
  static PageTable for_map(int width, int height, int page_size);

  bool sparse() const { return page_size > 0; }
  // Marks the page of texel (i, j) (column, row; inside the map).
  void mark_texel(int i, int j) {
    marked[std::size_t(j / page_size) * std::size_t(pages_x) + std::size_t(i / page_size)] = 1;
  }
  void mark_all() { marked.assign(marked.size(), 1); }
  bool page_marked(int px, int py) const {
    return marked[std::size_t(py) * std::size_t(pages_x) + std::size_t(px)] != 0;
  }
  uint64_t pages() const { return uint64_t(pages_x) * uint64_t(pages_y); }
  uint64_t marked_pages() const;
  // The table's own storage: one bit per page, in whole bytes.
  uint64_t table_bytes() const { return (pages() + 7) / 8; }
  // The texels of the marked pages (pages at the map's right and bottom edges are cut to it).
  uint64_t marked_texels(int width, int height) const;
};

}  // namespace logpsm::hw

#pragma once
// Named 64-bit counters with units and descriptions, grouped by unit (ramulator2/gem5 style).
// Units own their counters as plain members and export them here; lib/render/report.cpp and
// apps/hw_command.cpp turn a group tree into JSON.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace logpsm::hw {

struct Counter {
  std::string name;         // "tiles_trivially_accepted"
  std::string unit;         // "tiles", "texels", "lookups", "bytes"
  std::string description;  // one line: what is counted and when
  uint64_t value = 0;
};

struct CounterGroup {
  std::string name;  // "setup", "binner", "traversal", "exp_unit", "depth"
  std::vector<Counter> counters;
  std::vector<CounterGroup> children;

  // Adds every counter of `other` (same shape) to this one: used to merge per-thread copies
  // and per-partition totals.
  void accumulate(const CounterGroup& other);
  // The counter at a dotted path ("traversal.texels_tested"), nullptr if there is none. The
  // pointer lives as long as this group: on a temporary (raster.counters().find(...)) it would
  // dangle, so that overload is deleted; keep the group, or use value().
  const Counter* find(const std::string& path) const&;
  const Counter* find(const std::string& path) const&& = delete;
  // The value at a dotted path; InputError naming the path if there is no such counter.
  uint64_t value(const std::string& path) const;
};

}  // namespace logpsm::hw

#include "logpsm/hw/counters.h"

#include "logpsm/core/error.h"

#include <string_view>

namespace logpsm::hw {

// Matches counters and children by name, so a default-constructed group can accumulate any
// number of groups (per thread, per partition); entries missing here are appended.
void CounterGroup::accumulate(const CounterGroup& other) {
  if (name.empty()) name = other.name;
  for (const Counter& theirs : other.counters) {
    bool merged = false;
    for (Counter& ours : counters) {
      if (ours.name == theirs.name) {
        ours.value += theirs.value;
        merged = true;
        break;
      }
    }
    if (!merged) counters.push_back(theirs);
  }
  for (const CounterGroup& their_child : other.children) {
    bool merged = false;
    for (CounterGroup& our_child : children) {
      if (our_child.name == their_child.name) {
        our_child.accumulate(their_child);
        merged = true;
        break;
      }
    }
    if (!merged) children.push_back(their_child);
  }
}

// "traversal.texels_tested": every component but the last names a child group; the last names a
// counter. The group itself is the root (its own name is not part of the path).
const Counter* CounterGroup::find(const std::string& path) const& {
  const CounterGroup* group = this;
  std::string_view rest = path;
  for (;;) {
    const size_t dot = rest.find('.');
    if (dot == std::string_view::npos) break;
    const std::string_view child_name = rest.substr(0, dot);
    const CounterGroup* next = nullptr;
    for (const CounterGroup& child : group->children) {
      if (child.name == child_name) {
        next = &child;
        break;
      }
    }
    if (next == nullptr) return nullptr;
    group = next;
    rest = rest.substr(dot + 1);
  }
  for (const Counter& counter : group->counters) {
    if (counter.name == rest) return &counter;
  }
  return nullptr;
}

uint64_t CounterGroup::value(const std::string& path) const {
  const Counter* counter = find(path);
  if (counter == nullptr)
    throw InputError("counters: no counter " + path + (name.empty() ? "" : " in " + name));
  return counter->value;
}

}  // namespace logpsm::hw

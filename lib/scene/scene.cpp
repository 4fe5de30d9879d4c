// Scene methods. View and Light methods live in view.cpp.
#include "logpsm/scene/scene.h"

#include <cctype>
#include <string_view>

namespace logpsm {

void Scene::compute_bounds() {
  // Only referenced positions count: loaders may keep vertices no triangle uses.
  bounds = Bounds3{};
  for (const glm::uvec3& t : triangles) {
    for (int k = 0; k < 3; ++k) bounds.extend(Vec3(positions[t[k]]));
  }
}

namespace {

// "mesh 2 primitive 0: mode LINES ignored" -> length of "mesh 2 primitive 0", else 0.
size_t location_length(std::string_view w) {
  const size_t colon = w.find(": ");
  if (colon == std::string_view::npos) return 0;
  const std::string_view where = w.substr(0, colon);
  bool digit = false;
  for (const char c : where) digit = digit || std::isdigit(static_cast<unsigned char>(c));
  for (const char* start : {"mesh ", "node ", "camera ", "light ", "accessor "})
    if (digit && where.rfind(start, 0) == 0) return colon;
  return 0;
}

std::string kind_of(std::string_view text) {
  std::string kind;
  for (size_t i = 0; i < text.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(text[i]))) {
      while (i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1]))) ++i;
      kind += '#';
    } else {
      kind += text[i];
    }
  }
  return kind;
}

}  // namespace

std::vector<std::string> summarize_warnings(const std::vector<std::string>& warnings) {
  struct Group {
    std::string kind, text;
    std::vector<std::string> where;
    size_t count = 0;
  };
  std::vector<Group> groups;
  for (const std::string& w : warnings) {
    const size_t n = location_length(w);
    const std::string text = n ? w.substr(n + 2) : w;
    const std::string kind = n ? kind_of(text) : w;
    Group* g = nullptr;
    for (Group& candidate : groups)
      if (candidate.kind == kind) g = &candidate;
    if (g == nullptr) {
      groups.push_back({kind, text, {}, 0});
      g = &groups.back();
    }
    ++g->count;
    if (n && g->where.size() < 3) g->where.push_back(w.substr(0, n));
  }
  std::vector<std::string> lines;
  for (const Group& g : groups) {
    if (g.count == 1) {
      lines.push_back(g.where.empty() ? g.text : g.where.front() + ": " + g.text);
      continue;
    }
    std::string line = g.text + ": " + std::to_string(g.count) + " times";
    if (!g.where.empty()) {
      line += " (";
      for (size_t i = 0; i < g.where.size(); ++i) line += (i ? ", " : "") + g.where[i];
      if (g.count > g.where.size()) line += ", ...";
      line += ")";
    }
    lines.push_back(line);
  }
  return lines;
}

}  // namespace logpsm

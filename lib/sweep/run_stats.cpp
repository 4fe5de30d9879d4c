#include "logpsm/sweep/run_stats.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace logpsm::sweep {

bool is_config_column(const std::string& name) {
  return name.find('.') != std::string::npos;
}

bool is_light_column(const std::string& name) {
  for (const char* c :
       {"light", "light_x", "light_y", "light_z", "gamma_deg", "elevation_deg", "azimuth_deg"})
    if (name == c) return true;
  return false;
}

std::vector<std::string> config_columns(const CsvTable& table) {
  std::vector<std::string> out;
  for (const std::string& h : table.header)
    if (is_config_column(h)) out.push_back(h);
  return out;
}

double field_number(const std::string& text) {
  if (text.empty()) return NAN;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size()) return NAN;
  return v;
}

const std::string& field(const std::vector<std::string>& row, int column) {
  static const std::string empty;
  return column >= 0 && size_t(column) < row.size() ? row[size_t(column)] : empty;
}

double nearest_rank(std::vector<double> values, int q) {
  if (values.empty()) return NAN;
  // ceil(q n / 100) in integers: 0.95 * n in doubles can land just above a whole number.
  const size_t n = values.size();
  const size_t k = std::clamp<size_t>((size_t(q) * n + 99) / 100, 1, n);
  std::nth_element(values.begin(), values.begin() + long(k - 1), values.end());
  return values[k - 1];
}

Distribution distribution(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  Distribution d;
  d.n = values.size();
  if (values.empty()) return d;
  double sum = 0;
  for (double v : values) sum += v;
  d.mean = sum / double(values.size());
  d.max = *std::max_element(values.begin(), values.end());
  d.p95 = nearest_rank(std::move(values), 95);
  return d;
}

std::string format_number(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

std::string text_table(const Table& table) {
  const std::vector<std::string>& header = table.header;
  const std::vector<std::vector<std::string>>& rows = table.rows;
  const std::vector<bool>& left = table.left;
  std::vector<size_t> width(header.size(), 0);
  const auto measure = [&](const std::vector<std::string>& r) {
    for (size_t i = 0; i < r.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], r[i].size());
  };
  measure(header);
  for (const auto& r : rows) measure(r);
  const auto line = [&](const std::vector<std::string>& r) {
    std::string s;
    for (size_t i = 0; i < width.size(); ++i) {
      const std::string& cell = i < r.size() ? r[i] : std::string();
      const std::string pad(width[i] - std::min(width[i], cell.size()), ' ');
      if (i) s += "  ";
      s += i < left.size() && left[i] ? cell + pad : pad + cell;
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s + "\n";
  };
  std::string out;
  for (const std::string& n : table.notes) out += n + "\n";
  out += line(header);
  for (const auto& r : rows) out += line(r);
  return out;
}

}  // namespace logpsm::sweep

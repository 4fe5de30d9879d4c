#include "logpsm/sweep/explore.h"

#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/plot/raster.h"
#include "logpsm/plot/xy_plot.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace logpsm::sweep {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// The shortest text that reads back as the same double; empty for NaN.
std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char b[64];
  const auto [ptr, ec] = std::to_chars(b, b + sizeof b, v);
  return ec == std::errc() ? std::string(b, ptr) : "";
}

std::string op_text(BudgetOp op) {
  switch (op) {
    case BudgetOp::le:
      return "<=";
    case BudgetOp::lt:
      return "<";
    case BudgetOp::ge:
      return ">=";
    case BudgetOp::gt:
      return ">";
    case BudgetOp::eq:
      return "==";
  }
  return "?";
}

// Columns that identify a run or say where its light is; the rest may be metrics.
bool is_identity_column(const std::string& name) {
  for (const char* c : {"scene", "view", "algorithm", "texels", "status", "message"})
    if (name == c) return true;
  return is_config_column(name) || is_light_column(name);
}

}  // namespace

bool BudgetCondition::met_by(double v) const {
  if (!std::isfinite(v)) return false;
  switch (op) {
    case BudgetOp::le:
      return v <= bound;
    case BudgetOp::lt:
      return v < bound;
    case BudgetOp::ge:
      return v >= bound;
    case BudgetOp::gt:
      return v > bound;
    case BudgetOp::eq:
      return v == bound;
  }
  return false;
}

double BudgetCondition::objective(double v) const {
  switch (op) {
    case BudgetOp::le:
    case BudgetOp::lt:
      return v;
    case BudgetOp::ge:
    case BudgetOp::gt:
      return -v;
    case BudgetOp::eq:
      return std::fabs(v - bound);
  }
  return v;
}

double BudgetCondition::violation(double v) const {
  if (!std::isfinite(v)) return INFINITY;
  double wrong = 0;
  switch (op) {
    case BudgetOp::le:
    case BudgetOp::lt:
      wrong = std::max(0.0, v - bound);
      break;
    case BudgetOp::ge:
    case BudgetOp::gt:
      wrong = std::max(0.0, bound - v);
      break;
    case BudgetOp::eq:
      wrong = std::fabs(v - bound);
      break;
  }
  return bound != 0 ? wrong / std::fabs(bound) : wrong;
}

std::string BudgetCondition::text() const {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", bound);
  return column + op_text(op) + b;
}

std::vector<BudgetCondition> parse_budget(const std::string& text) {
  const std::string flag = "--budget '" + text + "'";
  const std::string grammar =
      "write COLUMN OP NUMBER, e.g. hw_error_fraction.p95<=1e-4, with OP one of <=, <, >=, >, "
      "== and conditions joined by ',' or '&&'";
  // Conditions between ',' and '&&'.
  std::vector<std::string> parts;
  std::string current;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == ',' || text.compare(i, 2, "&&") == 0) {
      parts.push_back(current);
      current.clear();
      if (text[i] == '&') ++i;
    } else {
      current += text[i];
    }
  }
  parts.push_back(current);
  std::vector<BudgetCondition> out;
  for (const std::string& raw : parts) {
    const std::string part = trim(raw);
    if (part.empty()) throw InputError(flag + ": an empty condition; " + grammar);
    const size_t at = part.find_first_of("<>=!");
    if (at == std::string::npos)
      throw InputError(flag + ": '" + part + "' has no comparison; " + grammar);
    BudgetCondition c;
    c.column = trim(part.substr(0, at));
    const std::string rest = part.substr(at);
    size_t op_len = 2;
    if (rest.rfind("<=", 0) == 0)
      c.op = BudgetOp::le;
    else if (rest.rfind(">=", 0) == 0)
      c.op = BudgetOp::ge;
    else if (rest.rfind("==", 0) == 0)
      c.op = BudgetOp::eq;
    else if (rest[0] == '<' || rest[0] == '>') {
      c.op = rest[0] == '<' ? BudgetOp::lt : BudgetOp::gt;
      op_len = 1;
    } else {
      throw InputError(flag + ": '" + part + "': '" + rest.substr(0, 2) +
                       "' is not a comparison; " + grammar);
    }
    if (c.column.empty()) throw InputError(flag + ": '" + part + "' names no column; " + grammar);
    for (char ch : c.column)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.')
        throw InputError(flag + ": '" + c.column +
                         "' is not a column name (letters, digits, '_' and '.'); " + grammar);
    std::string number = trim(rest.substr(op_len));
    if (!number.empty() && number[0] == '+') number = number.substr(1);
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), c.bound);
    if (number.empty() || ec != std::errc() || ptr != number.data() + number.size() ||
        !std::isfinite(c.bound))
      throw InputError(flag + ": '" + trim(rest.substr(op_len)) + "' in '" + part +
                       "' is not a finite number; " + grammar);
    out.push_back(c);
  }
  return out;
}

std::string budget_text(const std::vector<BudgetCondition>& budget) {
  std::vector<std::string> parts;
  for (const BudgetCondition& c : budget) parts.push_back(c.text());
  return join(parts, " && ");
}

bool ExploreResult::every_group_met() const {
  for (const ExploreGroup& g : groups)
    if (!g.cheapest) return false;
  return !groups.empty();
}

int ExploreResult::aggregate(const std::string& column) const {
  for (size_t i = 0; i < aggregate_columns.size(); ++i)
    if (aggregate_columns[i] == column) return int(i);
  return -1;
}

std::string ExploreResult::key_text(const Design& d) const {
  std::vector<std::string> parts;
  for (size_t i = 0; i < design_columns.size(); ++i)
    parts.push_back(design_columns[i] + "=" + d.values[i]);
  return join(parts, " ");
}

std::string ExploreResult::group_text(const ExploreGroup& g) const {
  std::vector<std::string> parts;
  for (size_t i = 0; i < by.size(); ++i) parts.push_back(by[i] + "=" + g.values[i]);
  return join(parts, " ");
}

ExploreResult explore(const CsvTable& runs, const ExploreSettings& settings,
                      const std::string& origin) {
  ExploreResult res;
  res.minimize = settings.minimize;
  const size_t st = runs.require("status", origin);
  runs.require("algorithm", origin);
  runs.require("texels", origin);
  res.rows = runs.rows.size();
  for (const auto& r : runs.rows) res.ok_rows += r[st] == "ok";
  if (res.ok_rows == 0)
    throw InputError(origin + ": no run with status ok (" + std::to_string(res.rows) +
                     " rows): nothing to explore");
  // The budget's grammar first, so that a typo is reported before anything else.
  res.budget = parse_budget(settings.budget);
  if (settings.minimize.empty()) throw InputError("--minimize names no column");

  // Groups and design columns.
  const std::vector<std::string> keys = config_columns(runs);
  std::vector<std::string> groupable{"scene", "view", "algorithm", "texels"};
  groupable.insert(groupable.end(), keys.begin(), keys.end());
  for (const std::string& b : settings.by) {
    if (!contains(groupable, b) || runs.column(b) < 0)
      throw InputError("--by '" + b + "': not a column to group by; use scene, view, " +
                       "algorithm, texels" +
                       (keys.empty() ? "" : " or a configuration key (" + join(keys, ", ") + ")"));
    if (contains(res.by, b)) throw InputError("--by names " + b + " twice");
    res.by.push_back(b);
  }
  for (const std::string& c : groupable)
    if (c != "scene" && c != "view" && !contains(res.by, c)) res.design_columns.push_back(c);
  std::vector<size_t> by_index, design_index;
  for (const std::string& c : res.by) by_index.push_back(runs.require(c, origin));
  for (const std::string& c : res.design_columns) design_index.push_back(runs.require(c, origin));

  // Metric columns: numbers in every ok row that has a value, and a value in at least one.
  std::vector<size_t> metric_index;
  for (size_t c = 0; c < runs.header.size(); ++c) {
    if (is_identity_column(runs.header[c])) continue;
    bool any = false, numeric = true;
    for (const auto& r : runs.rows) {
      if (r[st] != "ok" || r[c].empty()) continue;
      any = true;
      numeric = numeric && std::isfinite(field_number(r[c]));
    }
    if (any && numeric) {
      res.metrics.push_back(runs.header[c]);
      metric_index.push_back(c);
    }
  }

  // Designs: rows pooled by (group values, design values), in order of first appearance.
  struct Pool {
    std::vector<std::vector<double>> values;  // per metric, over the ok rows
  };
  std::map<std::vector<std::string>, size_t> group_of, design_of;
  std::vector<Pool> pools;
  for (const auto& r : runs.rows) {
    std::vector<std::string> g, d;
    for (size_t i : by_index) g.push_back(r[i]);
    for (size_t i : design_index) d.push_back(r[i]);
    auto [git, gnew] = group_of.try_emplace(g, res.groups.size());
    if (gnew) res.groups.push_back({g, {}, {}, {}, {}});
    std::vector<std::string> gd = g;
    gd.insert(gd.end(), d.begin(), d.end());
    auto [dit, dnew] = design_of.try_emplace(gd, res.designs.size());
    if (dnew) {
      Design design;
      design.group = g;
      design.values = d;
      res.designs.push_back(design);
      pools.push_back({std::vector<std::vector<double>>(metric_index.size())});
      res.groups[git->second].designs.push_back(dit->second);
    }
    Design& design = res.designs[dit->second];
    if (r[st] != "ok") {
      ++design.failed;
      continue;
    }
    ++design.runs;
    for (size_t m = 0; m < metric_index.size(); ++m)
      pools[dit->second].values[m].push_back(field_number(r[metric_index[m]]));
  }

  // Aggregates. M is a constant column when every design with runs has one value for it.
  std::vector<bool> constant(metric_index.size(), true);
  for (size_t m = 0; m < metric_index.size(); ++m)
    for (size_t d = 0; d < res.designs.size(); ++d) {
      const std::vector<double>& v = pools[d].values[m];
      for (double x : v)
        if (!(x == v.front())) constant[m] = false;
    }
  for (size_t m = 0; m < metric_index.size(); ++m) {
    const std::string& name = res.metrics[m];
    if (constant[m]) res.aggregate_columns.push_back(name);
    for (const char* a : {".mean", ".p95", ".max"}) res.aggregate_columns.push_back(name + a);
  }
  for (size_t d = 0; d < res.designs.size(); ++d) {
    Design& design = res.designs[d];
    for (size_t m = 0; m < metric_index.size(); ++m) {
      const std::vector<double>& v = pools[d].values[m];
      const bool complete =
          !v.empty() && std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
      const Distribution dist = complete ? distribution(v) : Distribution{};
      if (constant[m]) design.aggregates.push_back(complete ? v.front() : NAN);
      design.aggregates.push_back(dist.mean);
      design.aggregates.push_back(dist.p95);
      design.aggregates.push_back(dist.max);
    }
  }

  // The cost and the budget's columns.
  const auto metric_list = [&] { return join(res.metrics, ", "); };
  if (res.aggregate(settings.minimize) >= 0)
    res.cost_column = settings.minimize;
  else if (contains(res.metrics, settings.minimize))
    res.cost_column = settings.minimize + ".mean";
  else if (is_config_column(settings.minimize) && runs.column(settings.minimize) >= 0)
    throw InputError("--minimize '" + settings.minimize +
                     "' is a configuration key, not a cost; the numeric columns of " + origin +
                     ": " + metric_list());
  else
    throw InputError("--minimize '" + settings.minimize + "': not a numeric column of " + origin +
                     "; the numeric columns: " + metric_list());
  for (const BudgetCondition& c : res.budget) {
    if (res.aggregate(c.column) >= 0) continue;
    if (contains(res.metrics, c.column))
      throw InputError("--budget: " + c.column + " varies within a design: use " + c.column +
                       ".mean, " + c.column + ".p95 or " + c.column + ".max");
    std::vector<std::string> constants;
    for (size_t m = 0; m < res.metrics.size(); ++m)
      if (constant[m]) constants.push_back(res.metrics[m]);
    throw InputError("--budget: no aggregate column '" + c.column +
                     "'; the aggregates are M.mean, " + "M.p95 and M.max for M in " +
                     metric_list() +
                     (constants.empty() ? std::string()
                                        : "; and the constant columns " + join(constants, ", ")));
  }
  const size_t cost_at = size_t(res.aggregate(res.cost_column));
  std::vector<size_t> budget_at;
  for (const BudgetCondition& c : res.budget) budget_at.push_back(size_t(res.aggregate(c.column)));
  for (Design& d : res.designs) {
    d.cost = d.aggregates[cost_at];
    d.meets_budget = d.runs > 0 && d.failed == 0 && std::isfinite(d.cost);
    for (size_t i = 0; i < res.budget.size(); ++i) {
      d.budget_values.push_back(d.aggregates[budget_at[i]]);
      d.meets_budget = d.meets_budget && res.budget[i].met_by(d.budget_values.back());
    }
  }

  // Per group: the front, the cheapest, the closest.
  const auto objectives = [&](const Design& d) {
    std::vector<double> o{d.cost};
    for (size_t i = 0; i < res.budget.size(); ++i)
      o.push_back(res.budget[i].objective(d.budget_values[i]));
    return o;
  };
  for (ExploreGroup& g : res.groups) {
    std::vector<size_t> candidates;
    for (size_t i : g.designs) {
      const Design& d = res.designs[i];
      const std::vector<double> o = objectives(d);
      if (d.runs > 0 && d.failed == 0 &&
          std::all_of(o.begin(), o.end(), [](double x) { return std::isfinite(x); }))
        candidates.push_back(i);
    }
    for (size_t i : candidates) {
      const std::vector<double> oi = objectives(res.designs[i]);
      bool dominated = false;
      for (size_t j : candidates) {
        if (j == i) continue;
        const std::vector<double> oj = objectives(res.designs[j]);
        bool no_worse = true, better = false;
        for (size_t k = 0; k < oi.size(); ++k) {
          no_worse = no_worse && oj[k] <= oi[k];
          better = better || oj[k] < oi[k];
        }
        if (no_worse && better) {
          dominated = true;
          break;
        }
      }
      if (!dominated) {
        res.designs[i].pareto = true;
        g.front.push_back(i);
      }
    }
    std::sort(g.front.begin(), g.front.end(), [&](size_t a, size_t b) {
      const Design &da = res.designs[a], &db = res.designs[b];
      if (da.cost != db.cost) return da.cost < db.cost;
      return res.key_text(da) < res.key_text(db);
    });
    // The cheapest: cost, then each condition's objective, then the key text.
    for (size_t i : g.designs) {
      const Design& d = res.designs[i];
      if (!d.meets_budget) continue;
      if (!g.cheapest) {
        g.cheapest = i;
        continue;
      }
      const Design& best = res.designs[*g.cheapest];
      const std::vector<double> od = objectives(d), ob = objectives(best);
      if (od < ob || (od == ob && res.key_text(d) < res.key_text(best))) g.cheapest = i;
    }
    if (g.cheapest) {
      res.designs[*g.cheapest].cheapest = true;
      continue;
    }
    // None meets the budget: the smallest sum of violations, then the cost, then the key text.
    const auto rank = [&](const Design& d) {
      double v = 0;
      for (size_t k = 0; k < res.budget.size(); ++k)
        v += res.budget[k].violation(d.budget_values[k]);
      if (d.runs == 0) v = INFINITY;
      return std::make_pair(v, std::isfinite(d.cost) ? d.cost : INFINITY);
    };
    for (size_t i : g.designs) {
      if (!g.closest) {
        g.closest = i;
        continue;
      }
      const Design& d = res.designs[i];
      const Design& best = res.designs[*g.closest];
      if (rank(d) < rank(best) || (rank(d) == rank(best) && res.key_text(d) < res.key_text(best)))
        g.closest = i;
    }
    if (g.closest) res.designs[*g.closest].closest = true;
  }
  return res;
}

ExploreResult explore_folder(const fs::path& dir, const ExploreSettings& settings) {
  const fs::path csv = dir / "runs.csv";
  if (!fs::is_regular_file(csv))
    throw InputError("--from " + dir.filename().string() +
                     ": no runs.csv (give the --out folder of a `logpsm sweep`)");
  const CsvTable runs = read_csv(csv, &kRunsSchema);
  if (runs.header.empty()) throw InputError("runs.csv is empty (not even its header)");
  if (runs.rows.empty()) throw InputError("runs.csv has no runs (only its header)");
  return explore(runs, settings);
}

std::string explore_csv(const ExploreResult& r) {
  std::vector<std::string> header = r.by;
  header.insert(header.end(), r.design_columns.begin(), r.design_columns.end());
  for (const char* c :
       {"runs", "failed", "meets_budget", "pareto", "cheapest", "minimize", "budget", "cost"})
    header.push_back(c);
  header.insert(header.end(), r.aggregate_columns.begin(), r.aggregate_columns.end());
  std::string out = csv_schema_line(kExploreSchema) + "\n" + join_csv(header) + "\n";
  const std::string budget = csv_field(budget_text(r.budget));
  for (const Design& d : r.designs) {
    std::vector<std::string> f;
    for (const std::string& v : d.group) f.push_back(csv_field(v));
    for (const std::string& v : d.values) f.push_back(csv_field(v));
    f.push_back(std::to_string(d.runs));
    f.push_back(std::to_string(d.failed));
    f.push_back(d.meets_budget ? "1" : "0");
    f.push_back(d.pareto ? "1" : "0");
    f.push_back(d.cheapest ? "1" : "0");
    f.push_back(csv_field(r.cost_column));
    f.push_back(budget);
    f.push_back(csv_number(d.cost));
    for (double a : d.aggregates) f.push_back(csv_number(a));
    out += join_csv(f) + "\n";
  }
  return out;
}

plot::PlotCanvas explore_plot(const ExploreResult& r) {
  using plot::XYSeries;
  plot::XYPlot p;
  const std::string y_column = r.budget.empty() ? "" : r.budget.front().column;
  p.title = "Designs: " + r.cost_column + " against " + y_column;
  p.x_label = r.cost_column + " (lower is cheaper)";
  p.y_label = y_column;
  const auto y_of = [&](const Design& d) {
    return d.budget_values.empty() ? NAN : d.budget_values[0];
  };
  XYSeries all;
  all.label = "designs";
  all.lines = false;
  all.colour = plot::rgb(0xaaaaaa);
  for (const Design& d : r.designs) {
    all.x.push_back(d.cost);
    all.y.push_back(y_of(d));
  }
  std::vector<XYSeries> series{all};
  const bool groups = r.groups.size() > 1;
  XYSeries chosen;
  chosen.label = "cheapest";
  chosen.lines = false;
  chosen.marker_radius = 6;
  chosen.colour = plot::kBlack;
  XYSeries closest = chosen;
  closest.label = "closest (none meets)";
  closest.colour = plot::rgb(0xd62728);
  for (const ExploreGroup& g : r.groups) {
    XYSeries front;
    front.label = groups ? "front " + join(g.values, "/") : "Pareto front";
    for (size_t i : g.front) {
      front.x.push_back(r.designs[i].cost);
      front.y.push_back(y_of(r.designs[i]));
    }
    if (!front.x.empty()) series.push_back(front);
    for (const auto& [which, into] :
         {std::make_pair(g.cheapest, &chosen), std::make_pair(g.closest, &closest)})
      if (which) {
        into->x.push_back(r.designs[*which].cost);
        into->y.push_back(y_of(r.designs[*which]));
        into->point_labels.push_back(groups ? join(g.values, "/") : "");
      }
  }
  // The bound of the first condition across the designs' costs.
  double lo = INFINITY, hi = -INFINITY;
  bool x_positive = true, y_positive = true;
  double ylo = INFINITY, yhi = -INFINITY;
  for (const Design& d : r.designs)
    if (std::isfinite(d.cost) && std::isfinite(y_of(d))) {
      lo = std::min(lo, d.cost);
      hi = std::max(hi, d.cost);
      ylo = std::min(ylo, y_of(d));
      yhi = std::max(yhi, y_of(d));
      x_positive = x_positive && d.cost > 0;
      y_positive = y_positive && y_of(d) > 0;
    }
  if (!r.budget.empty() && std::isfinite(lo)) {
    XYSeries bound;
    bound.label = "bound " + r.budget.front().text().substr(y_column.size());
    bound.markers = false;
    bound.colour = plot::rgb(0x555555);
    bound.x = {lo, hi};
    bound.y = {r.budget.front().bound, r.budget.front().bound};
    series.push_back(bound);
    ylo = std::min(ylo, r.budget.front().bound);
    yhi = std::max(yhi, r.budget.front().bound);
    y_positive = y_positive && r.budget.front().bound > 0;
  }
  if (!chosen.x.empty()) series.push_back(chosen);
  if (!closest.x.empty()) series.push_back(closest);
  p.log_x = x_positive && std::isfinite(lo) && hi >= 10 * lo;
  p.log_y = y_positive && std::isfinite(ylo) && yhi >= 10 * ylo;
  return plot::xy_plot(p, series);
}

Table front_table(const ExploreResult& r, const ExploreGroup& g) {
  // The design columns with more than one value over every design.
  std::vector<size_t> shown;
  for (size_t c = 0; c < r.design_columns.size(); ++c)
    for (const Design& d : r.designs)
      if (d.values[c] != r.designs.front().values[c]) {
        shown.push_back(c);
        break;
      }
  Table t;
  t.header.push_back("");
  t.left.push_back(true);
  for (size_t c : shown) {
    t.header.push_back(r.design_columns[c]);
    t.left.push_back(true);
  }
  std::vector<std::string> metric_columns{r.cost_column};
  for (const BudgetCondition& c : r.budget)
    if (!contains(metric_columns, c.column)) metric_columns.push_back(c.column);
  for (const std::string& m : metric_columns) {
    t.header.push_back(m);
    t.left.push_back(false);
  }
  t.header.push_back("runs");
  t.left.push_back(false);
  t.header.push_back("meets budget");
  t.left.push_back(true);
  for (size_t i : g.front) {
    const Design& d = r.designs[i];
    std::vector<std::string> row{d.cheapest ? "*" : ""};
    for (size_t c : shown) row.push_back(d.values[c]);
    for (const std::string& m : metric_columns)
      row.push_back(format_number(d.aggregates[size_t(r.aggregate(m))], "%.4g"));
    row.push_back(std::to_string(d.runs));
    row.push_back(d.meets_budget ? "yes" : "no");
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string explore_summary(const ExploreResult& r) {
  std::string out = "explore: " + std::to_string(r.designs.size()) + " designs from " +
                    std::to_string(r.ok_rows) + " ok runs of " + std::to_string(r.rows) +
                    "; budget " + budget_text(r.budget) + "; minimize " + r.cost_column + "\n";
  // The design columns with one value.
  std::vector<std::string> fixed;
  for (size_t c = 0; c < r.design_columns.size(); ++c) {
    bool one = true;
    for (const Design& d : r.designs) one = one && d.values[c] == r.designs.front().values[c];
    if (one) fixed.push_back(r.design_columns[c] + "=" + r.designs.front().values[c]);
  }
  if (!fixed.empty()) out += "the same in every design: " + join(fixed, " ") + "\n";
  std::vector<std::string> better{"lower " + r.cost_column};
  for (const BudgetCondition& c : r.budget) {
    if (c.op == BudgetOp::eq)
      better.push_back(c.column + " nearer " + csv_number(c.bound));
    else
      better.push_back((c.op == BudgetOp::le || c.op == BudgetOp::lt ? "lower " : "higher ") +
                       c.column);
  }
  const auto describe = [&](const Design& d) {
    std::string s = r.key_text(d) + ": " + r.cost_column + " = " + format_number(d.cost, "%.6g");
    for (size_t i = 0; i < r.budget.size(); ++i)
      s += ", " + r.budget[i].column + " = " + format_number(d.budget_values[i], "%.6g");
    if (d.failed) s += " (" + std::to_string(d.failed) + " failed runs)";
    return s;
  };
  for (const ExploreGroup& g : r.groups) {
    out += "\n";
    if (!r.by.empty()) out += "group " + r.group_text(g) + ":\n";
    const size_t designs = g.designs.size();
    out += "Pareto front, " + std::to_string(g.front.size()) + " of " + std::to_string(designs) +
           " designs (" + join(better, ", ") + "; * = the cheapest meeting the budget):\n";
    out += text_table(front_table(r, g));
    if (g.cheapest)
      out += "cheapest meeting the budget: " + describe(r.designs[*g.cheapest]) + "\n";
    else if (g.closest)
      out += "no design meets the budget " + budget_text(r.budget) +
             "; the closest: " + describe(r.designs[*g.closest]) + "\n";
  }
  return out;
}

ExploreFiles write_explore(const ExploreResult& r, const fs::path& out) {
  // Everything in memory before the first file is written.
  const std::string csv = explore_csv(r);
  const plot::PlotCanvas canvas = explore_plot(r);
  ExploreFiles files{out / "explore.csv", out / "explore.svg", {}};
  write_text_atomically(files.csv, csv);
  files.png = plot::write_plot(files.svg, canvas);
  return files;
}

}  // namespace logpsm::sweep

#pragma once
// `logpsm explore` (docs/sweeps.md, "Exploring designs: logpsm explore"): the designs of a
// sweep's runs.csv against an error budget. A design is (algorithm, texels, every configuration
// key: the dotted columns) pooled over scene, view and light, so that it meets the budget over
// all of them; with `by` columns (scene, view, ...) the designs are found per group of those
// columns' values instead. Per design every numeric metric M of runs.csv gets the aggregates
// M.mean, M.p95 (nearest rank) and M.max, and M itself when M is constant within every design.
// The Pareto front over (cost, each budget column) and the cheapest design meeting the budget
// are found per group. Nothing here prints: the text, CSV and plot are returned or written.
#include "logpsm/plot/canvas.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/run_stats.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace logpsm::sweep {

enum class BudgetOp { le, lt, ge, gt, eq };

// One condition of a budget: AGGREGATE OP NUMBER.
struct BudgetCondition {
  std::string column;  // an aggregate column: M.mean, M.p95, M.max, or a constant M
  BudgetOp op = BudgetOp::le;
  double bound = 0;

  bool met_by(double value) const;  // false for NaN
  // The objective this condition puts on the Pareto front, lower is better: the value for < and
  // <=, minus the value for > and >=, the distance |value - bound| for ==.
  double objective(double value) const;
  // How far the value is on the wrong side of the bound, relative to |bound| (absolute when the
  // bound is 0); 0 when it is on the right side or equal; +inf for NaN. Ranks designs when none
  // meets the budget.
  double violation(double value) const;
  std::string text() const;  // "hw_error_fraction.p95<=0.0001"
};

// The grammar: CONDITION (("," | "&&") CONDITION)*, CONDITION = COLUMN OP NUMBER with OP one of
// <= < >= > ==, COLUMN of letters, digits, '_' and '.', NUMBER a finite decimal (1e-4 too);
// spaces around the tokens are allowed. Only the grammar is checked here (explore() checks the
// columns). InputError naming --budget and the part that does not parse.
std::vector<BudgetCondition> parse_budget(const std::string& text);
// The conditions joined by " && " (no comma, so that it fits in a CSV field).
std::string budget_text(const std::vector<BudgetCondition>& budget);

struct ExploreSettings {
  std::string budget;           // as --budget
  std::string minimize;         // a numeric column M (M if constant, else M.mean) or an aggregate
  std::vector<std::string> by;  // group columns: scene, view, algorithm, texels or dotted keys
};

struct Design {
  std::vector<std::string> group;     // the values of ExploreResult::by
  std::vector<std::string> values;    // the values of ExploreResult::design_columns
  size_t runs = 0;                    // status ok rows pooled into the design
  size_t failed = 0;                  // rows of the design whose status is not ok
  std::vector<double> aggregates;     // ExploreResult::aggregate_columns; NaN: empty
  double cost = NAN;                  // the aggregate ExploreResult::cost_column
  std::vector<double> budget_values;  // per budget condition
  // Every budget condition met, the cost finite and no failed run (a design that could not
  // render some light did not meet the budget there).
  bool meets_budget = false;
  bool pareto = false;
  bool cheapest = false;  // the chosen design of its group
  bool closest = false;   // the closest design of a group where none meets the budget
};

struct ExploreGroup {
  std::vector<std::string> values;  // of ExploreResult::by (empty: one group of everything)
  std::vector<size_t> designs;      // indices into ExploreResult::designs
  std::vector<size_t> front;        // the Pareto front, by cost then key text
  std::optional<size_t> cheapest;   // the cheapest design meeting the budget
  std::optional<size_t> closest;    // when none meets it: the closest
};

struct ExploreResult {
  std::vector<std::string> by;
  // algorithm, texels and runs.csv's dotted columns, less those in `by`.
  std::vector<std::string> design_columns;
  // The numeric metric columns of runs.csv, in its order: every column that is not a key
  // (scene, view, algorithm, texels, status, message, a dotted column) or a light column and
  // whose non-empty values in the ok rows are all numbers.
  std::vector<std::string> metrics;
  // Per metric M: M when constant within every design, then M.mean, M.p95, M.max. An
  // aggregate is empty (NaN) for a design where some row has no value for M.
  std::vector<std::string> aggregate_columns;
  std::vector<BudgetCondition> budget;
  std::string minimize;     // as given
  std::string cost_column;  // the aggregate it names
  size_t rows = 0, ok_rows = 0;
  std::vector<Design> designs;  // in the order they first appear in runs.csv
  std::vector<ExploreGroup> groups;

  bool every_group_met() const;                    // each group has a design meeting the budget
  int aggregate(const std::string& column) const;  // its index, -1 when absent
  // "algorithm=logp texels=1048576 exp.entries=64": the design's columns and values, in
  // design_columns order (the key text of the tie rule).
  std::string key_text(const Design& design) const;
  std::string group_text(const ExploreGroup& group) const;  // "scene=town view=default"
};

// The designs of `runs` (a runs.csv) against the budget. The cheapest design of a group is
// the one meeting the budget with the lowest cost; ties go to the better value of the first
// budget condition (lower for < and <=, higher for > and >=, nearer the bound for ==), then of
// the next ones, then to the key text that sorts first. When none meets the budget, the
// closest is the design with the smallest sum of violations (BudgetCondition::violation), ties
// to the lower cost, then the key text. A design is on the Pareto front when no design of its
// group is at least as good in the cost and in every condition's objective and better in one;
// designs with an empty cost or budget value are never on it. InputError naming `origin` for
// no ok rows, a budget that does not parse or names no aggregate column (the message lists
// them), an unknown --minimize or --by column.
ExploreResult explore(const CsvTable& runs, const ExploreSettings& settings,
                      const std::string& origin = "runs.csv");
// Reads DIR/runs.csv, then explore(). InputError when it is missing or empty.
ExploreResult explore_folder(const std::filesystem::path& dir, const ExploreSettings& settings);

// explore.csv: per design the `by` columns, the design columns, runs, failed, meets_budget,
// pareto, cheapest (1 or 0), minimize and budget (the settings, the same on every row), cost,
// then every aggregate column; empty fields for NaN.
std::string explore_csv(const ExploreResult& result);
// The cost against the first budget column: every design as a grey point, the Pareto front of
// each group as a line, the cheapest of each group as a large black point, the bound as a
// horizontal line. Axes are logarithmic where every value is positive and they span 10x.
plot::PlotCanvas explore_plot(const ExploreResult& result);
// The text `logpsm explore` prints: per group, the front as a table (the design columns with
// more than one value, the cost, the budget columns, whether it meets the budget; the chosen
// design marked *), then the cheapest design meeting the budget, or that none does and the
// closest.
std::string explore_summary(const ExploreResult& result);
// The front of a group as a table (the rows of explore_summary).
Table front_table(const ExploreResult& result, const ExploreGroup& group);

struct ExploreFiles {
  std::filesystem::path csv, svg, png;
};
// Writes out/explore.csv and out/explore.svg with out/explore.png (plot::write_plot), each
// through a temporary name and a rename. The folder must exist.
ExploreFiles write_explore(const ExploreResult& result, const std::filesystem::path& out);

}  // namespace logpsm::sweep

#pragma once
// What the sweep's summaries (plots.h) and `logpsm explore` (explore.h) share: the kinds of
// runs.csv's columns, numbers from its text, a metric's distribution over runs, and plain-text
// tables.
#include "logpsm/sweep/csv.h"

#include <cmath>
#include <string>
#include <vector>

namespace logpsm::sweep {

// runs.csv's columns by name (docs/sweeps.md, "runs.csv columns"). A configuration key is a
// column whose name contains a '.' (exp.entries, depth.compressor), its value text; the light
// columns say where the light is and vary within one configuration.
bool is_config_column(const std::string& name);
bool is_light_column(const std::string& name);
// The configuration keys of a table, in its column order.
std::vector<std::string> config_columns(const CsvTable& table);

// A field as a number: NaN when it is empty or not a number (a failed run's empty fields,
// a column another version does not write).
double field_number(const std::string& text);
// The field of `row` in column `column` (from CsvTable::column); "" when the column is absent
// (-1), so that a runs.csv without a newer column reads as if that column were empty.
const std::string& field(const std::vector<std::string>& row, int column);

// A metric over runs: over the finite values only (empty fields are NaN and left out).
struct Distribution {
  size_t n = 0;  // finite values
  double mean = NAN, p95 = NAN, max = NAN;
};
// p95 by nearest rank: the ceil(0.95 n)-th smallest value (for n = 3, the largest; n = 20, the
// 19th; n = 100, the 95th), an observed value and never an interpolation.
Distribution distribution(std::vector<double> values);
// The k-th smallest with k = ceil(q n / 100) (1 <= k <= n), q in 0..100 a whole percentage;
// NaN for no value. `values` need not be sorted.
double nearest_rank(std::vector<double> values, int q);

// Numbers as the summaries print them: printf `format`, or "-" when not finite.
std::string format_number(double v, const char* format);

// A table of text cells, printed by text_table or written as HTML (the report), so that the
// terminal and the report show the same table.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> left;          // per column: text, left-aligned (else a number)
  std::vector<std::string> notes;  // lines printed above the table (what the columns mean)
};
// Plain text: the notes, then each column as wide as its widest cell, separated by two spaces,
// `left` columns left-aligned and the others right-aligned; one line per row.
std::string text_table(const Table& table);

}  // namespace logpsm::sweep

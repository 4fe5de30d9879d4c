#include "logpsm/sweep/shard.h"

#include "logpsm/config/experiment.h"
#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/sweep/csv.h"
#include "logpsm/sweep/plots.h"
#include "logpsm/sweep/sweep.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace logpsm::sweep {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

ShardSpec parse_shard(std::string_view text, const std::string& flag) {
  const auto bad = [&](const std::string& why) {
    return InputError(flag + " " + std::string(text) + ": " + why +
                      " (K/N: shard K of N, whole numbers with 1 <= K <= N, e.g. 2/4)");
  };
  const size_t slash = text.find('/');
  if (slash == std::string_view::npos) throw bad("expected K/N");
  const auto whole = [&](std::string_view part, int& v) {
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    return ec == std::errc() && ptr == part.data() + part.size() && !part.empty();
  };
  ShardSpec s;
  if (!whole(text.substr(0, slash), s.index) || !whole(text.substr(slash + 1), s.count))
    throw bad("K and N must be whole numbers");
  if (s.count < 1) throw bad("N must be at least 1");
  if (s.index < 1 || s.index > s.count) throw bad("K must be in 1..N");
  return s;
}

std::string shard_text(const ShardSpec& shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.count);
}

bool shard_holds_group(const ShardSpec& shard, size_t group) {
  return group % size_t(shard.count) == size_t(shard.index - 1);
}

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw InputError(p.string() + ": cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct ShardFolder {
  fs::path dir;
  std::string name;  // the folder as given, for messages
  Json manifest;
  ShardSpec spec;
  CsvTable runs, hists;
};

ShardFolder read_shard(const fs::path& dir) {
  ShardFolder s;
  s.dir = dir;
  s.name = dir.string();
  const fs::path file = dir / "sweep.json";
  if (!fs::is_regular_file(file))
    throw InputError(s.name + ": no sweep.json (not the --out folder of a sweep shard)");
  try {
    s.manifest = Json::parse(slurp(file));
  } catch (const Json::exception& e) {
    throw InputError(s.name + "/sweep.json: not valid JSON (" + std::string(e.what()) + ")");
  }
  check_json_schema(s.name + "/sweep.json", s.manifest, kSweepSchema);
  if (!s.manifest.contains("shard"))
    throw InputError(s.name + ": not a shard (its sweep.json records no --shard K/N)");
  if (!s.manifest.contains("runs"))
    throw InputError(s.name + "/sweep.json: no run list (written by an older logpsm)");
  try {
    s.spec.index = s.manifest["shard"].at("index").get<int>();
    s.spec.count = s.manifest["shard"].at("count").get<int>();
  } catch (const Json::exception&) {
    throw InputError(s.name + "/sweep.json: \"shard\" needs whole numbers \"index\" and \"count\"");
  }
  if (s.spec.count < 1 || s.spec.index < 1 || s.spec.index > s.spec.count)
    throw InputError(s.name + "/sweep.json: shard " + shard_text(s.spec) +
                     " is not K/N with 1 <= K <= N");
  for (const char* f : {"runs.csv", "histograms.csv"})
    if (!fs::is_regular_file(dir / f))
      throw InputError(s.name + ": no " + f + " (the shard has not run)");
  s.runs = read_csv(dir / "runs.csv", &kRunsSchema);
  s.hists = read_csv(dir / "histograms.csv", &kHistogramsSchema);
  return s;
}

// The first setting in which two manifests differ ("algorithms: [...] in A, [...] in B"), or
// empty. The format (tool version) and the shard itself may differ.
std::string manifest_difference(const ShardFolder& a, const ShardFolder& b) {
  const auto text = [](const Json& j) {
    std::string t = j.dump();
    return t.size() > 200 ? t.substr(0, 200) + "..." : t;
  };
  const auto differ = [&](const std::string& what, const Json& x, const Json& y) {
    return what + " is " + text(x) + " in " + a.name + ", " + text(y) + " in " + b.name;
  };
  std::set<std::string> keys;
  for (const auto& [k, v] : a.manifest.items()) keys.insert(k);
  for (const auto& [k, v] : b.manifest.items()) keys.insert(k);
  for (const std::string& k : keys) {
    if (k == "format" || k == "shard") continue;
    const Json none;
    const Json& x = a.manifest.contains(k) ? a.manifest[k] : none;
    const Json& y = b.manifest.contains(k) ? b.manifest[k] : none;
    if (x == y) continue;
    if (k == "runs" && x.is_object() && y.is_object()) {
      std::set<std::string> sub;
      for (const auto& [s, v] : x.items()) sub.insert(s);
      for (const auto& [s, v] : y.items()) sub.insert(s);
      for (const std::string& s : sub) {
        const Json& xs = x.contains(s) ? x[s] : none;
        const Json& ys = y.contains(s) ? y[s] : none;
        if (xs == ys) continue;
        if (s == "configuration" && xs.is_object() && ys.is_object())
          for (const auto& [key, v] : xs.items())
            if (!ys.contains(key) || ys[key] != v)
              return differ("the configuration key " + key, v, ys.contains(key) ? ys[key] : none);
        return differ(s == "cases" ? "the list of scenes and views" : s, xs, ys);
      }
    }
    return differ(k, x, y);
  }
  return {};
}

template <class T>
size_t index_in(const std::vector<T>& list, const T& v) {
  return size_t(std::distance(list.begin(), std::find(list.begin(), list.end(), v)));
}

}  // namespace

MergeSummary merge_shards(const std::vector<fs::path>& dirs, const fs::path& out) {
  if (dirs.empty()) throw InputError("sweep merge: name the shard folders (DIR...)");
  if (out.empty()) throw InputError("sweep merge: --out DIR is required");
  for (const fs::path& d : dirs)
    if (fs::exists(out) && fs::exists(d) && fs::equivalent(out, d))
      throw InputError("sweep merge: --out " + out.string() + " is one of the shards");
  if (fs::exists(out / "runs.csv") || fs::exists(out / "sweep.json"))
    throw InputError("sweep merge: --out " + out.string() +
                     " already holds a sweep: merge into a new folder");

  std::vector<ShardFolder> shards;
  for (const fs::path& d : dirs) shards.push_back(read_shard(d));
  const ShardFolder& first = shards.front();
  const int count = first.spec.count;
  std::map<int, const ShardFolder*> by_index;
  for (const ShardFolder& s : shards) {
    if (s.spec.count != count)
      throw InputError(s.name + " is shard " + shard_text(s.spec) + ", " + first.name +
                       " is shard " + shard_text(first.spec) + ": shards of different splits");
    const auto [it, fresh] = by_index.emplace(s.spec.index, &s);
    if (!fresh)
      throw InputError("shard " + shard_text(s.spec) + " is given twice: " + it->second->name +
                       " and " + s.name);
  }
  for (int k = 1; k <= count; ++k)
    if (!by_index.count(k)) {
      std::string given;
      for (const auto& [i, s] : by_index)
        given += (given.empty() ? "" : ", ") + shard_text(s->spec);
      throw InputError("shard " + shard_text({k, count}) + " is missing (given: " + given + ")");
    }
  for (const ShardFolder& s : shards) {
    const std::string d = manifest_difference(first, s);
    if (!d.empty()) throw InputError("shards of different sweeps: " + d);
    if (s.runs.header != first.runs.header)
      throw InputError("shards of different sweeps: the runs.csv columns of " + s.name +
                       " differ from those of " + first.name);
    if (s.hists.header != first.hists.header)
      throw InputError("shards of different sweeps: the histograms.csv columns of " + s.name +
                       " differ from those of " + first.name);
  }

  // The run list, as the shards' sweep.json records it.
  const Json& list = first.manifest["runs"];
  std::vector<std::pair<std::string, std::string>> cases;  // (scene, view)
  std::vector<std::string> algorithms;
  std::vector<std::string> texels;
  size_t variants = 1;
  size_t lights = 0;
  try {
    for (const Json& c : list.at("cases"))
      cases.emplace_back(c.at("scene").get<std::string>(), c.at("view").get<std::string>());
    algorithms = list.at("algorithms").get<std::vector<std::string>>();
    for (const Json& t : list.at("texels")) texels.push_back(std::to_string(t.get<uint64_t>()));
    for (const Json& v : list.at("vary")) variants *= v.at("values").size();
    const int l = first.manifest.at("lights").get<int>();
    lights = l > 0 ? size_t(l) : first.manifest.at("gammas_deg").size();
  } catch (const Json::exception& e) {
    throw InputError(first.name + "/sweep.json: malformed run list (" + std::string(e.what()) +
                     ")");
  }
  const size_t groups = cases.size() * lights;
  const size_t per_group = algorithms.size() * texels.size() * variants;
  std::map<std::string, size_t> group_of;  // "scene|view|light" -> group
  for (size_t ci = 0; ci < cases.size(); ++ci)
    for (size_t l = 0; l < lights; ++l)
      group_of[cases[ci].first + '|' + cases[ci].second + '|' + std::to_string(l)] =
          ci * lights + l;
  const auto owner = [&](size_t g) { return by_index.at(int(g % size_t(count)) + 1); };

  // Each shard's rows by group, checked against the run list; a run's identity is its key and
  // its configuration columns (the resume's rule: the last row of an identity wins).
  const std::vector<std::string>& header = first.runs.header;
  std::vector<size_t> config_columns;
  for (const std::string& key : config::run_config_keys())
    config_columns.push_back(first.runs.require(key, first.name + "/runs.csv"));
  std::vector<std::vector<const std::vector<std::string>*>> rows_of(groups);
  for (const auto& [index, s] : by_index) {
    std::vector<std::map<std::string, size_t>> seen(groups);  // identity -> position
    for (const auto& r : s->runs.rows) {
      const auto g = group_of.find(r[0] + '|' + r[1] + '|' + r[2]);
      const size_t a = index_in(algorithms, r[3]), t = index_in(texels, r[4]);
      if (g == group_of.end() || a == algorithms.size() || t == texels.size())
        throw InputError(s->name + ": runs.csv holds a run outside the sweep's run list (" + r[0] +
                         ", " + r[1] + ", light " + r[2] + ", " + r[3] + ", " + r[4] +
                         " texels): merge only shards run with one run list");
      if (owner(g->second) != s)
        throw InputError(s->name + " (shard " + shard_text(s->spec) + ") holds a run of " + r[0] +
                         ", " + r[1] + ", light " + r[2] + ", which belongs to shard " +
                         shard_text(owner(g->second)->spec));
      std::string identity = r[0] + '|' + r[1] + '|' + r[2] + '|' + r[3] + '|' + r[4];
      for (size_t col : config_columns) identity += '|' + r[col];
      auto& group_rows = rows_of[g->second];
      const auto [it, fresh] = seen[g->second].emplace(identity, group_rows.size());
      if (fresh)
        group_rows.push_back(&r);
      else
        group_rows[it->second] = &r;
    }
    size_t expected = 0, found = 0;
    for (size_t g = 0; g < groups; ++g) {
      if (owner(g) != s) continue;
      expected += per_group;
      found += rows_of[g].size();
      if (rows_of[g].size() > per_group)
        throw InputError(s->name +
                         ": runs.csv holds runs of settings outside the sweep's run "
                         "list (a resume with other settings): merge only shards run "
                         "with one run list");
    }
    if (found != expected)
      throw InputError("shard " + shard_text(s->spec) + " (" + s->name + ") has not finished: " +
                       std::to_string(found) + " of its " + std::to_string(expected) +
                       " runs are in runs.csv; resume it with the same command");
  }

  // The unsharded sweep's order: group by group; in a group by algorithm, then budget, then the
  // varied keys (the order a shard ran them in, kept by the stable sort).
  std::vector<std::vector<std::string>> merged;
  std::vector<std::vector<std::string>> merged_hists;
  MergeSummary summary;
  summary.shards = shards.size();
  for (size_t g = 0; g < groups; ++g) {
    auto& rs = rows_of[g];
    std::stable_sort(rs.begin(), rs.end(), [&](const auto* x, const auto* y) {
      return std::pair(index_in(algorithms, (*x)[3]), index_in(texels, (*x)[4])) <
             std::pair(index_in(algorithms, (*y)[3]), index_in(texels, (*y)[4]));
    });
    for (const auto* r : rs) {
      merged.push_back(*r);
      summary.failed += (*r)[5] != "ok";
    }
    const std::string key =
        cases[g / lights].first + '|' + cases[g / lights].second + '|' + std::to_string(g % lights);
    for (const auto& h : owner(g)->hists.rows)
      if (h[0] + '|' + h[1] + '|' + h[2] == key) merged_hists.push_back(h);
  }
  summary.rows = merged.size();

  // curve.csv depends on the first view and the algorithms only: every shard wrote the same.
  std::optional<std::string> curve;
  for (const ShardFolder& s : shards) {
    if (!fs::exists(s.dir / "curve.csv")) continue;
    CsvTable t = read_csv(s.dir / "curve.csv", &kCurveSchema);
    const std::string text = csv_text(kCurveSchema, t.header, t.rows);
    if (curve && *curve != text)
      throw InputError("shards of different sweeps: curve.csv of " + s.name + " differs from " +
                       first.name + "'s");
    curve = text;
  }

  // Everything is checked: write.
  fs::create_directories(out);
  Json manifest;
  manifest["format"] = format_json<Json>(kSweepSchema);
  for (const auto& [k, v] : first.manifest.items())
    if (k != "format" && k != "shard") manifest[k] = v;
  write_text_atomically(out / "sweep.json", manifest.dump(2) + "\n");
  write_text_atomically(out / "histograms.csv",
                        csv_text(kHistogramsSchema, first.hists.header, merged_hists));
  if (curve) write_text_atomically(out / "curve.csv", *curve);
  // The images of light 0 of each case, from the shard that rendered that light.
  for (size_t ci = 0; ci < cases.size(); ++ci) {
    const fs::path rel = fs::path("images") / (cases[ci].first + "-" + cases[ci].second);
    const fs::path from = owner(ci * lights)->dir / rel;
    if (!fs::is_directory(from)) continue;
    for (const auto& e : fs::recursive_directory_iterator(from)) {
      if (!e.is_regular_file()) continue;
      if (parse_temporary_name(e.path().filename().string())) continue;  // a killed writer's
      const fs::path to = out / rel / fs::relative(e.path(), from);
      fs::create_directories(to.parent_path());
      AtomicOutput o(to);
      fs::copy_file(e.path(), o.temp(), fs::copy_options::overwrite_existing);
      o.commit();
    }
  }
  // runs.csv last but one: cdf.csv and the plots are made from it.
  write_text_atomically(out / "runs.csv", csv_text(kRunsSchema, header, merged));
  write_cdf_csv(out);
  write_sweep_plots(out, out / "plots");
  return summary;
}

}  // namespace logpsm::sweep

#pragma once
// Sweeps split into shards and merged (docs/sweeps.md, "Shards"). A shard K/N runs the
// (scene, view, light) groups g, numbered case by case and light by light in the sweep's own
// order, with g mod N = K - 1: every run of one light stays in one shard, because the eye pass
// and the truth are computed once per light and shared by its runs. merge_shards puts the N
// folders back together into the files one unsharded sweep writes.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace logpsm::sweep {

struct ShardSpec {
  int index = 1;  // K, 1..count
  int count = 1;  // N
  bool operator==(const ShardSpec&) const = default;
};

// "K/N" with whole numbers 1 <= K <= N; InputError naming `flag` otherwise ("0/2", "3/2",
// "1/0", "a/b").
ShardSpec parse_shard(std::string_view text, const std::string& flag = "--shard");
std::string shard_text(const ShardSpec& shard);  // "K/N"
// Whether group g (0-based, in the sweep's order) belongs to the shard.
bool shard_holds_group(const ShardSpec& shard, size_t group);

struct MergeSummary {
  size_t shards = 0;
  size_t rows = 0;    // runs.csv rows written
  size_t failed = 0;  // of them, status failed
};

// Merges the folders of shards 1/N..N/N of one sweep (any order) into `out`: runs.csv and
// histograms.csv with the rows in the unsharded sweep's order, sweep.json without the shard,
// curve.csv and the images of light 0 copied from the shard that holds them, cdf.csv and the
// plots made again from the merged rows. InputError (nothing written) for a folder that is not
// a shard, shards of different sweeps (naming the setting that differs), a shard missing or
// given twice, a shard that has not finished, or an `out` that already holds a sweep.
MergeSummary merge_shards(const std::vector<std::filesystem::path>& shards,
                          const std::filesystem::path& out);

}  // namespace logpsm::sweep

// Replays the fuzzing regression corpus (tests/fuzz_regressions/, README there): every input
// that once crashed a fuzz target must now be refused with an InputError.
#include "logpsm/core/error.h"
#include "logpsm/scene/gltf_loader.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace logpsm {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(LOGPSM_SOURCE_DIR) / "tests" / "fuzz_regressions";

std::vector<fs::path> inputs(const std::string& kind) {
  std::vector<fs::path> files;
  if (fs::is_directory(kCorpus / kind))
    for (const auto& entry : fs::directory_iterator(kCorpus / kind))
      if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The same folder the fuzz target loads from: the input plus buffer.bin
// (fuzz/gltf_loader_fuzz.cpp).
fs::path fuzz_folder() {
  const fs::path dir = fs::temp_directory_path() / ("logpsm-regress-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream bin(dir / "buffer.bin", std::ios::binary);
  for (int v = 0; v < 8; ++v) {
    const float p[3] = {float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)};
    bin.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  for (int i = 0; i < 36; ++i) {
    const uint16_t index = uint16_t(i % 8);
    bin.write(reinterpret_cast<const char*>(&index), sizeof index);
  }
  return dir;
}

TEST(FuzzRegressions, GltfInputsAreRefused) {
  const std::vector<fs::path> files = inputs("gltf");
  if (files.empty()) GTEST_SKIP() << "no glTF regression inputs";
  const fs::path dir = fuzz_folder();
  for (const fs::path& input : files) {
    SCOPED_TRACE(input.filename().string());
    const fs::path copy = dir / ("fuzz" + input.extension().string());
    fs::copy_file(input, copy, fs::copy_options::overwrite_existing);
    EXPECT_THROW(load_gltf(copy), InputError);
    fs::remove(copy);
  }
  fs::remove_all(dir);
}

TEST(FuzzRegressions, ViewSpecInputsAreRefused) {
  const std::vector<fs::path> files = inputs("view_spec");
  if (files.empty()) GTEST_SKIP() << "no view spec regression inputs";
  const View fallback = default_view("plane-poles");
  for (const fs::path& input : files) {
    SCOPED_TRACE(input.filename().string());
    EXPECT_THROW(
        {
          const ViewLightSpec spec = parse_view_light_json_text(read_text(input), "fuzz.json");
          const View view = resolve_view(spec, fallback);
          resolve_light(spec, view, Light{});
        },
        InputError);
  }
}

}  // namespace
}  // namespace logpsm

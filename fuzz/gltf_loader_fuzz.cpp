// libFuzzer target for the glTF loader with validation (include/logpsm/scene/gltf_loader.h).
// load_gltf() reads files, so each input is written into a private temporary folder, once as
// fuzz.gltf (JSON text) and once as fuzz.glb (binary container), and both are loaded. The
// folder also holds a small valid buffer file, buffer.bin, so that inputs referring to an
// external buffer reach the accessor checks. The only acceptable failure is InputError
// (exit status 2 in the CLI); any other exception escapes and libFuzzer reports it, as it
// reports sanitizer errors, crashes, hangs (-timeout) and memory blow-ups (-rss_limit_mb).
#include "logpsm/core/error.h"
#include "logpsm/scene/gltf_loader.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace {

namespace fs = std::filesystem;

fs::path make_folder() {
  std::string templ = (fs::temp_directory_path() / "logpsm-gltf-fuzz-XXXXXX").string();
  if (!mkdtemp(templ.data())) std::abort();
  const fs::path folder = templ;
  // buffer.bin: the 8 corners of the unit cube as float VEC3 (bytes 0-95), then 36 uint16
  // indices (bytes 96-167), for inputs that name an external buffer "buffer.bin".
  std::ofstream bin(folder / "buffer.bin", std::ios::binary);
  for (int v = 0; v < 8; ++v) {
    const float p[3] = {float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)};
    bin.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  for (int i = 0; i < 36; ++i) {
    const uint16_t index = uint16_t(i % 8);
    bin.write(reinterpret_cast<const char*>(&index), sizeof index);
  }
  return folder;
}

// The folder lives as long as the fuzzing process and is removed when it exits normally
// (-max_total_time, -runs, a finished corpus replay): runs by the thousand (fork mode, CI)
// otherwise leave one folder each behind in the temporary directory.
class FuzzFolder {
 public:
  FuzzFolder() : path_(make_folder()) {}
  FuzzFolder(const FuzzFolder&) = delete;
  FuzzFolder& operator=(const FuzzFolder&) = delete;
  ~FuzzFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const fs::path& folder() {
  static const FuzzFolder f;
  return f.path();
}

void write_file(const fs::path& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

void load(const fs::path& path) {
  try {
    logpsm::GltfSceneSize counted;
    const logpsm::Scene scene = logpsm::load_gltf(path, [&](const logpsm::GltfSceneSize& s) {
      if (s.counted) counted = s;
    });
    // What later stages rely on (gltf_loader.h): indices in range, a non-empty result.
    if (scene.triangles.empty()) std::abort();
    // The memory check's counts bound what was loaded (apps/memory_limit.h relies on it).
    if (!counted.counted || double(scene.triangles.size()) > counted.triangles ||
        double(scene.positions.size()) > counted.vertices)
      std::abort();
    for (const auto& t : scene.triangles)
      if (t.x >= scene.positions.size() || t.y >= scene.positions.size() ||
          t.z >= scene.positions.size())
        std::abort();
  } catch (const logpsm::InputError&) {
    // Refused with a message: the intended outcome for malformed input.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path gltf = folder() / "fuzz.gltf";
  const fs::path glb = folder() / "fuzz.glb";
  write_file(gltf, data, size);
  load(gltf);
  write_file(glb, data, size);
  load(glb);
  return 0;
}

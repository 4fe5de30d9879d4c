// The glTF loader against real files (assimp-testmodels) and small files generated here, one
// malformation each. Every refusal must be one InputError starting with the path as given.
#include "logpsm/scene/gltf_loader.h"

#include "logpsm/core/error.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

namespace logpsm {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

fs::path model(const std::string& relative) {
  return fs::path(LOGPSM_ASSIMP_MODELS) / "glTF2" / relative;
}

std::vector<unsigned char> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(size));
}

void write_text(const fs::path& path, const std::string& text) {
  write_bytes(path, text.data(), text.size());
}

bool has_warning(const Scene& scene, const std::string& part) {
  for (const std::string& w : scene.warnings) {
    if (w.find(part) != std::string::npos) return true;
  }
  return false;
}

// Loads `file`, expecting an InputError that starts with the path and contains every keyword.
void expect_refused(const fs::path& file, const std::vector<std::string>& keywords) {
  SCOPED_TRACE(file.string());
  try {
    const Scene scene = load_gltf(file);
    ADD_FAILURE() << "loaded " << scene.triangle_count() << " triangles, expected a refusal";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    for (const std::string& keyword : keywords) {
      EXPECT_NE(message.find(keyword), std::string::npos)
          << "message lacks \"" << keyword << "\": " << message;
    }
  }
}

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("logpsm-gltf-" + std::to_string(::getpid()) + "-" +
                                         info->test_suite_name() + "-" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A small glTF document with one binary buffer that tests append data to and then break.
class GltfBuilder {
 public:
  GltfBuilder() {
    doc_ = {{"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", json::array({{{"nodes", json::array()}}})},
            {"nodes", json::array()},
            {"meshes", json::array()},
            {"accessors", json::array()},
            {"bufferViews", json::array()},
            {"buffers", json::array({{{"uri", "data.bin"}, {"byteLength", 0}}})}};
  }

  json& doc() { return doc_; }

  // Appends raw bytes as a new bufferView (4-byte aligned); returns its index.
  int add_view(const void* data, size_t size, size_t stride = 0) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    const size_t offset = bin_.size();
    const auto* bytes = static_cast<const unsigned char*>(data);
    bin_.insert(bin_.end(), bytes, bytes + size);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (stride != 0) view["byteStride"] = stride;
    doc_["bufferViews"].push_back(view);
    doc_["buffers"][0]["byteLength"] = bin_.size();
    return int(doc_["bufferViews"].size()) - 1;
  }

  int add_accessor(int view, int component_type, size_t count, const std::string& type) {
    doc_["accessors"].push_back({{"bufferView", view},
                                 {"componentType", component_type},
                                 {"count", count},
                                 {"type", type}});
    return int(doc_["accessors"].size()) - 1;
  }

  int add_positions(const std::vector<float>& xyz) {
    return add_accessor(add_view(xyz.data(), xyz.size() * 4), 5126, xyz.size() / 3, "VEC3");
  }

  int add_indices(const std::vector<uint16_t>& indices) {
    return add_accessor(add_view(indices.data(), indices.size() * 2), 5123, indices.size(),
                        "SCALAR");
  }

  // A mesh with one primitive; indices < 0 for a non-indexed primitive. Returns the mesh index.
  int add_mesh(int positions, int indices, int mode = 4) {
    json primitive = {{"attributes", {{"POSITION", positions}}}, {"mode", mode}};
    if (indices >= 0) primitive["indices"] = indices;
    doc_["meshes"].push_back({{"primitives", json::array({primitive})}});
    return int(doc_["meshes"].size()) - 1;
  }

  // A node; listed in scene 0 when root. Returns its index.
  int add_node(json node, bool root = true) {
    doc_["nodes"].push_back(std::move(node));
    const int index = int(doc_["nodes"].size()) - 1;
    if (root) doc_["scenes"][0]["nodes"].push_back(index);
    return index;
  }

  // The usual test subject: two triangles (a unit square in z = 0), one root node.
  void add_square() {
    const int positions = add_positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    const int indices = add_indices({0, 1, 2, 0, 2, 3});
    add_node({{"mesh", add_mesh(positions, indices)}});
  }

  fs::path write(const fs::path& dir, const std::string& name = "scene.gltf",
                 const std::string& json_text = "") const {
    write_bytes(dir / "data.bin", bin_.data(), bin_.size());
    const fs::path file = dir / name;
    write_text(file, json_text.empty() ? doc_.dump(1) : json_text);
    return file;
  }

 private:
  json doc_;
  std::vector<unsigned char> bin_;
};

// ---------------------------------------------------------------------------------------------
// Real models.

// The triangle count the engine's accessors imply, and how many of those triangles repeat a
// vertex index, read straight from the GLB's JSON and BIN chunks (not through tinygltf).
struct ImpliedCounts {
  size_t triangles = 0;
  size_t repeated_index = 0;
};

ImpliedCounts implied_counts(const fs::path& glb) {
  const std::vector<unsigned char> bytes = read_bytes(glb);
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  const uint32_t json_length = u32(12);
  const json doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_length);
  const size_t bin_start = 20 + json_length + 8;  // after the BIN chunk's header
  ImpliedCounts counts;
  std::function<void(int)> visit = [&](int node_index) {
    const json& node = doc["nodes"][size_t(node_index)];
    if (node.contains("mesh")) {
      for (const json& prim : doc["meshes"][node["mesh"].get<size_t>()]["primitives"]) {
        EXPECT_EQ(prim.value("mode", 4), 4) << "the test only counts TRIANGLES";
        const json& acc = doc["accessors"][prim["indices"].get<size_t>()];
        const json& view = doc["bufferViews"][acc["bufferView"].get<size_t>()];
        const size_t count = acc["count"];
        const int component = acc["componentType"];
        const size_t size = component == 5121 ? 1 : component == 5123 ? 2 : 4;
        const size_t stride = view.value("byteStride", size);
        const size_t first =
            bin_start + view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0));
        auto index = [&](size_t i) {
          uint32_t v = 0;
          std::memcpy(&v, bytes.data() + first + i * stride, size);  // little-endian
          return v;
        };
        counts.triangles += count / 3;
        for (size_t t = 0; t + 2 < count; t += 3) {
          const uint32_t a = index(t), b = index(t + 1), c = index(t + 2);
          if (a == b || b == c || a == c) ++counts.repeated_index;
        }
      }
    }
    for (const json& child : node.value("children", json::array())) visit(child.get<int>());
  };
  for (const json& root : doc["scenes"][doc.value("scene", 0)]["nodes"]) visit(root.get<int>());
  return counts;
}

TEST(GltfLoader, EngineTriangleCountMatchesItsAccessorsMinusZeroArea) {
  const fs::path file = model("2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  const ImpliedCounts implied = implied_counts(file);
  const Scene scene = load_gltf(file);
  EXPECT_GT(implied.repeated_index, 0u);
  EXPECT_EQ(scene.triangle_count(), implied.triangles - implied.repeated_index);
  EXPECT_TRUE(has_warning(
      scene, "dropped " + std::to_string(implied.repeated_index) + " zero-area triangles"));
  EXPECT_EQ(scene.name, "2CylinderEngine.glb");
  EXPECT_FALSE(scene.bounds.empty());
  for (const glm::uvec3& t : scene.triangles) {
    ASSERT_LT(glm::max(t.x, glm::max(t.y, t.z)), scene.positions.size());
  }
  for (const glm::vec3& p : scene.positions) {
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  }
}

TEST(GltfLoader, TexturedBoxLoadsWithoutDecodingImages) {
  for (const char* name :
       {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
        "BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
    SCOPED_TRACE(name);
    const Scene scene = load_gltf(model(name));
    EXPECT_EQ(scene.triangle_count(), 12u);
    // The box spans [-0.5, 0.5]^3 before its root node's rotation, which keeps that cube.
    EXPECT_NEAR(scene.bounds.lo.x, -0.5, 1e-6);
    EXPECT_NEAR(scene.bounds.hi.y, 0.5, 1e-6);
  }
}

TEST(GltfLoader, MissingOrCorruptTextureDoesNotFailTheLoad) {
  TempDir dir;
  const fs::path source = model("BoxTextured-glTF");
  fs::copy_file(source / "BoxTextured.gltf", dir.path() / "BoxTextured.gltf");
  fs::copy_file(source / "BoxTextured0.bin", dir.path() / "BoxTextured0.bin");
  const Scene missing = load_gltf(dir.path() / "BoxTextured.gltf");
  EXPECT_EQ(missing.triangle_count(), 12u);
  EXPECT_TRUE(has_warning(missing, "CesiumLogoFlat.png"));

  write_text(dir.path() / "CesiumLogoFlat.png", "this is not a PNG");
  const Scene corrupt = load_gltf(dir.path() / "BoxTextured.gltf");
  EXPECT_EQ(corrupt.triangle_count(), 12u);
}

TEST(GltfLoader, AssimpCamerasFile) {
  const Scene scene = load_gltf(model("cameras/Cameras.gltf"));
  EXPECT_EQ(scene.triangle_count(), 2u);
  ASSERT_TRUE(scene.camera.has_value());
  EXPECT_NEAR(glm::length(scene.camera->eye - Vec3(0.5, 0.5, 3.0)), 0, 1e-12);
  EXPECT_NEAR(glm::length(scene.camera->forward - Vec3(0, 0, -1)), 0, 1e-12);
  EXPECT_NEAR(glm::length(scene.camera->up - Vec3(0, 1, 0)), 0, 1e-12);
  EXPECT_DOUBLE_EQ(scene.camera->fov_y, 0.7);
  EXPECT_DOUBLE_EQ(scene.camera->near, 0.01);
  EXPECT_DOUBLE_EQ(scene.camera->far, 100);
  EXPECT_TRUE(has_warning(scene, "orthographic camera 1 ignored"));
  EXPECT_FALSE(scene.light.has_value());
}

TEST(GltfLoader, RefusesAssimpMalformedModels) {
  expect_refused(
      model("IndexOutOfRange/IndexOutOfRange.gltf"),
      {"accessor 0 (indices of mesh 0 primitive 0): index", "out of range (vertex count 24)"});
  expect_refused(model("IndexOutOfRange/AllIndicesOutOfRange.gltf"),
                 {"indices of mesh 0 primitive 0", "out of range"});
  expect_refused(model("BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb"),
                 {"positions of mesh 0 primitive 0", "not finite"});
  expect_refused(model("IncorrectVertexArrays/Cube.gltf"),
                 {"bufferView 2", "past the end of buffer 0"});
  expect_refused(model("MissingBin/BoxTextured.gltf"),
                 {"buffer 0", "BoxTextured0.bin", "not found"});
  expect_refused(model("RecursiveNodes/RecursiveNodes.gltf"), {"node 0", "cycle"});
  expect_refused(model("SchemaFailures/sceneWrongType.gltf"),
                 {"scene: expected a non-negative integer", "hello"});
  expect_refused(model("draco/2CylinderEngine.gltf"),
                 {"extensionsRequired", "KHR_draco_mesh_compression", "not supported"});
}

TEST(GltfLoader, RefusesAssimpWrongTypes) {
  expect_refused(model("wrongTypes/badArray.gltf"), {"meshes[0].primitives", "an array"});
  expect_refused(model("wrongTypes/badExtension.gltf"), {"KHR_texture_transform", "an object"});
  expect_refused(model("wrongTypes/badNumber.gltf"), {"normalTexture.scale", "a number"});
  expect_refused(model("wrongTypes/badObject.gltf"), {"pbrMetallicRoughness", "an object"});
  expect_refused(model("wrongTypes/badString.gltf"), {"scenes[0].name", "a string", "42"});
  expect_refused(model("wrongTypes/badUint.gltf"),
                 {"baseColorTexture.index", "a non-negative integer", "-1"});
}

// Neither file is "no scene but valid nodes": NoScene names scene 0 without any scenes, and
// SceneWithoutNodes has an empty scene. Both are refused.
TEST(GltfLoader, RefusesAssimpNoRootNodeCases) {
  expect_refused(model("TestNoRootNode/NoScene.gltf"), {"default scene 0", "no scenes"});
  expect_refused(model("TestNoRootNode/SceneWithoutNodes.gltf"),
                 {"no triangles in the default scene"});
}

// ---------------------------------------------------------------------------------------------
// Containers and JSON.

TEST(GltfLoader, RefusesTruncatedAndForeignContainers) {
  TempDir dir;
  const std::vector<unsigned char> glb =
      read_bytes(model("BoxTextured-glTF-Binary/BoxTextured.glb"));
  ASSERT_GT(glb.size(), 100u);
  write_bytes(dir.path() / "half.glb", glb.data(), glb.size() / 2);
  expect_refused(dir.path() / "half.glb", {"truncated GLB"});
  write_bytes(dir.path() / "header.glb", glb.data(), 10);
  expect_refused(dir.path() / "header.glb", {"truncated GLB"});
  write_text(dir.path() / "text.glb", "{\"asset\": {\"version\": \"2.0\"}}");
  expect_refused(dir.path() / "text.glb", {"not a GLB file"});
  write_text(dir.path() / "prose.gltf", "this is not JSON");
  expect_refused(dir.path() / "prose.gltf", {"not valid JSON"});
  write_text(dir.path() / "cut.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  expect_refused(dir.path() / "cut.gltf", {"not valid JSON"});
  write_text(dir.path() / "empty.gltf", "");
  expect_refused(dir.path() / "empty.gltf", {"not valid JSON"});
  expect_refused(dir.path() / "absent.gltf", {"file not found"});
}

TEST(GltfLoader, RefusesOtherVersionsAndUnsupportedRequiredExtensions) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  b.doc()["asset"]["version"] = "1.0";
  expect_refused(b.write(dir.path(), "v1.gltf"), {"asset.version", "1.0"});
  b.doc()["asset"]["version"] = "2.0";
  b.doc()["extensionsRequired"] = {"EXT_meshopt_compression"};
  expect_refused(b.write(dir.path(), "meshopt.gltf"), {"EXT_meshopt_compression"});
  // Extensions that leave geometry alone are fine even when required.
  b.doc()["extensionsRequired"] = {"KHR_materials_unlit", "KHR_texture_transform"};
  b.doc()["extensionsUsed"] = {"KHR_materials_unlit", "KHR_texture_transform"};
  EXPECT_EQ(load_gltf(b.write(dir.path(), "unlit.gltf")).triangle_count(), 2u);
  b.doc().erase("asset");
  expect_refused(b.write(dir.path(), "noasset.gltf"), {"asset: required property missing"});
}

// ---------------------------------------------------------------------------------------------
// URIs.

TEST(GltfLoader, RefusesUrisOutsideTheSceneFolder) {
  TempDir dir;
  fs::create_directories(dir.path() / "scene");
  GltfBuilder b;
  b.add_square();
  b.write(dir.path());  // data.bin exists one level up, so only the check can refuse it
  fs::copy_file(dir.path() / "data.bin", dir.path() / "scene" / "data.bin");
  const fs::path folder = dir.path() / "scene";

  b.doc()["buffers"][0]["uri"] = "../data.bin";
  expect_refused(b.write(folder, "up.gltf"), {"buffer 0", "../data.bin", "leaves the scene"});
  b.doc()["buffers"][0]["uri"] = "sub/../../data.bin";
  expect_refused(b.write(folder, "updown.gltf"), {"leaves the scene"});
  b.doc()["buffers"][0]["uri"] = "%2e%2e/data.bin";
  expect_refused(b.write(folder, "encoded.gltf"), {"leaves the scene"});
  b.doc()["buffers"][0]["uri"] = (dir.path() / "data.bin").string();
  expect_refused(b.write(folder, "absolute.gltf"), {"buffer 0", "absolute"});
  b.doc()["buffers"][0]["uri"] = "file:///etc/hostname";
  expect_refused(b.write(folder, "file.gltf"), {"scheme \"file:\""});
  b.doc()["buffers"][0]["uri"] = "https://example.com/data.bin";
  expect_refused(b.write(folder, "https.gltf"), {"scheme \"https:\""});
  // Images are checked the same way, although they are never read for geometry.
  b.doc()["buffers"][0]["uri"] = "data.bin";
  b.doc()["images"] = {{{"uri", "../texture.png"}}};
  expect_refused(b.write(folder, "image.gltf"), {"image 0", "leaves the scene"});
  b.doc().erase("images");
  // "./" and inner ".." that stay inside are fine.
  fs::create_directories(folder / "sub");
  b.doc()["buffers"][0]["uri"] = "./sub/../data.bin";
  EXPECT_EQ(load_gltf(b.write(folder, "inside.gltf")).triangle_count(), 2u);
}

TEST(GltfLoader, RefusesMissingBufferAndLoadsDataUri) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  b.doc()["buffers"][0]["uri"] = "nowhere.bin";
  expect_refused(b.write(dir.path(), "missing.gltf"), {"buffer 0", "nowhere.bin", "not found"});
  // The same bytes as a base64 data: URI.
  const std::vector<unsigned char> bin = [&] {
    b.doc()["buffers"][0]["uri"] = "data.bin";
    b.write(dir.path());
    return read_bytes(dir.path() / "data.bin");
  }();
  static const char* kBase64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string encoded;
  for (size_t i = 0; i < bin.size(); i += 3) {
    const uint32_t n = uint32_t(bin[i]) << 16 | (i + 1 < bin.size() ? bin[i + 1] << 8 : 0) |
                       (i + 2 < bin.size() ? bin[i + 2] : 0);
    encoded += kBase64[n >> 18 & 63];
    encoded += kBase64[n >> 12 & 63];
    encoded += i + 1 < bin.size() ? kBase64[n >> 6 & 63] : '=';
    encoded += i + 2 < bin.size() ? kBase64[n & 63] : '=';
  }
  b.doc()["buffers"][0]["uri"] = "data:application/octet-stream;base64," + encoded;
  fs::remove(dir.path() / "data.bin");
  const fs::path file = dir.path() / "embedded.gltf";
  write_text(file, b.doc().dump());
  EXPECT_EQ(load_gltf(file).triangle_count(), 2u);
}

// ---------------------------------------------------------------------------------------------
// Byte ranges and accessor types.

TEST(GltfLoader, RefusesByteRangesPastTheirContainer) {
  TempDir dir;
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["bufferViews"][1]["byteLength"] = 400;
    expect_refused(b.write(dir.path(), "view.gltf"), {"bufferView 1", "past the end of buffer 0"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][0]["byteOffset"] = 4;
    expect_refused(
        b.write(dir.path(), "offset.gltf"),
        {"accessor 0 (positions of mesh 0 primitive 0)", "past the end of bufferView 0"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][1]["count"] = 7;
    expect_refused(b.write(dir.path(), "count.gltf"),
                   {"accessor 1 (indices of mesh 0 primitive 0)", "past the end of bufferView 1"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][0]["count"] = 0;
    expect_refused(b.write(dir.path(), "zero.gltf"), {"accessor 0", "count is 0"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["bufferViews"][0]["byteStride"] = 8;
    expect_refused(b.write(dir.path(), "stride.gltf"),
                   {"byteStride 8", "smaller than the element"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["bufferViews"][0]["buffer"] = 3;
    expect_refused(b.write(dir.path(), "buffer.gltf"), {"bufferView 0", "buffer 3 out of range"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][0]["bufferView"] = 9;
    expect_refused(b.write(dir.path(), "viewindex.gltf"), {"bufferView 9 out of range"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["meshes"][0]["primitives"][0]["indices"] = 12;
    expect_refused(b.write(dir.path(), "accindex.gltf"), {"indices accessor out of bounds"});
  }
}

TEST(GltfLoader, RefusesWrongAccessorTypesAndSparse) {
  TempDir dir;
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][0]["type"] = "VEC2";
    expect_refused(b.write(dir.path(), "vec2.gltf"), {"positions", "wrong type VEC2 FLOAT"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][0]["componentType"] = 5123;
    expect_refused(b.write(dir.path(), "ushortpos.gltf"), {"positions", "UNSIGNED_SHORT"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][1]["componentType"] = 5126;
    b.doc()["accessors"][1]["count"] = 3;  // 12 bytes of floats
    expect_refused(b.write(dir.path(), "floatidx.gltf"), {"indices", "wrong type SCALAR FLOAT"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["accessors"][1]["componentType"] = 5122;
    expect_refused(b.write(dir.path(), "shortidx.gltf"), {"indices", "SHORT"});
  }
  {
    GltfBuilder b;
    b.add_square();
    const uint16_t sparse_indices[] = {1};
    const float sparse_values[] = {5, 5, 5};
    const int iv = b.add_view(sparse_indices, sizeof sparse_indices);
    const int vv = b.add_view(sparse_values, sizeof sparse_values);
    b.doc()["accessors"][0]["sparse"] = {{"count", 1},
                                         {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                         {"values", {{"bufferView", vv}}}};
    expect_refused(b.write(dir.path(), "sparse.gltf"), {"sparse", "not supported"});
  }
}

TEST(GltfLoader, RefusesNonFinitePositionsAndIndicesOutOfRange) {
  TempDir dir;
  {
    GltfBuilder b;
    const int positions = b.add_positions({0, 0, 0, 1, 0, 0, 0, NAN, 0});
    b.add_node({{"mesh", b.add_mesh(positions, -1)}});
    expect_refused(b.write(dir.path(), "nan.gltf"), {"accessor 0", "vertex 2 is not finite"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.add_node({{"mesh", b.add_mesh(0, b.add_indices({0, 1, 4}))}});
    expect_refused(b.write(dir.path(), "index.gltf"),
                   {"accessor 2 (indices of mesh 1 primitive 0): index 4 out of range (vertex "
                    "count 4)"});
  }
  {
    // Finite in the file, infinite as float in world space.
    GltfBuilder b;
    b.add_square();
    b.doc()["nodes"][0]["scale"] = {1e300, 1, 1};
    expect_refused(b.write(dir.path(), "overflow.gltf"), {"node 0", "not finite in world space"});
  }
}

// ---------------------------------------------------------------------------------------------
// Nodes.

TEST(GltfLoader, RefusesBadNodeTransforms) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  const std::string good = b.doc().dump();
  auto with_node0 = [&](const std::string& property, const std::string& value_text) {
    json doc = json::parse(good);
    doc["nodes"][0][property] = "@VALUE@";
    std::string text = doc.dump();
    text.replace(text.find("\"@VALUE@\""), 9, value_text);
    return text;
  };
  // JSON has no literal for infinity, and an overflowing number is refused as invalid JSON, so a
  // non-finite node transform cannot reach the transform checks from a file.
  expect_refused(b.write(dir.path(), "infmatrix.gltf",
                         with_node0("matrix", "[1,0,0,0, 0,1,0,0, 0,0,1,0, 1e999,0,0,1]")),
                 {"not valid JSON", "1e999"});
  expect_refused(b.write(dir.path(), "inftrans.gltf", with_node0("translation", "[0,-1e999,0]")),
                 {"not valid JSON", "1e999"});
  expect_refused(b.write(dir.path(), "projective.gltf",
                         with_node0("matrix", "[1,0,0,0, 0,1,0,0, 0,0,1,-1, 0,0,0,1]")),
                 {"node 0", "not affine"});
  expect_refused(b.write(dir.path(), "zeroquat.gltf", with_node0("rotation", "[0,0,0,0]")),
                 {"node 0", "zero quaternion"});
  expect_refused(b.write(dir.path(), "short.gltf", with_node0("matrix", "[1,0,0,0]")),
                 {"nodes[0].matrix", "16 elements"});
  json both = json::parse(good);
  both["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  both["nodes"][0]["translation"] = {1, 0, 0};
  expect_refused(b.write(dir.path(), "both.gltf", both.dump()), {"both matrix and"});
}

TEST(GltfLoader, RefusesNodeCyclesSharedNodesAndBadIndices) {
  TempDir dir;
  {
    GltfBuilder b;
    b.add_square();
    b.add_node({{"children", {0}}}, false);  // node 1, not a root
    b.doc()["nodes"][0]["children"] = {1};
    expect_refused(b.write(dir.path(), "cycle.gltf"), {"node 0 is reached twice", "cycle"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.add_node({{"children", {0}}});  // node 0 is also a root
    expect_refused(b.write(dir.path(), "shared.gltf"), {"node 0 is reached twice"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["nodes"][0]["children"] = {0};
    expect_refused(b.write(dir.path(), "self.gltf"), {"node 0 is reached twice from node 0"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["scenes"][0]["nodes"].push_back(7);
    expect_refused(b.write(dir.path(), "rootindex.gltf"), {"refers to node 7, out of range"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["nodes"][0]["children"] = {3};
    expect_refused(b.write(dir.path(), "childindex.gltf"), {"node 0 refers to node 3"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["nodes"][0]["mesh"] = 5;
    expect_refused(b.write(dir.path(), "meshindex.gltf"), {"mesh 5 out of range"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["scene"] = 2;
    expect_refused(b.write(dir.path(), "sceneindex.gltf"), {"default scene 2 out of range"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["meshes"][0]["primitives"] = json::array();
    expect_refused(b.write(dir.path(), "noprims.gltf"), {"mesh 0: has no primitives"});
  }
  {
    GltfBuilder b;
    b.add_square();
    b.doc()["meshes"][0]["primitives"][0]["mode"] = 9;
    expect_refused(b.write(dir.path(), "mode9.gltf"), {"unknown mode 9"});
  }
}

TEST(GltfLoader, ComposesTrsDownTheTree) {
  TempDir dir;
  GltfBuilder b;
  const int positions = b.add_positions({1, 0, 0, 0, 0, 0, 0, 0, 1});
  const int mesh = b.add_mesh(positions, -1);
  const double s = std::sqrt(0.5);
  // Child: scale x by 2, then rotate 90 degrees about +z (glTF quaternion x, y, z, w).
  const int child =
      b.add_node({{"mesh", mesh}, {"rotation", {0, 0, s, s}}, {"scale", {2, 1, 1}}}, false);
  b.add_node({{"translation", {10, 0, 0}}, {"children", {child}}});
  // A matrix node (column-major, translation in elements 12..14) with the same mesh.
  b.add_node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}}});
  const Scene scene = load_gltf(b.write(dir.path()));
  ASSERT_EQ(scene.triangle_count(), 2u);
  ASSERT_EQ(scene.positions.size(), 6u);
  // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> translate (10,2,0).
  EXPECT_NEAR(scene.positions[0].x, 10, 1e-6);
  EXPECT_NEAR(scene.positions[0].y, 2, 1e-6);
  EXPECT_NEAR(scene.positions[0].z, 0, 1e-6);
  // (0,0,1) is unchanged by the scale and rotation.
  EXPECT_NEAR(glm::length(glm::dvec3(scene.positions[2]) - glm::dvec3(10, 0, 1)), 0, 1e-6);
  EXPECT_NEAR(glm::length(glm::dvec3(scene.positions[3]) - glm::dvec3(2, 2, 3)), 0, 1e-6);
  EXPECT_NEAR(scene.bounds.lo.x, 1, 1e-6);
  EXPECT_NEAR(scene.bounds.hi.x, 10, 1e-6);
  EXPECT_NEAR(scene.bounds.hi.z, 4, 1e-6);  // (0,0,1) + (1,2,3)
}

TEST(GltfLoader, NoScenesLoadsAllRootNodes) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  b.add_node({{"mesh", 0}, {"children", {2}}});
  b.add_node({{"mesh", 0}}, false);
  b.doc().erase("scene");
  b.doc().erase("scenes");
  const Scene scene = load_gltf(b.write(dir.path()));
  EXPECT_EQ(scene.triangle_count(), 6u);  // roots 0 and 1, and node 2 through node 1
  EXPECT_TRUE(has_warning(scene, "no scenes: loaded all 2 root nodes"));
}

TEST(GltfLoader, DefaultSceneIsTheOneLoaded) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  b.doc()["scenes"].push_back({{"nodes", {0}}});
  b.doc()["scenes"][1]["nodes"].push_back(b.add_node({{"mesh", 0}}, false));
  b.doc()["scene"] = 1;
  EXPECT_EQ(load_gltf(b.write(dir.path(), "one.gltf")).triangle_count(), 4u);
  b.doc().erase("scene");
  const Scene first = load_gltf(b.write(dir.path(), "none.gltf"));
  EXPECT_EQ(first.triangle_count(), 2u);
  EXPECT_TRUE(has_warning(first, "no default scene: loaded scene 0 of 2"));
}

// ---------------------------------------------------------------------------------------------
// Primitive modes and index formats.

TEST(GltfLoader, StripsFansAndIgnoredModes) {
  TempDir dir;
  GltfBuilder b;
  // Five vertices along a zig-zag: a strip of 3 triangles, a fan of 3.
  const int positions = b.add_positions({0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0});
  b.add_node({{"mesh", b.add_mesh(positions, -1, 5)}});
  const Scene strip = load_gltf(b.write(dir.path(), "strip.gltf"));
  ASSERT_EQ(strip.triangle_count(), 3u);
  EXPECT_EQ(strip.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(strip.triangles[1], glm::uvec3(2, 1, 3));  // odd triangles swap to keep the winding
  EXPECT_EQ(strip.triangles[2], glm::uvec3(2, 3, 4));

  b.doc()["meshes"][0]["primitives"][0]["mode"] = 6;
  const Scene fan = load_gltf(b.write(dir.path(), "fan.gltf"));
  ASSERT_EQ(fan.triangle_count(), 3u);
  EXPECT_EQ(fan.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(fan.triangles[2], glm::uvec3(0, 3, 4));

  // A LINES primitive next to the strip: skipped with a warning, the strip still loads.
  b.doc()["meshes"][0]["primitives"][0]["mode"] = 5;
  b.doc()["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", positions}}}, {"mode", 1}});
  const Scene lines = load_gltf(b.write(dir.path(), "lines.gltf"));
  EXPECT_EQ(lines.triangle_count(), 3u);
  EXPECT_TRUE(has_warning(lines, "mesh 0 primitive 1: mode LINES ignored"));
  EXPECT_EQ(lines.positions.size(), 5u);  // the shared POSITION accessor is read once

  // Only lines: nothing to draw.
  b.doc()["meshes"][0]["primitives"].erase(0);
  expect_refused(b.write(dir.path(), "onlylines.gltf"), {"no triangles in the default scene"});
}

// The size check sees the file's size first, then the counts the scene will have: an upper
// bound on the triangles (zero-area ones are dropped later) before any is decoded.
TEST(GltfLoader, SizeCheckSeesTheCountsBeforeDecoding) {
  const fs::path file = model("2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  std::vector<GltfSceneSize> seen;
  const Scene scene = load_gltf(file, [&](const GltfSceneSize& s) { seen.push_back(s); });
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_FALSE(seen[0].counted);
  EXPECT_EQ(seen[0].file_bytes, fs::file_size(file));
  EXPECT_TRUE(seen[1].counted);
  EXPECT_EQ(seen[1].triangles, double(implied_counts(file).triangles));
  EXPECT_GE(seen[1].triangles, double(scene.triangle_count()));
  EXPECT_EQ(seen[1].vertices, double(scene.positions.size()));

  // Strips, fans and lines, one mesh instanced by two nodes (a third node is unreached).
  TempDir dir;
  GltfBuilder b;
  const int positions = b.add_positions({0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0});
  const int mesh = b.add_mesh(positions, -1, 5);  // a strip of 3
  b.doc()["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", positions}}}, {"mode", 6}});  // a fan of 3
  b.doc()["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", positions}}}, {"mode", 1}});  // lines: none
  b.add_node({{"mesh", mesh}});
  b.add_node({{"mesh", mesh}});
  b.add_node({{"mesh", mesh}}, false);  // in no scene and nobody's child: not loaded
  const fs::path two = b.write(dir.path(), "two.gltf");
  seen.clear();
  const Scene s2 = load_gltf(two, [&](const GltfSceneSize& s) { seen.push_back(s); });
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1].triangles, 12.0);
  EXPECT_EQ(double(s2.triangle_count()), 12.0);
  EXPECT_EQ(seen[1].vertices, 10.0);  // the shared POSITION accessor once per instance

  // A check that throws stops the load.
  EXPECT_THROW(load_gltf(two,
                         [](const GltfSceneSize& s) {
                           if (s.counted && s.triangles > 10) throw InputError("too large");
                         }),
               InputError);
}

TEST(GltfLoader, LeftoverVerticesAndZeroAreaTriangles) {
  TempDir dir;
  GltfBuilder b;
  const int positions = b.add_positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  b.add_node({{"mesh", b.add_mesh(positions, -1)}});  // 4 vertices: one triangle, one left over
  const Scene leftover = load_gltf(b.write(dir.path(), "leftover.gltf"));
  EXPECT_EQ(leftover.triangle_count(), 1u);
  EXPECT_TRUE(has_warning(leftover, "1 vertices left over"));

  GltfBuilder d;
  const int p = d.add_positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  d.add_node({{"mesh", d.add_mesh(p, d.add_indices({0, 1, 2, 0, 0, 1, 2, 1, 2}))}});
  const Scene degenerate = load_gltf(d.write(dir.path(), "degenerate.gltf"));
  EXPECT_EQ(degenerate.triangle_count(), 1u);
  EXPECT_TRUE(has_warning(degenerate, "dropped 2 zero-area triangles"));
}

TEST(GltfLoader, ByteStrideAndIndexComponentTypes) {
  TempDir dir;
  GltfBuilder b;
  // Interleaved: position then a 3-float normal, stride 24.
  const float interleaved[] = {0, 0, 0, 9, 9, 9, 4, 0, 0, 9, 9, 9, 0, 5, 0, 9, 9, 9};
  const int positions =
      b.add_accessor(b.add_view(interleaved, sizeof interleaved, 24), 5126, 3, "VEC3");
  const uint8_t bytes[] = {2, 1, 0};
  const int byte_indices = b.add_accessor(b.add_view(bytes, 3), 5121, 3, "SCALAR");
  const uint32_t ints[] = {0, 1, 2};
  const int int_indices = b.add_accessor(b.add_view(ints, sizeof ints), 5125, 3, "SCALAR");
  b.add_node({{"mesh", b.add_mesh(positions, byte_indices)}});
  b.add_node({{"mesh", b.add_mesh(positions, int_indices)}});
  const Scene scene = load_gltf(b.write(dir.path()));
  ASSERT_EQ(scene.triangle_count(), 2u);
  EXPECT_EQ(scene.positions[1], glm::vec3(4, 0, 0));
  EXPECT_EQ(scene.positions[2], glm::vec3(0, 5, 0));
  EXPECT_EQ(scene.triangles[0], glm::uvec3(2, 1, 0));
  EXPECT_EQ(scene.triangles[1], glm::uvec3(3, 4, 5));
  EXPECT_DOUBLE_EQ(scene.bounds.hi.x, 4);
  EXPECT_DOUBLE_EQ(scene.bounds.hi.y, 5);
  EXPECT_DOUBLE_EQ(scene.bounds.hi.z, 0);
}

// ---------------------------------------------------------------------------------------------
// Cameras and lights.

TEST(GltfLoader, ReadsCameraAndDirectionalLight) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  const double s = std::sqrt(0.5);
  b.doc()["cameras"] = {
      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.25}, {"zfar", 40}}}}};
  b.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc()["extensions"] = {
      {"KHR_lights_punctual", {{"lights", {{{"type", "directional"}}, {{"type", "point"}}}}}}};
  // Camera turned 90 degrees about +y: it looks down -x.
  b.add_node({{"camera", 0}, {"translation", {0, 1, 5}}, {"rotation", {0, s, 0, s}}});
  // Light turned -90 degrees about +x under a parent: its -z points down.
  const int light = b.add_node(
      {{"rotation", {-s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
      false);
  b.add_node({{"translation", {3, 3, 3}}, {"children", {light}}});
  b.add_node(
      {{"translation", {7, 8, 9}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  const Scene scene = load_gltf(b.write(dir.path()));
  ASSERT_TRUE(scene.camera.has_value());
  EXPECT_NEAR(glm::length(scene.camera->eye - Vec3(0, 1, 5)), 0, 1e-12);
  EXPECT_NEAR(glm::length(scene.camera->forward - Vec3(-1, 0, 0)), 0, 1e-12);
  EXPECT_NEAR(glm::length(scene.camera->up - Vec3(0, 1, 0)), 0, 1e-12);
  EXPECT_DOUBLE_EQ(scene.camera->fov_y, 0.5);
  EXPECT_DOUBLE_EQ(scene.camera->near, 0.25);
  EXPECT_DOUBLE_EQ(scene.camera->far, 40);
  ASSERT_TRUE(scene.light.has_value());  // the first light met, not the point light after it
  EXPECT_EQ(scene.light->kind, LightKind::directional);
  EXPECT_NEAR(glm::length(scene.light->direction - Vec3(0, -1, 0)), 0, 1e-12);
}

TEST(GltfLoader, PointAndSpotLightsAndCameraWithoutZfar) {
  TempDir dir;
  GltfBuilder b;
  b.add_square();
  b.doc()["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 0.5}}}}};
  b.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc()["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights", {{{"type", "spot"}, {"spot", {{"outerConeAngle", 0.5}}}}}}}}};
  b.add_node({{"camera", 0}, {"translation", {0, 0, 10}}});
  b.add_node(
      {{"translation", {7, 8, 9}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  const Scene spot = load_gltf(b.write(dir.path(), "spot.gltf"));
  ASSERT_TRUE(spot.light.has_value());
  EXPECT_EQ(spot.light->kind, LightKind::point);
  EXPECT_NEAR(glm::length(spot.light->position - Vec3(7, 8, 9)), 0, 1e-12);
  EXPECT_TRUE(has_warning(spot, "spot light treated as a point light"));
  ASSERT_TRUE(spot.camera.has_value());
  // The square spans [0,1]^2 at z = 0; its farthest corner from (0,0,10) is (1,1,0).
  EXPECT_NEAR(spot.camera->far, 1.01 * std::sqrt(102.0), 1e-9);
  EXPECT_TRUE(has_warning(spot, "no zfar"));

  b.doc()["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 4;
  expect_refused(b.write(dir.path(), "lightindex.gltf"), {"light 4 out of range"});
  b.doc()["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 0;
  b.doc()["nodes"][0]["camera"] = 2;
  expect_refused(b.write(dir.path(), "camindex.gltf"), {"camera 2 out of range"});
  b.doc()["nodes"][0]["camera"] = 0;
  b.doc()["cameras"][0]["perspective"]["znear"] = 0;
  expect_refused(b.write(dir.path(), "znear.gltf"), {"camera 0", "znear"});
  b.doc()["cameras"][0]["perspective"]["znear"] = 1;
  b.doc()["cameras"][0]["perspective"]["zfar"] = 0.5;
  expect_refused(b.write(dir.path(), "zfar.gltf"), {"camera 0", "zfar"});
}

// One line per kind: the location dropped from the kind, numbers in the text ignored for it,
// the first three locations named; a warning without a location counted as it is.
TEST(LoaderWarnings, SummarizedOneLinePerKind) {
  const std::vector<std::string> lines = summarize_warnings(
      {"mesh 0 primitive 1: mode LINES ignored", "mesh 2 primitive 0: mode LINES ignored",
       "mesh 3 primitive 0: mode POINTS ignored", "mesh 4 primitive 2: mode LINES ignored",
       "mesh 5 primitive 0: mode LINES ignored", "node 3: skin not applied",
       "mesh 1 primitive 0: 2 vertices left over after the last triangle, ignored",
       "mesh 6 primitive 0: 1 vertices left over after the last triangle, ignored",
       "dropped 11154 zero-area triangles (repeated vertex indices)", "tinygltf: a note",
       "tinygltf: a note"});
  const std::vector<std::string> want = {
      "mode LINES ignored: 4 times (mesh 0 primitive 1, mesh 2 primitive 0, mesh 4 primitive 2, "
      "...)",
      "mesh 3 primitive 0: mode POINTS ignored",
      "node 3: skin not applied",
      "2 vertices left over after the last triangle, ignored: 2 times (mesh 1 primitive 0, mesh 6 "
      "primitive 0)",
      "dropped 11154 zero-area triangles (repeated vertex indices)",
      "tinygltf: a note: 2 times"};
  EXPECT_EQ(lines, want);
  EXPECT_TRUE(summarize_warnings({}).empty());
}

}  // namespace
}  // namespace logpsm

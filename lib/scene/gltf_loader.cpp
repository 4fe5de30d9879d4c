// glTF 2.0 loading in two passes. tinygltf 2.7 checks little (see docs/dependencies.md), so the
// file is first parsed with nlohmann-json to check JSON types, required properties,
// extensionsRequired and URIs before tinygltf opens anything; then the tinygltf model is checked
// index by index and byte range by byte range while the geometry is read.
#include "logpsm/scene/gltf_loader.h"

#include "logpsm/core/error.h"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string_view>

namespace logpsm {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<unsigned char> read_whole_file(const fs::path& path, const std::string& label) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw file_error(label, fs::exists(path, ec) ? "not a regular file" : "file not found");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(label, "cannot open file");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) throw file_error(label, "cannot read file");
  return bytes;
}

// ---------------------------------------------------------------------------------------------
// GLB container (glTF 2.0 spec, section 4.4): 12-byte header, then a JSON chunk first.

uint32_t read_u32(const std::vector<unsigned char>& bytes, size_t at) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);  // GLB is little-endian, as is every target we build
  return v;
}

std::string_view glb_json_chunk(const std::vector<unsigned char>& bytes, const std::string& label) {
  constexpr uint32_t kMagic = 0x46546C67;      // "glTF"
  constexpr uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
  if (bytes.size() < 4 || read_u32(bytes, 0) != kMagic) {
    throw file_error(label, "not a GLB file (the first 4 bytes are not \"glTF\")");
  }
  if (bytes.size() < 20) {
    throw file_error(label, "truncated GLB: " + std::to_string(bytes.size()) +
                                " bytes, the header and first chunk header need 20");
  }
  const uint32_t version = read_u32(bytes, 4);
  if (version != 2) {
    throw file_error(label, "GLB container version " + std::to_string(version) +
                                " is not supported (glTF 2.0 only)");
  }
  const uint32_t declared = read_u32(bytes, 8);
  if (declared > bytes.size()) {
    throw file_error(label, "truncated GLB: the header declares " + std::to_string(declared) +
                                " bytes, the file has " + std::to_string(bytes.size()));
  }
  const uint32_t chunk_length = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != kJsonChunk) {
    throw file_error(label, "malformed GLB: the first chunk is not the JSON chunk");
  }
  if (uint64_t(chunk_length) + 20 > declared) {
    throw file_error(label, "truncated GLB: the JSON chunk (" + std::to_string(chunk_length) +
                                " bytes) runs past the end of the file");
  }
  return {reinterpret_cast<const char*>(bytes.data()) + 20, chunk_length};
}

// ---------------------------------------------------------------------------------------------
// A small description of the glTF 2.0 JSON schema: enough to refuse values of the wrong type
// (tinygltf silently drops most of them, e.g. "primitives": {} becomes a mesh without
// primitives) and missing required properties. Unknown properties are allowed, as in glTF.

enum class JsonType { any, string, index, uint, number, boolean, object, array };

struct Field;
struct Schema {
  JsonType type = JsonType::any;
  const Schema* items = nullptr;    // array: schema of every element
  std::span<const Field> fields{};  // object: known properties
  const Schema* values = nullptr;   // object: schema of every property value (a dictionary)
  size_t exact_items = 0;           // array: required length, 0 = any
};

struct Field {
  std::string_view name;
  const Schema* schema;
  bool required = false;
};

const char* json_type_name(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return "integer";
  return v.type_name();
}

class SchemaChecker {
 public:
  explicit SchemaChecker(const std::string& label) : label_(label) {}

  void check(const json& v, const Schema& schema, const std::string& where) const {
    switch (schema.type) {
      case JsonType::any:
        return;
      case JsonType::string:
        if (!v.is_string()) fail(where, "a string", v);
        return;
      case JsonType::boolean:
        if (!v.is_boolean()) fail(where, "a boolean", v);
        return;
      case JsonType::number:
        if (!v.is_number()) fail(where, "a number", v);
        return;
      case JsonType::index:
      case JsonType::uint: {
        // Integral floats (1.0) are numbers with an integer value, as JSON Schema counts them.
        const double max =
            schema.type == JsonType::index ? double(std::numeric_limits<int>::max()) : 0x1p53;
        const bool ok = v.is_number() && v.get<double>() >= 0 && v.get<double>() <= max &&
                        std::floor(v.get<double>()) == v.get<double>();
        if (!ok) fail(where, "a non-negative integer", v);
        return;
      }
      case JsonType::array:
        if (!v.is_array()) fail(where, "an array", v);
        if (schema.exact_items != 0 && v.size() != schema.exact_items) {
          throw file_error(label_, where + ": expected " + std::to_string(schema.exact_items) +
                                       " elements, found " + std::to_string(v.size()));
        }
        if (schema.items) {
          for (size_t i = 0; i < v.size(); ++i) {
            check(v[i], *schema.items, where + "[" + std::to_string(i) + "]");
          }
        }
        return;
      case JsonType::object:
        check_object(v, schema, where);
        return;
    }
  }

 private:
  const std::string& label_;

  [[noreturn]] void fail(const std::string& where, const char* expected, const json& v) const {
    throw file_error(label_, where + ": expected " + expected + ", found " + json_type_name(v) +
                                 (v.is_primitive() ? " " + v.dump() : std::string()));
  }

  static std::string join(const std::string& where, std::string_view name) {
    return where.empty() ? std::string(name) : where + "." + std::string(name);
  }

  void check_object(const json& v, const Schema& schema, const std::string& where) const {
    if (!v.is_object()) fail(where, "an object", v);
    // Types first: a value of the wrong type explains more than a property missing next to it.
    for (const Field& field : schema.fields) {
      const auto it = v.find(field.name);
      if (it != v.end()) check(*it, *field.schema, join(where, field.name));
    }
    for (const Field& field : schema.fields) {
      if (field.required && !v.contains(field.name)) {
        throw file_error(label_, join(where, field.name) + ": required property missing");
      }
    }
    for (const auto& [key, value] : v.items()) {
      const std::string child = join(where, key);
      if (schema.values) check(value, *schema.values, child);
      // Every glTF object may carry these; an extension's value must be an object.
      if (key == "name" && !value.is_string()) fail(child, "a string", value);
      if (key == "extensions") {
        if (!value.is_object()) fail(child, "an object", value);
        for (const auto& [ext, ext_value] : value.items()) {
          if (!ext_value.is_object()) fail(child + "." + ext, "an object", ext_value);
        }
      }
    }
  }
};

// The schema proper (glTF 2.0, schema/*.schema.json), leaves first.
constexpr Schema kString{JsonType::string};
constexpr Schema kIndex{JsonType::index};
constexpr Schema kUint{JsonType::uint};
constexpr Schema kNumber{JsonType::number};
constexpr Schema kBool{JsonType::boolean};
constexpr Schema kIndexArray{JsonType::array, &kIndex};
constexpr Schema kNumberArray{JsonType::array, &kNumber};
constexpr Schema kStringArray{JsonType::array, &kString};
constexpr Schema kMatrix{JsonType::array, &kNumber, {}, nullptr, 16};
constexpr Schema kVec4{JsonType::array, &kNumber, {}, nullptr, 4};
constexpr Schema kVec3{JsonType::array, &kNumber, {}, nullptr, 3};
constexpr Schema kIndexDictionary{JsonType::object, nullptr, {}, &kIndex};

constexpr Field kAssetFields[] = {{"version", &kString, true},
                                  {"minVersion", &kString},
                                  {"generator", &kString},
                                  {"copyright", &kString}};
constexpr Schema kAsset{JsonType::object, nullptr, kAssetFields};

constexpr Field kSceneFields[] = {{"nodes", &kIndexArray}};
constexpr Schema kScene{JsonType::object, nullptr, kSceneFields};

constexpr Field kNodeLightFields[] = {{"light", &kIndex, true}};
constexpr Schema kNodeLight{JsonType::object, nullptr, kNodeLightFields};
constexpr Field kNodeExtensionFields[] = {{"KHR_lights_punctual", &kNodeLight}};
constexpr Schema kNodeExtensions{JsonType::object, nullptr, kNodeExtensionFields};
constexpr Field kNodeFields[] = {{"camera", &kIndex},        {"children", &kIndexArray},
                                 {"skin", &kIndex},          {"matrix", &kMatrix},
                                 {"mesh", &kIndex},          {"rotation", &kVec4},
                                 {"scale", &kVec3},          {"translation", &kVec3},
                                 {"weights", &kNumberArray}, {"extensions", &kNodeExtensions}};
constexpr Schema kNode{JsonType::object, nullptr, kNodeFields};

constexpr Schema kTargets{JsonType::array, &kIndexDictionary};
constexpr Field kPrimitiveFields[] = {{"attributes", &kIndexDictionary, true},
                                      {"indices", &kIndex},
                                      {"material", &kIndex},
                                      {"mode", &kUint},
                                      {"targets", &kTargets}};
constexpr Schema kPrimitive{JsonType::object, nullptr, kPrimitiveFields};
constexpr Schema kPrimitives{JsonType::array, &kPrimitive};
constexpr Field kMeshFields[] = {{"primitives", &kPrimitives, true}, {"weights", &kNumberArray}};
constexpr Schema kMesh{JsonType::object, nullptr, kMeshFields};

constexpr Field kSparseIndicesFields[] = {
    {"bufferView", &kIndex, true}, {"byteOffset", &kUint}, {"componentType", &kUint, true}};
constexpr Schema kSparseIndices{JsonType::object, nullptr, kSparseIndicesFields};
constexpr Field kSparseValuesFields[] = {{"bufferView", &kIndex, true}, {"byteOffset", &kUint}};
constexpr Schema kSparseValues{JsonType::object, nullptr, kSparseValuesFields};
constexpr Field kSparseFields[] = {
    {"count", &kUint, true}, {"indices", &kSparseIndices, true}, {"values", &kSparseValues, true}};
constexpr Schema kSparse{JsonType::object, nullptr, kSparseFields};
constexpr Field kAccessorFields[] = {
    {"bufferView", &kIndex}, {"byteOffset", &kUint},  {"componentType", &kUint, true},
    {"normalized", &kBool},  {"count", &kUint, true}, {"type", &kString, true},
    {"max", &kNumberArray},  {"min", &kNumberArray},  {"sparse", &kSparse}};
constexpr Schema kAccessor{JsonType::object, nullptr, kAccessorFields};

constexpr Field kBufferViewFields[] = {{"buffer", &kIndex, true},
                                       {"byteOffset", &kUint},
                                       {"byteLength", &kUint, true},
                                       {"byteStride", &kUint},
                                       {"target", &kUint}};
constexpr Schema kBufferView{JsonType::object, nullptr, kBufferViewFields};

constexpr Field kBufferFields[] = {{"uri", &kString}, {"byteLength", &kUint, true}};
constexpr Schema kBuffer{JsonType::object, nullptr, kBufferFields};

constexpr Field kPerspectiveFields[] = {{"aspectRatio", &kNumber},
                                        {"yfov", &kNumber, true},
                                        {"zfar", &kNumber},
                                        {"znear", &kNumber, true}};
constexpr Schema kPerspective{JsonType::object, nullptr, kPerspectiveFields};
constexpr Field kOrthographicFields[] = {{"xmag", &kNumber, true},
                                         {"ymag", &kNumber, true},
                                         {"zfar", &kNumber, true},
                                         {"znear", &kNumber, true}};
constexpr Schema kOrthographic{JsonType::object, nullptr, kOrthographicFields};
constexpr Field kCameraFields[] = {
    {"type", &kString, true}, {"perspective", &kPerspective}, {"orthographic", &kOrthographic}};
constexpr Schema kCamera{JsonType::object, nullptr, kCameraFields};

constexpr Field kImageFields[] = {
    {"uri", &kString}, {"mimeType", &kString}, {"bufferView", &kIndex}};
constexpr Schema kImage{JsonType::object, nullptr, kImageFields};

constexpr Field kTextureInfoFields[] = {
    {"index", &kIndex, true}, {"texCoord", &kUint}, {"scale", &kNumber}, {"strength", &kNumber}};
constexpr Schema kTextureInfo{JsonType::object, nullptr, kTextureInfoFields};
constexpr Field kPbrFields[] = {{"baseColorFactor", &kVec4},
                                {"baseColorTexture", &kTextureInfo},
                                {"metallicFactor", &kNumber},
                                {"roughnessFactor", &kNumber},
                                {"metallicRoughnessTexture", &kTextureInfo}};
constexpr Schema kPbr{JsonType::object, nullptr, kPbrFields};
constexpr Field kMaterialFields[] = {
    {"pbrMetallicRoughness", &kPbr},     {"normalTexture", &kTextureInfo},
    {"occlusionTexture", &kTextureInfo}, {"emissiveTexture", &kTextureInfo},
    {"emissiveFactor", &kVec3},          {"alphaMode", &kString},
    {"alphaCutoff", &kNumber},           {"doubleSided", &kBool}};
constexpr Schema kMaterial{JsonType::object, nullptr, kMaterialFields};

constexpr Field kSamplerFields[] = {
    {"magFilter", &kUint}, {"minFilter", &kUint}, {"wrapS", &kUint}, {"wrapT", &kUint}};
constexpr Schema kSampler{JsonType::object, nullptr, kSamplerFields};
constexpr Field kTextureFields[] = {{"sampler", &kIndex}, {"source", &kIndex}};
constexpr Schema kTexture{JsonType::object, nullptr, kTextureFields};
constexpr Field kSkinFields[] = {
    {"inverseBindMatrices", &kIndex}, {"skeleton", &kIndex}, {"joints", &kIndexArray, true}};
constexpr Schema kSkin{JsonType::object, nullptr, kSkinFields};

constexpr Field kChannelTargetFields[] = {{"node", &kIndex}, {"path", &kString, true}};
constexpr Schema kChannelTarget{JsonType::object, nullptr, kChannelTargetFields};
constexpr Field kChannelFields[] = {{"sampler", &kIndex, true}, {"target", &kChannelTarget, true}};
constexpr Schema kChannel{JsonType::object, nullptr, kChannelFields};
constexpr Field kAnimationSamplerFields[] = {
    {"input", &kIndex, true}, {"interpolation", &kString}, {"output", &kIndex, true}};
constexpr Schema kAnimationSampler{JsonType::object, nullptr, kAnimationSamplerFields};
constexpr Schema kChannels{JsonType::array, &kChannel};
constexpr Schema kAnimationSamplers{JsonType::array, &kAnimationSampler};
constexpr Field kAnimationFields[] = {{"channels", &kChannels, true},
                                      {"samplers", &kAnimationSamplers, true}};
constexpr Schema kAnimation{JsonType::object, nullptr, kAnimationFields};

constexpr Field kSpotFields[] = {{"innerConeAngle", &kNumber}, {"outerConeAngle", &kNumber}};
constexpr Schema kSpot{JsonType::object, nullptr, kSpotFields};
constexpr Field kLightFields[] = {{"type", &kString, true},
                                  {"color", &kVec3},
                                  {"intensity", &kNumber},
                                  {"range", &kNumber},
                                  {"spot", &kSpot}};
constexpr Schema kLight{JsonType::object, nullptr, kLightFields};
constexpr Schema kLights{JsonType::array, &kLight};
constexpr Field kLightsPunctualFields[] = {{"lights", &kLights, true}};
constexpr Schema kLightsPunctual{JsonType::object, nullptr, kLightsPunctualFields};
constexpr Field kRootExtensionFields[] = {{"KHR_lights_punctual", &kLightsPunctual}};
constexpr Schema kRootExtensions{JsonType::object, nullptr, kRootExtensionFields};

constexpr Schema kScenes{JsonType::array, &kScene};
constexpr Schema kNodes{JsonType::array, &kNode};
constexpr Schema kMeshes{JsonType::array, &kMesh};
constexpr Schema kAccessors{JsonType::array, &kAccessor};
constexpr Schema kBufferViews{JsonType::array, &kBufferView};
constexpr Schema kBuffers{JsonType::array, &kBuffer};
constexpr Schema kCameras{JsonType::array, &kCamera};
constexpr Schema kImages{JsonType::array, &kImage};
constexpr Schema kMaterials{JsonType::array, &kMaterial};
constexpr Schema kSamplers{JsonType::array, &kSampler};
constexpr Schema kTextures{JsonType::array, &kTexture};
constexpr Schema kSkins{JsonType::array, &kSkin};
constexpr Schema kAnimations{JsonType::array, &kAnimation};
constexpr Field kRootFields[] = {{"asset", &kAsset, true},
                                 {"scene", &kIndex},
                                 {"scenes", &kScenes},
                                 {"nodes", &kNodes},
                                 {"meshes", &kMeshes},
                                 {"accessors", &kAccessors},
                                 {"bufferViews", &kBufferViews},
                                 {"buffers", &kBuffers},
                                 {"cameras", &kCameras},
                                 {"images", &kImages},
                                 {"materials", &kMaterials},
                                 {"samplers", &kSamplers},
                                 {"textures", &kTextures},
                                 {"skins", &kSkins},
                                 {"animations", &kAnimations},
                                 {"extensionsUsed", &kStringArray},
                                 {"extensionsRequired", &kStringArray},
                                 {"extensions", &kRootExtensions}};
constexpr Schema kRoot{JsonType::object, nullptr, kRootFields};

// Extensions that change nothing the loader reads (materials, textures, lights it reads itself).
bool extension_supported(const std::string& name) {
  static constexpr std::string_view kSupported[] = {"KHR_lights_punctual", "KHR_texture_transform",
                                                    "KHR_texture_basisu", "EXT_texture_webp"};
  return name.starts_with("KHR_materials_") ||
         std::find(std::begin(kSupported), std::end(kSupported), name) != std::end(kSupported);
}

void check_version_and_extensions(const json& doc, const std::string& label) {
  const std::string version = doc["asset"]["version"].get<std::string>();
  if (!(version == "2" || version.starts_with("2."))) {
    throw file_error(label, "asset.version \"" + version + "\" is not supported (glTF 2.0 only)");
  }
  if (const auto it = doc.find("extensionsRequired"); it != doc.end()) {
    for (const json& ext : *it) {
      const std::string name = ext.get<std::string>();
      if (!extension_supported(name)) {
        throw file_error(label, "extensionsRequired names " + name + ", which is not supported");
      }
    }
  }
}

// tinygltf drops translation, rotation and scale when a matrix is present; glTF forbids both.
void check_node_transform_kinds(const json& doc, const std::string& label) {
  const auto nodes = doc.find("nodes");
  if (nodes == doc.end()) return;
  for (size_t i = 0; i < nodes->size(); ++i) {
    const json& node = (*nodes)[i];
    if (node.contains("matrix") &&
        (node.contains("translation") || node.contains("rotation") || node.contains("scale"))) {
      throw file_error(
          label, "node " + std::to_string(i) + ": has both matrix and translation/rotation/scale");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// URIs (RFC 3986). tinygltf percent-decodes a URI and joins it to the folder itself, so an
// absolute URI ("/etc/x") or a scheme ("http://h/x") would become a path inside the folder, and
// "../x" one outside it: check them here, before it opens anything.

std::string percent_decode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(uint8_t(uri[i + 1])) &&
        std::isxdigit(uint8_t(uri[i + 2]))) {
      out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::optional<std::string> uri_scheme(const std::string& uri) {
  if (uri.empty() || !std::isalpha(uint8_t(uri[0]))) return std::nullopt;
  for (size_t i = 1; i < uri.size(); ++i) {
    const char c = uri[i];
    if (c == ':') return uri.substr(0, i);
    if (!std::isalnum(uint8_t(c)) && c != '+' && c != '-' && c != '.') return std::nullopt;
  }
  return std::nullopt;
}

// True when the lexically normalised `path` is `folder` or inside it.
bool inside_folder(const fs::path& path, const fs::path& folder) {
  const fs::path relative = path.lexically_normal().lexically_relative(folder);
  return !relative.empty() && *relative.begin() != "..";
}

// Buffers must exist; a missing image only costs a warning (images are never read).
void check_uris(const json& doc, const char* array_name, const char* what, bool must_exist,
                const fs::path& folder, const std::string& label) {
  const auto array = doc.find(array_name);
  if (array == doc.end()) return;
  for (size_t i = 0; i < array->size(); ++i) {
    const auto uri_it = (*array)[i].find("uri");
    if (uri_it == (*array)[i].end()) continue;
    const std::string uri = uri_it->get<std::string>();
    const std::string where = std::string(what) + " " + std::to_string(i) + ": URI \"" +
                              (uri.size() > 60 ? uri.substr(0, 60) + "..." : uri) + "\"";
    const std::optional<std::string> scheme = uri_scheme(uri);
    if (scheme) {
      std::string lower = *scheme;
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](char c) { return char(std::tolower(uint8_t(c))); });
      if (lower == "data") continue;
      throw file_error(label, where + ": URI scheme \"" + *scheme +
                                  ":\" is not supported (only relative paths and data:)");
    }
    const std::string decoded = percent_decode(uri);
    if (decoded.empty() || decoded[0] == '/' || decoded[0] == '\\') {
      throw file_error(label, where +
                                  ": absolute URIs are refused (use a path relative to the "
                                  "scene file)");
    }
    if (!inside_folder(folder / decoded, folder)) {
      throw file_error(label, where + ": URI leaves the scene file's folder");
    }
    std::error_code ec;
    if (must_exist && !fs::is_regular_file(folder / decoded, ec)) {
      throw file_error(label, where + ": file not found (" + decoded + ")");
    }
  }
}

// tinygltf's file access, confined to the scene's folder. tinygltf also tries "./<uri>" (the
// working directory) and by default expands "~" and "$VAR": neither is wanted.
struct FolderJail {
  fs::path folder;  // absolute, normalised
};

bool jailed_path_ok(const std::string& path, const FolderJail& jail) {
  const fs::path p(path);
  return p.is_absolute() && inside_folder(p, jail.folder);
}

bool jailed_file_exists(const std::string& path, void* user) {
  std::error_code ec;
  return jailed_path_ok(path, *static_cast<const FolderJail*>(user)) &&
         fs::is_regular_file(path, ec);
}

std::string jailed_expand(const std::string& path, void*) {
  return path;
}

bool jailed_read(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                 void* user) {
  if (!jailed_path_ok(path, *static_cast<const FolderJail*>(user))) {
    if (err) *err += "refused to read outside the scene's folder: " + path;
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (err) *err += "cannot open " + path;
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    if (err) *err += "cannot read " + path;
    return false;
  }
  return true;
}

bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the loader never writes files";
  return false;
}

// Geometry only: images are never decoded, so a missing or corrupt texture cannot fail the load.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

void append_lines(const std::string& text, std::vector<std::string>& out) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) out.push_back(line);
  }
}

std::string join_lines(const std::string& text) {
  std::vector<std::string> lines;
  append_lines(text, lines);
  std::string out;
  for (const std::string& line : lines) {
    if (!out.empty()) out += "; ";
    out += line;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// From the tinygltf model to the Scene.

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "unknown type";
  }
}

const char* component_name(int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "unknown component type";
  }
}

const char* mode_name(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
      return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
      return "TRIANGLE_FAN";
    default:
      return "unknown";
  }
}

std::string vec_string(const glm::dvec3& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

// An accessor's elements after their byte range has been checked.
struct AccessorData {
  const unsigned char* first = nullptr;
  size_t count = 0;
  size_t stride = 0;
  int component_type = 0;
};

// One mesh in its own space: all primitives' triangles over the union of their POSITION accessors.
struct MeshGeometry {
  std::vector<glm::dvec3> positions;
  std::vector<glm::uvec3> triangles;
  size_t zero_area = 0;  // triangles dropped for a repeated vertex index
};

class SceneBuilder {
 public:
  SceneBuilder(const std::string& label, const tinygltf::Model& model, Scene& scene)
      : label_(label), model_(model), scene_(scene), meshes_(model.meshes.size()) {}

  void build() {
    check_buffer_views();
    traverse(root_nodes());
    if (scene_.triangles.empty()) throw error("no triangles in the default scene");
    if (zero_area_ > 0) {
      scene_.warnings.push_back("dropped " + std::to_string(zero_area_) +
                                " zero-area triangles (repeated vertex indices)");
    }
    scene_.compute_bounds();
    if (camera_node_) scene_.camera = make_camera(*camera_node_);
    if (light_node_) scene_.light = make_light(*light_node_);
  }

 private:
  // A camera or light index with the world transform of the node that carries it.
  struct Attachment {
    int index;
    glm::dmat4 world;
  };

  const std::string& label_;
  const tinygltf::Model& model_;
  Scene& scene_;
  std::vector<std::optional<MeshGeometry>> meshes_;  // decoded on first use
  size_t zero_area_ = 0;
  std::optional<Attachment> camera_node_;
  std::optional<Attachment> light_node_;

  InputError error(const std::string& what) const { return file_error(label_, what); }

  void check_buffer_views() const {
    for (size_t i = 0; i < model_.bufferViews.size(); ++i) {
      const tinygltf::BufferView& view = model_.bufferViews[i];
      const std::string where = "bufferView " + std::to_string(i);
      if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size()) {
        throw error(where + ": buffer " + std::to_string(view.buffer) + " out of range (" +
                    std::to_string(model_.buffers.size()) + " buffers)");
      }
      const size_t size = model_.buffers[size_t(view.buffer)].data.size();
      if (view.byteOffset > size || view.byteLength > size - view.byteOffset) {
        throw error(where + ": bytes " + std::to_string(view.byteOffset) + " to " +
                    std::to_string(view.byteOffset + view.byteLength) +
                    " run past the end of buffer " + std::to_string(view.buffer) + " (" +
                    std::to_string(size) + " bytes)");
      }
      if (view.byteStride != 0 &&
          (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % 4 != 0)) {
        throw error(where + ": byteStride " + std::to_string(view.byteStride) +
                    " is not a multiple of 4 in 4..252");
      }
    }
  }

  std::vector<int> root_nodes() {
    if (model_.defaultScene >= 0 && size_t(model_.defaultScene) >= model_.scenes.size()) {
      throw error("default scene " + std::to_string(model_.defaultScene) + " out of range (" +
                  (model_.scenes.empty() ? std::string("the file has no scenes")
                                         : std::to_string(model_.scenes.size()) + " scenes") +
                  ")");
    }
    if (!model_.scenes.empty()) {
      const size_t chosen = model_.defaultScene >= 0 ? size_t(model_.defaultScene) : 0;
      if (model_.defaultScene < 0 && model_.scenes.size() > 1) {
        scene_.warnings.push_back("no default scene: loaded scene 0 of " +
                                  std::to_string(model_.scenes.size()));
      }
      return model_.scenes[chosen].nodes;
    }
    // No scenes: glTF leaves the file's meaning to the application; every root node is the one
    // reading that loses no geometry.
    std::vector<char> is_child(model_.nodes.size(), 0);
    for (const tinygltf::Node& node : model_.nodes) {
      for (int child : node.children) {
        if (child >= 0 && size_t(child) < model_.nodes.size()) is_child[size_t(child)] = 1;
      }
    }
    std::vector<int> roots;
    for (size_t i = 0; i < model_.nodes.size(); ++i) {
      if (!is_child[i]) roots.push_back(int(i));
    }
    scene_.warnings.push_back("no scenes: loaded all " + std::to_string(roots.size()) +
                              " root nodes");
    return roots;
  }

  glm::dmat4 local_transform(const tinygltf::Node& node, int index) const {
    const std::string where = "node " + std::to_string(index);
    auto all_finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) throw error(where + ": matrix needs 16 numbers");
      if (!all_finite(node.matrix)) throw error(where + ": matrix is not finite");
      // Column-major: the last row is elements 3, 7, 11, 15.
      const double tolerance = 1e-6;
      if (std::abs(node.matrix[3]) > tolerance || std::abs(node.matrix[7]) > tolerance ||
          std::abs(node.matrix[11]) > tolerance || std::abs(node.matrix[15] - 1) > tolerance) {
        throw error(where + ": matrix is not affine (last row is not 0, 0, 0, 1)");
      }
      glm::dmat4 m = glm::make_mat4(node.matrix.data());
      m[0][3] = m[1][3] = m[2][3] = 0;
      m[3][3] = 1;
      return m;
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) throw error(where + ": translation needs 3 numbers");
      if (!all_finite(node.translation)) throw error(where + ": translation is not finite");
      t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1);
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) throw error(where + ": rotation needs 4 numbers");
      if (!all_finite(node.rotation)) throw error(where + ": rotation is not finite");
      // glTF stores x, y, z, w; set the members by name so no constructor order can mix them.
      glm::dquat q;
      q.x = node.rotation[0];
      q.y = node.rotation[1];
      q.z = node.rotation[2];
      q.w = node.rotation[3];
      const double norm = glm::length(q);
      if (!(norm > 1e-12)) throw error(where + ": rotation is a zero quaternion");
      r = glm::mat4_cast(q / norm);
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) throw error(where + ": scale needs 3 numbers");
      if (!all_finite(node.scale)) throw error(where + ": scale is not finite");
      s[0][0] = node.scale[0];
      s[1][1] = node.scale[1];
      s[2][2] = node.scale[2];
    }
    return t * r * s;
  }

  void traverse(const std::vector<int>& roots) {
    const size_t node_count = model_.nodes.size();
    std::vector<char> reached(node_count, 0);
    struct Pending {
      int node;
      glm::dmat4 parent;
      std::string referrer;  // for messages: "scene" or "node 3"
    };
    std::vector<Pending> stack;
    // Depth-first in file order (the "first" camera or light is the first one met this way).
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) {
      stack.push_back({*it, glm::dmat4(1.0), "the scene"});
    }
    while (!stack.empty()) {
      const Pending pending = std::move(stack.back());
      stack.pop_back();
      if (pending.node < 0 || size_t(pending.node) >= node_count) {
        throw error(pending.referrer + " refers to node " + std::to_string(pending.node) +
                    ", out of range (" + std::to_string(node_count) + " nodes)");
      }
      const size_t index = size_t(pending.node);
      if (reached[index]) {
        throw error("node " + std::to_string(index) + " is reached twice from " + pending.referrer +
                    ": the node hierarchy has a cycle or a shared node");
      }
      reached[index] = 1;
      const tinygltf::Node& node = model_.nodes[index];
      const glm::dmat4 world = pending.parent * local_transform(node, pending.node);

      if (node.mesh >= 0) add_mesh_instance(node.mesh, world, pending.node);
      if (node.camera >= 0) note_camera(node.camera, pending.node, world);
      note_light(node, pending.node, world);
      const std::string referrer = "node " + std::to_string(index);
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
        stack.push_back({*it, world, referrer});
      }
    }
  }

  void note_camera(int camera, int node, const glm::dmat4& world) {
    if (size_t(camera) >= model_.cameras.size()) {
      throw error("node " + std::to_string(node) + ": camera " + std::to_string(camera) +
                  " out of range (" + std::to_string(model_.cameras.size()) + " cameras)");
    }
    const tinygltf::Camera& c = model_.cameras[size_t(camera)];
    if (c.type == "orthographic") {
      scene_.warnings.push_back("node " + std::to_string(node) + ": orthographic camera " +
                                std::to_string(camera) + " ignored");
      return;
    }
    if (c.type != "perspective") {
      throw error("camera " + std::to_string(camera) + ": unknown type \"" + c.type + "\"");
    }
    if (!camera_node_) camera_node_ = Attachment{camera, world};
  }

  void note_light(const tinygltf::Node& node, int node_index, const glm::dmat4& world) {
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext == node.extensions.end() || light_node_) return;
    const tinygltf::Value& light = ext->second.Get("light");
    const int index = light.IsNumber() ? light.GetNumberAsInt() : -1;
    if (index < 0 || size_t(index) >= model_.lights.size()) {
      throw error("node " + std::to_string(node_index) + ": light " + std::to_string(index) +
                  " out of range (" + std::to_string(model_.lights.size()) + " lights)");
    }
    light_node_ = Attachment{index, world};
  }

  View make_camera(const Attachment& at) const {
    const std::string where = "camera " + std::to_string(at.index);
    const tinygltf::PerspectiveCamera& p = model_.cameras[size_t(at.index)].perspective;
    if (!std::isfinite(p.yfov) || p.yfov <= 0 || p.yfov >= std::numbers::pi) {
      throw error(where + ": yfov " + std::to_string(p.yfov) + " is not in (0, pi)");
    }
    if (!std::isfinite(p.znear) || p.znear <= 0) {
      throw error(where + ": znear " + std::to_string(p.znear) + " is not positive");
    }
    if (p.zfar != 0 && (!std::isfinite(p.zfar) || p.zfar <= p.znear)) {
      throw error(where + ": zfar " + std::to_string(p.zfar) + " is not beyond znear");
    }
    View view;
    view.eye = Vec3(at.world[3]);
    const Vec3 forward = Vec3(at.world * glm::dvec4(0, 0, -1, 0));
    const Vec3 up = Vec3(at.world * glm::dvec4(0, 1, 0, 0));
    // A sheared or zero-scaled node would give a frame that is not orthonormal: Gram-Schmidt.
    const Vec3 up_orthogonal = up - glm::dot(up, forward) / glm::dot(forward, forward) * forward;
    if (!(glm::length(forward) > 1e-12) || !(glm::length(up_orthogonal) > 1e-12)) {
      throw error(where + ": its node's transform collapses the view direction");
    }
    view.forward = glm::normalize(forward);
    view.up = glm::normalize(up_orthogonal);
    view.fov_y = p.yfov;
    view.near = p.znear;
    if (p.zfar != 0) {
      view.far = p.zfar;
    } else {
      // Infinite projection: the farthest bounds corner, with a margin so it is not clipped.
      double farthest = 0;
      for (const Vec3& corner : scene_.bounds.corners()) {
        farthest = std::max(farthest, glm::length(corner - view.eye));
      }
      view.far = std::max(1.01 * farthest, 2 * view.near);
      scene_.warnings.push_back(where + ": no zfar, far plane fitted to the scene bounds (" +
                                std::to_string(view.far) + ")");
    }
    return view;
  }

  Light make_light(const Attachment& at) const {
    const std::string where = "light " + std::to_string(at.index);
    const tinygltf::Light& l = model_.lights[size_t(at.index)];
    Light light;
    if (l.type == "directional") {
      const Vec3 direction = Vec3(at.world * glm::dvec4(0, 0, -1, 0));
      if (!(glm::length(direction) > 1e-12)) {
        throw error(where + ": its node's transform collapses the light direction");
      }
      light.kind = LightKind::directional;
      light.direction = glm::normalize(direction);
    } else if (l.type == "point" || l.type == "spot") {
      if (l.type == "spot") {
        scene_.warnings.push_back(where + ": spot light treated as a point light");
      }
      light.kind = LightKind::point;
      light.position = Vec3(at.world[3]);
    } else {
      throw error(where + ": unknown type \"" + l.type + "\"");
    }
    return light;
  }

  // Checks that accessor `index` exists, has the given type and one of the component types, and
  // that all its elements lie inside its bufferView.
  AccessorData accessor_data(int index, const std::string& role, int type,
                             std::initializer_list<int> components) const {
    const std::string where = "accessor " + std::to_string(index) + " (" + role + ")";
    if (index < 0 || size_t(index) >= model_.accessors.size()) {
      throw error(role + ": accessor " + std::to_string(index) + " out of range (" +
                  std::to_string(model_.accessors.size()) + " accessors)");
    }
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    if (a.sparse.isSparse) throw error(where + ": sparse accessors are not supported");
    if (a.type != type ||
        std::find(components.begin(), components.end(), a.componentType) == components.end()) {
      std::string allowed;
      for (int c : components) {
        if (!allowed.empty()) allowed += '/';
        allowed += component_name(c);
      }
      throw error(where + ": wrong type " + type_name(a.type) + " " +
                  component_name(a.componentType) + ", expected " + type_name(type) + " " +
                  allowed);
    }
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size()) {
      throw error(where +
                  (a.bufferView < 0
                       ? std::string(": has no bufferView (all-zero data not supported)")
                       : ": bufferView " + std::to_string(a.bufferView) + " out of range (" +
                             std::to_string(model_.bufferViews.size()) + " bufferViews)"));
    }
    if (a.count == 0) throw error(where + ": count is 0");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(a.bufferView)];
    const size_t element = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) *
                           size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    const size_t stride = view.byteStride != 0 ? view.byteStride : element;
    if (stride < element) {
      throw error(where + ": byteStride " + std::to_string(stride) + " of bufferView " +
                  std::to_string(a.bufferView) + " is smaller than the element size " +
                  std::to_string(element));
    }
    // offset + (count - 1) * stride + element <= length, without overflow.
    const size_t length = view.byteLength;
    if (a.byteOffset > length || element > length - a.byteOffset ||
        a.count - 1 > (length - a.byteOffset - element) / stride) {
      throw error(where + ": " + std::to_string(a.count) + " elements of " +
                  std::to_string(element) + " bytes, stride " + std::to_string(stride) +
                  ", from byteOffset " + std::to_string(a.byteOffset) +
                  " run past the end of bufferView " + std::to_string(a.bufferView) + " (" +
                  std::to_string(length) + " bytes)");
    }
    const unsigned char* first =
        model_.buffers[size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
    return {first, a.count, stride, a.componentType};
  }

  std::vector<uint32_t> read_indices(int accessor, const std::string& role,
                                     size_t vertex_count) const {
    const AccessorData data = accessor_data(
        accessor, role, TINYGLTF_TYPE_SCALAR,
        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
         TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
    std::vector<uint32_t> indices(data.count);
    for (size_t i = 0; i < data.count; ++i) {
      const unsigned char* p = data.first + i * data.stride;
      uint32_t v = 0;
      if (data.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        v = *p;
      } else if (data.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t s;
        std::memcpy(&s, p, 2);
        v = s;
      } else {
        std::memcpy(&v, p, 4);
      }
      if (v >= vertex_count) {
        throw error("accessor " + std::to_string(accessor) + " (" + role + "): index " +
                    std::to_string(v) + " out of range (vertex count " +
                    std::to_string(vertex_count) + ")");
      }
      indices[i] = v;
    }
    return indices;
  }

  void read_positions(int accessor, const std::string& role, std::vector<glm::dvec3>& out) const {
    const AccessorData data =
        accessor_data(accessor, role, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
    out.reserve(out.size() + data.count);
    for (size_t i = 0; i < data.count; ++i) {
      float xyz[3];
      std::memcpy(xyz, data.first + i * data.stride, sizeof xyz);
      const glm::dvec3 p(xyz[0], xyz[1], xyz[2]);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw error("accessor " + std::to_string(accessor) + " (" + role + "): vertex " +
                    std::to_string(i) + " is not finite " + vec_string(p));
      }
      out.push_back(p);
    }
  }

  const MeshGeometry& mesh_geometry(int mesh_index, int node) {
    if (size_t(mesh_index) >= model_.meshes.size()) {
      throw error("node " + std::to_string(node) + ": mesh " + std::to_string(mesh_index) +
                  " out of range (" + std::to_string(model_.meshes.size()) + " meshes)");
    }
    std::optional<MeshGeometry>& cached = meshes_[size_t(mesh_index)];
    if (cached) return *cached;
    MeshGeometry geometry;
    const tinygltf::Mesh& mesh = model_.meshes[size_t(mesh_index)];
    const std::string mesh_name = "mesh " + std::to_string(mesh_index);
    if (mesh.primitives.empty()) throw error(mesh_name + ": has no primitives");
    std::map<int, uint32_t> position_base;  // POSITION accessor -> first vertex in geometry
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string prim_name = mesh_name + " primitive " + std::to_string(pi);
      if (prim.mode < TINYGLTF_MODE_POINTS || prim.mode > TINYGLTF_MODE_TRIANGLE_FAN) {
        throw error(prim_name + ": unknown mode " + std::to_string(prim.mode));
      }
      if (prim.mode < TINYGLTF_MODE_TRIANGLES) {
        scene_.warnings.push_back(prim_name + ": mode " + mode_name(prim.mode) + " ignored");
        continue;
      }
      const auto position = prim.attributes.find("POSITION");
      if (position == prim.attributes.end()) {
        scene_.warnings.push_back(prim_name + ": no POSITION attribute, ignored");
        continue;
      }
      if (!prim.targets.empty()) {
        scene_.warnings.push_back(prim_name + ": morph targets not applied");
      }
      auto [base_it, is_new] = position_base.try_emplace(position->second, 0);
      if (is_new) {
        base_it->second = uint32_t(geometry.positions.size());
        read_positions(position->second, "positions of " + prim_name, geometry.positions);
      }
      const uint32_t base = base_it->second;
      const size_t vertex_count =
          model_.accessors[size_t(position->second)].count;  // checked by read_positions

      std::vector<uint32_t> indices;
      if (prim.indices >= 0) {
        indices = read_indices(prim.indices, "indices of " + prim_name, vertex_count);
      } else {
        indices.resize(vertex_count);
        for (size_t i = 0; i < vertex_count; ++i) indices[i] = uint32_t(i);
      }
      add_triangles(prim.mode, indices, base, prim_name, geometry);
    }
    cached = std::move(geometry);
    return *cached;
  }

  void add_triangles(int mode, const std::vector<uint32_t>& indices, uint32_t base,
                     const std::string& prim_name, MeshGeometry& geometry) {
    auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (a == b || b == c || a == c) {
        ++geometry.zero_area;
        return;
      }
      geometry.triangles.emplace_back(base + a, base + b, base + c);
    };
    const size_t n = indices.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (n % 3 != 0) {
        scene_.warnings.push_back(prim_name + ": " + std::to_string(n % 3) +
                                  " vertices left over after the last triangle, ignored");
      }
      for (size_t i = 0; i + 2 < n; i += 3) add(indices[i], indices[i + 1], indices[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // Every other triangle swaps its first two vertices to keep the winding (glTF 2.0, 3.7.2.1).
      for (size_t i = 0; i + 2 < n; ++i) {
        if (i % 2 == 0) {
          add(indices[i], indices[i + 1], indices[i + 2]);
        } else {
          add(indices[i + 1], indices[i], indices[i + 2]);
        }
      }
    } else {  // TRIANGLE_FAN
      for (size_t i = 1; i + 1 < n; ++i) add(indices[0], indices[i], indices[i + 1]);
    }
  }

  void add_mesh_instance(int mesh_index, const glm::dmat4& world, int node) {
    if (model_.nodes[size_t(node)].skin >= 0) {
      scene_.warnings.push_back("node " + std::to_string(node) + ": skin not applied");
    }
    const MeshGeometry& geometry = mesh_geometry(mesh_index, node);
    if (scene_.positions.size() + geometry.positions.size() >
        std::numeric_limits<uint32_t>::max()) {
      throw error("more than 2^32 vertices");
    }
    const uint32_t base = uint32_t(scene_.positions.size());
    for (const glm::dvec3& p : geometry.positions) {
      const glm::vec3 w(world * glm::dvec4(p, 1.0));
      if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) {
        throw error("node " + std::to_string(node) + ": mesh " + std::to_string(mesh_index) +
                    " vertex " + vec_string(p) + " is not finite in world space as float");
      }
      scene_.positions.push_back(w);
    }
    for (const glm::uvec3& t : geometry.triangles) {
      scene_.triangles.push_back(t + glm::uvec3(base));
    }
    zero_area_ += geometry.zero_area;
  }
};

// Triangles and vertices the default scene will give, from the validated JSON alone (the same
// root selection and primitive modes as SceneBuilder). Anything SceneBuilder would refuse (an
// index out of range, a cycle) is skipped here: the load reports it. Doubles, so that a file
// claiming 2^40 instances of a 2^32-index mesh cannot overflow the bound.
GltfSceneSize count_scene(const json& doc) {
  GltfSceneSize size;
  size.counted = true;
  const auto array = [&](const char* name) -> const json& {
    static const json empty = json::array();
    const auto it = doc.find(name);
    return it != doc.end() && it->is_array() ? *it : empty;
  };
  const json& accessors = array("accessors");
  const json& meshes = array("meshes");
  const json& nodes = array("nodes");
  const json& scenes = array("scenes");
  // An index below `limit`. Only JSON integers: tinygltf reads an index written as 2.0 as absent
  // (a "mode": 1.0 primitive is drawn as TRIANGLES, "indices": 1.0 as non-indexed), and so must
  // this count, or it would not bound what is loaded.
  const auto index_of = [](const json& v, size_t limit) -> std::optional<size_t> {
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<uint64_t>() >= limit)
      return std::nullopt;
    return v.get<size_t>();
  };
  const auto count_of = [&](const json& index) -> double {
    const std::optional<size_t> i = index_of(index, accessors.size());
    if (!i) return 0;
    const auto c = accessors[*i].find("count");
    return c != accessors[*i].end() && c->is_number() ? c->get<double>() : 0;
  };
  // Per mesh: (triangles, vertices) of one instance.
  std::vector<std::pair<double, double>> per_mesh(meshes.size(), {0, 0});
  for (size_t m = 0; m < meshes.size(); ++m) {
    const auto prims = meshes[m].find("primitives");
    if (prims == meshes[m].end() || !prims->is_array()) continue;
    std::set<uint64_t> positions_seen;  // primitives sharing a POSITION accessor share vertices
    for (const json& prim : *prims) {
      const auto attrs = prim.find("attributes");
      if (attrs == prim.end() || !attrs->is_object() || !attrs->contains("POSITION")) continue;
      const json& position = (*attrs)["POSITION"];
      const std::optional<size_t> given =
          prim.contains("mode") ? index_of(prim["mode"], 16) : std::optional<size_t>();
      const size_t mode = given ? *given : size_t(TINYGLTF_MODE_TRIANGLES);
      if (mode < TINYGLTF_MODE_TRIANGLES || mode > TINYGLTF_MODE_TRIANGLE_FAN) continue;
      const double vertices = count_of(position);
      const std::optional<size_t> position_index = index_of(position, accessors.size());
      if (position_index && positions_seen.insert(*position_index).second)
        per_mesh[m].second += vertices;
      const bool indexed =
          prim.contains("indices") && index_of(prim["indices"], accessors.size()).has_value();
      const double n = indexed ? count_of(prim["indices"]) : vertices;
      per_mesh[m].first +=
          mode == TINYGLTF_MODE_TRIANGLES ? std::floor(n / 3) : std::max(0.0, n - 2);
    }
  }
  std::vector<size_t> stack;
  const auto push_all = [&](const json& list) {
    if (!list.is_array()) return;
    for (auto it = list.rbegin(); it != list.rend(); ++it)
      if (const std::optional<size_t> n = index_of(*it, nodes.size())) stack.push_back(*n);
  };
  const auto scene = doc.find("scene");
  // A "scene" that is not a JSON integer is absent for tinygltf too: scene 0.
  const std::optional<size_t> chosen = scene != doc.end() && scene->is_number_integer()
                                           ? index_of(*scene, scenes.size())
                                           : std::optional<size_t>(0);
  if (!scenes.empty()) {
    if (chosen && scenes[*chosen].contains("nodes")) push_all(scenes[*chosen]["nodes"]);
  } else {
    std::vector<char> is_child(nodes.size(), 0);
    for (const json& node : nodes)
      if (node.contains("children") && node["children"].is_array())
        for (const json& c : node["children"])
          if (const std::optional<size_t> n = index_of(c, nodes.size())) is_child[*n] = 1;
    for (size_t i = nodes.size(); i-- > 0;)
      if (!is_child[i]) stack.push_back(i);
  }
  std::vector<char> reached(nodes.size(), 0);
  while (!stack.empty()) {
    const size_t n = stack.back();
    stack.pop_back();
    if (reached[n]) continue;
    reached[n] = 1;
    const json& node = nodes[n];
    const auto mesh = node.find("mesh");
    if (mesh != node.end())
      if (const std::optional<size_t> m = index_of(*mesh, meshes.size())) {
        size.triangles += per_mesh[*m].first;
        size.vertices += per_mesh[*m].second;
      }
    if (node.contains("children")) push_all(node["children"]);
  }
  return size;
}

}  // namespace

Scene load_gltf(const std::filesystem::path& file, const GltfSizeCheck& check_size) {
  const std::string label = file.string();
  std::error_code size_error;
  const uintmax_t file_bytes = fs::file_size(file, size_error);
  if (check_size && !size_error) {
    GltfSceneSize size;
    size.file_bytes = file_bytes;
    check_size(size);
  }
  const std::vector<unsigned char> bytes = read_whole_file(file, label);
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](char c) { return char(std::tolower(uint8_t(c))); });
  const bool is_glb =
      extension == ".glb" || (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0);
  const std::string_view json_text =
      is_glb ? glb_json_chunk(bytes, label)
             : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());

  if (bytes.size() > std::numeric_limits<unsigned>::max()) {
    throw file_error(label, "larger than 4 GiB, which tinygltf cannot take");
  }
  json doc;
  try {
    doc = json::parse(json_text.begin(), json_text.end());
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw file_error(label, std::string("not valid JSON: ") + e.what());
  }
  SchemaChecker(label).check(doc, kRoot, "");
  check_version_and_extensions(doc, label);
  check_node_transform_kinds(doc, label);
  FolderJail jail{fs::absolute(file).lexically_normal().parent_path()};
  check_uris(doc, "buffers", "buffer", true, jail.folder, label);
  check_uris(doc, "images", "image", false, jail.folder, label);
  if (check_size) {
    // Before tinygltf copies the buffers and the triangles are decoded and instanced: a small
    // file can instance one mesh a million times.
    GltfSceneSize size = count_scene(doc);
    size.file_bytes = bytes.size();
    check_size(size);
  }

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  loader.SetFsCallbacks({&jailed_file_exists, &jailed_expand, &jailed_read, &refuse_write, &jail});
  tinygltf::Model model;
  std::string err, warn;
  const std::string base_dir = jail.folder.string();
  const bool ok = is_glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                                       unsigned(bytes.size()), base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn,
                                                      reinterpret_cast<const char*>(bytes.data()),
                                                      unsigned(bytes.size()), base_dir);
  // tinygltf sometimes reports an error and still returns true: either way the load failed.
  if (!ok || !err.empty()) {
    throw file_error(label, err.empty() ? "tinygltf could not load the file" : join_lines(err));
  }

  Scene scene;
  scene.name = file.filename().string();
  append_lines(warn, scene.warnings);
  SceneBuilder(label, model, scene).build();
  return scene;
}

}  // namespace logpsm

#pragma once
// glTF 2.0 loader (.gltf and .glb) with full validation. Geometry only: materials, textures,
// animations, skins and morph targets are not applied.
//
// What is loaded
// - Scene selection: the file's default scene ("scene"); if there is none, scene 0; if the file
//   has no scenes at all, every root node (a node that is nobody's child), with a warning. A
//   default scene index that names no scene is an error.
// - Every mesh instance reached from the selected roots, each node's transform (matrix, or
//   T * R * S with the glTF quaternion x, y, z, w) composed down the tree. Positions are
//   transformed to world space in double and stored as float.
// - Primitive modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN, indexed (UNSIGNED_BYTE, _SHORT,
//   _INT) or not, with byteStride honoured. POINTS and LINE* primitives are skipped with a warning;
//   so are primitives without POSITION. Leftover vertices of a TRIANGLES primitive whose count is
//   not a multiple of 3 are skipped with a warning.
// - Triangles with a repeated vertex index have zero area; they are dropped and their number is
//   reported in one warning ("dropped N zero-area triangles ..."). Triangles whose distinct
//   vertices happen to be collinear or coincident are kept: later stages must tolerate them.
// - Camera: the first node (depth-first, in file order) carrying a perspective camera. eye = the
//   node's world origin, forward = its -Z, up = its +Y (made orthogonal to forward), fov_y = yfov,
//   near = znear, far = zfar; a camera without zfar (infinite projection) gets a far plane fitted
//   to the scene: 1.01 times the distance from the eye to the farthest corner of the bounds, at
//   least 2 * near. The image size stays at View's default. Orthographic cameras are skipped with
//   a warning.
// - Light (KHR_lights_punctual): the first node carrying a light. Directional: direction = the
//   node's -Z in world space (the way the light travels). Point: the node's world origin. Spot:
//   treated as a point light, with a warning.
// - tinygltf's warnings and the loader's own go to Scene::warnings. Images are never decoded, so
//   a missing or corrupt texture does not stop the load (tinygltf warns about a missing one).
//
// What is refused: one InputError whose message starts with the path as given, then the problem,
// e.g. "Box.gltf: accessor 0 (indices of mesh 0 primitive 0): index 36 out of range (vertex count
// 24)". Refused are:
// - unreadable files; truncated or malformed GLB containers; text that is not JSON; JSON values of
//   the wrong type for the glTF 2.0 schema (e.g. "scene": "hello", "primitives": {}); missing
//   required properties; asset.version other than 2.x;
// - extensionsRequired naming an extension the loader does not support (only extensions that do
//   not change geometry are accepted: KHR_lights_punctual, KHR_materials_*, KHR_texture_transform,
//   KHR_texture_basisu, EXT_texture_webp); KHR_draco_mesh_compression, for one, is refused;
// - buffer or image URIs with a scheme other than data:, absolute URIs, and URIs that leave the
//   scene file's folder after percent-decoding and normalising ".."; tinygltf's own file access
//   is also confined to that folder (a check on the normalised path, symbolic links are not
//   resolved), and it never falls back to the working directory or expands "~";
// - missing or unreadable buffers, or buffers shorter than their byteLength (tinygltf's errors:
//   any error text tinygltf reports fails the load, even when it returns success);
// - bufferViews outside their buffer or with a byteStride outside 4..252 or not a multiple of 4;
//   accessors used for geometry with an index out of range, no bufferView, a count of 0, a
//   byteStride smaller than their element, or data past the end of their bufferView; sparse
//   accessors ("not supported"); positions that are not VEC3 FLOAT; indices that are not SCALAR
//   UNSIGNED_BYTE/SHORT/INT; indices out of range; non-finite positions (also after the world
//   transform, as float);
// - node or mesh indices out of range; nodes reached twice (a cycle, or a node with two parents);
//   non-finite matrices or TRS values, matrices whose last row is not (0, 0, 0, 1), a matrix
//   together with TRS, a zero quaternion; meshes without primitives; unknown primitive modes;
// - invalid perspective cameras (yfov outside (0, pi), znear <= 0, zfar <= znear) and lights
//   whose index is out of range or whose direction degenerates under the node transform;
// - a result without triangles ("no triangles in the default scene").
#include "logpsm/scene/scene.h"

#include <cstdint>
#include <filesystem>
#include <functional>

namespace logpsm {

// The size of what a glTF file will load, for refusing a scene too large for the memory at hand
// before it is loaded. triangles is an upper bound (zero-area triangles are dropped later).
struct GltfSceneSize {
  uint64_t file_bytes = 0;
  bool counted = false;  // false: only the file's size is known yet
  double triangles = 0;  // every mesh instance reached from the scene's roots
  double vertices = 0;   // world-space vertices: POSITION counts, once per mesh instance
};
// Called twice: with the file's size before it is read, then, once its JSON is parsed and
// validated, with the counts from the accessors, before any buffer is read or triangle decoded.
// It may throw (an InputError) to refuse the scene.
using GltfSizeCheck = std::function<void(const GltfSceneSize&)>;

// Loads the glTF 2.0 file (.gltf with external or data: buffers, or .glb) into a world-space
// triangle soup with bounds, camera and light. Throws InputError as described above.
Scene load_gltf(const std::filesystem::path& file, const GltfSizeCheck& check_size = {});

}  // namespace logpsm

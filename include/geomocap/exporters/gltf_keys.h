// A glTF file's structure and animation keys as stored, in plain structs: what `geomocap check`
// judges (NaN keys, key times, quaternion norms) before any sampling or normalising, which
// ReadGltfClip does. tinygltf stays inside export_gltf: nothing here names its types.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"

namespace geomocap::exporters {

// One animation channel with its sampler's keys.
struct GltfChannelKeys {
  int target_node = -1;      // node index as stored (may name no node)
  std::string target_path;   // "translation", "rotation", "scale" or "weights"
  int sampler = -1;          // index into the animation's samplers as stored (may be out of range)
  // How messages name this channel: "animation 0 'walk' channel 3 ('Hips' rotation)", the node
  // by name, else "node N".
  std::string where;
  std::string interpolation;  // the sampler's "LINEAR", "STEP" or "CUBICSPLINE"; empty without one
  int width = 3;              // floats per value: 4 rotation, 1 weights, 3 translation and scale
  // Ok when both accessors were read; else the first that was not, naming `where` and "input"
  // or "output": DataError (no such accessor, wrong type, past its buffer, ...), Unsupported
  // (sparse). Not read at all (Ok, no keys) when the sampler is out of range.
  Status keys_status;
  std::vector<float> times;   // the input accessor, seconds, as stored
  // The output accessor, `width` floats a value, as stored (normalised integers mapped as the
  // spec maps them; nothing repaired). A cubic spline key is in-tangent, value, out-tangent.
  std::vector<float> values;
};

struct GltfAnimationKeys {
  std::string name;
  int samplers = 0;  // the animation's sampler count
  std::vector<GltfChannelKeys> channels;
};

struct GltfFileKeys {
  std::vector<std::string> node_names;  // one per node ("" when unnamed)
  int skins = 0, meshes = 0;
  std::vector<GltfAnimationKeys> animations;
  std::string warnings;  // the parser's, "" when none
};

// Parses `bytes` (a GLB when they start with its magic, else glTF JSON; images left encoded)
// and reads every channel's keys. `name` stands for the file in messages, `base_dir` is where
// its relative URIs point (confined to it, as every glTF read here). DataError naming `name`
// for a file that is no readable glTF; a channel's own problems are in its keys_status.
StatusOr<GltfFileKeys> ReadGltfKeys(std::string_view bytes, const std::string& name, const std::filesystem::path& base_dir);

}  // namespace geomocap::exporters

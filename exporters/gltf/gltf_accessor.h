// Loading glTF files and reading a glTF accessor's values as stored: shared by our glTF reader,
// the avatar writer and the clip check, which looks at the raw keys (quaternion norms, NaNs)
// rather than at a sampled clip.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/status.h"

namespace tinygltf {
class Model;
}

namespace geomocap::exporters {

struct GltfLoadOptions {
  // Decode the images (tinygltf's PNG/JPEG decoder). Off: images keep their encoded bytes
  // (bufferView or uri) and nothing decodes them; a clip's joints and keys never need them.
  bool decode_images = false;
};

// Parses `bytes` (a GLB when they start with its magic, else glTF JSON) into `model`; `name`
// stands for the file in messages and `base_dir` is where its relative URIs point. External
// buffers and images must be files in `base_dir` or below: an absolute URI, or one that climbs
// out with "..", is refused, so that a file someone hands us cannot make us read (and, for the
// avatar writer, copy into our output) any other file. DataError naming `name` otherwise;
// tinygltf's warnings go to `warnings` when given.
Status LoadGltfModel(std::string_view bytes, const std::string& name, const std::filesystem::path& base_dir, const GltfLoadOptions& options,
                     tinygltf::Model* model, std::string* warnings = nullptr);

// The same for the file at `path` (NotFound when it cannot be read).
Status LoadGltfFile(const std::filesystem::path& path, const GltfLoadOptions& options, tinygltf::Model* model, std::string* warnings = nullptr);

// Accessor `index` of `model` as floats, `width` a element (normalised integers mapped as the
// spec maps them); nothing is normalised or repaired. DataError naming `what` and the accessor:
// no such accessor, the wrong type, no buffer, past its buffer, a component type that is not
// float or a normalised integer; Unsupported for a sparse accessor.
StatusOr<std::vector<float>> ReadAccessorFloats(const tinygltf::Model& model, int index, int width, const std::string& what);

}  // namespace geomocap::exporters

// Reading a glTF accessor's values as stored: shared by our glTF reader and by the clip check,
// which looks at the raw keys (quaternion norms, NaNs) rather than at a sampled clip.
#pragma once

#include <string>
#include <vector>

#include "geomocap/core/status.h"

namespace tinygltf {
class Model;
}

namespace geomocap::exporters {

// Accessor `index` of `model` as floats, `width` a element (normalised integers mapped as the
// spec maps them); nothing is normalised or repaired. DataError naming `what` and the accessor:
// no such accessor, the wrong type, no buffer, past its buffer, a component type that is not
// float or a normalised integer; Unsupported for a sparse accessor.
StatusOr<std::vector<float>> ReadAccessorFloats(const tinygltf::Model& model, int index, int width, const std::string& what);

}  // namespace geomocap::exporters

#include "geomocap/exporters/gltf_accessor.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace geomocap::exporters {

StatusOr<std::vector<float>> ReadAccessorFloats(const tinygltf::Model& model, int index, int width, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) return DataError(what + ": no accessor " + std::to_string(index));
  const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
  if (tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)) != width) {
    return DataError(what + ": accessor " + std::to_string(index) + " has the wrong type");
  }
  if (a.sparse.isSparse) return UnsupportedError(what + ": accessor " + std::to_string(index) + " is sparse (not read)");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size())) {
    return DataError(what + ": accessor " + std::to_string(index) + " has no bufferView");
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(a.bufferView)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) return DataError(what + ": a bufferView names no buffer");
  const std::vector<unsigned char>& data = model.buffers[static_cast<size_t>(view.buffer)].data;
  const int component = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (component <= 0) return DataError(what + ": accessor " + std::to_string(index) + " has an unknown component type");
  const size_t element = static_cast<size_t>(component) * static_cast<size_t>(width);
  const size_t stride = view.byteStride > 0 ? view.byteStride : element;
  const size_t start = view.byteOffset + a.byteOffset;
  if (a.count > 0 && (start + (a.count - 1) * stride + element > data.size() || start + (a.count - 1) * stride + element > view.byteOffset + view.byteLength)) {
    return DataError(what + ": accessor " + std::to_string(index) + " runs past its buffer");
  }
  std::vector<float> out(a.count * static_cast<size_t>(width));
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + start + i * stride;
    for (int c = 0; c < width; ++c) {
      const unsigned char* q = p + static_cast<size_t>(c * component);
      float v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, q, 4); break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: v = std::max(static_cast<float>(*reinterpret_cast<const int8_t*>(q)) / 127.0f, -1.0f); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = static_cast<float>(*q) / 255.0f; break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          int16_t s;
          std::memcpy(&s, q, 2);
          v = std::max(static_cast<float>(s) / 32767.0f, -1.0f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t s;
          std::memcpy(&s, q, 2);
          v = static_cast<float>(s) / 65535.0f;
          break;
        }
        default: return DataError(what + ": accessor " + std::to_string(index) + " is not float or normalised integer");
      }
      out[i * static_cast<size_t>(width) + static_cast<size_t>(c)] = v;
    }
  }
  return out;
}

}  // namespace geomocap::exporters

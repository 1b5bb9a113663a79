#include "gltf_accessor.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

namespace geomocap::exporters {

namespace {

namespace fs = std::filesystem;

// The folder external files must stay in, for the file-system callbacks.
struct Confinement {
  fs::path root;  // absolute, normalised
  std::string refused;  // the first URI refused, for the message
};

// True when `file` (as tinygltf joined it to the base folder) is `root` or below it.
bool Inside(const Confinement& c, const std::string& file) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(file), ec).lexically_normal();
  if (ec) return false;
  auto r = c.root.begin();
  auto q = p.begin();
  for (; r != c.root.end(); ++r, ++q) {
    if (r->empty()) continue;  // the trailing "" of a folder path
    if (q == p.end() || *q != *r) return false;
  }
  return true;
}

// The whole of `in` read by its size. Not through istreambuf_iterator: GCC 12 warns falsely of a
// null dereference inside libstdc++'s streambuf there (-Wnull-dereference).
template <typename Bytes>
bool ReadWhole(std::ifstream& in, Bytes* out) {
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return false;
  in.seekg(0);
  out->resize(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size));
  return in.gcount() == size;
}

bool ConfinedExists(const std::string& file, void* user) {
  auto* c = static_cast<Confinement*>(user);
  if (!Inside(*c, file)) {
    if (c->refused.empty()) c->refused = file;
    return false;
  }
  std::error_code ec;
  return fs::is_regular_file(file, ec);
}

std::string ConfinedExpand(const std::string& path, void*) { return path; }  // no "~" or $VAR expansion

bool ConfinedRead(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
  auto* c = static_cast<Confinement*>(user);
  if (!Inside(*c, file)) {
    if (c->refused.empty()) c->refused = file;
    if (err != nullptr) *err += "refused to read '" + file + "': outside the file's folder\n";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (err != nullptr) *err += "cannot open '" + file + "'\n";
    return false;
  }
  if (!ReadWhole(in, out)) {
    if (err != nullptr) *err += "cannot read '" + file + "'\n";
    return false;
  }
  return true;
}

bool RefuseWrite(std::string* err, const std::string& file, const std::vector<unsigned char>&, void*) {
  if (err != nullptr) *err += "refused to write '" + file + "'\n";
  return false;
}

// Keeps an image as its encoded bytes.
bool KeepImageEncoded(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

uint32_t ReadU32(std::string_view b, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;  // GLB is little-endian, as is every machine this builds on
}

// The GLB container's own lengths, which tinygltf reports only as "invalid": a truncated
// download is the commonest broken GLB, and saying so is what the user needs.
Status CheckGlbContainer(const std::string& file, std::string_view b) {
  if (b.size() < 12) return DataError(file + ": truncated GLB: " + std::to_string(b.size()) + " bytes, less than the 12-byte header");
  const uint32_t version = ReadU32(b, 4), length = ReadU32(b, 8);
  if (version != 2) return DataError(file + ": GLB version " + std::to_string(version) + " (only glTF 2.0 is read)");
  if (length > b.size()) {
    return DataError(file + ": truncated GLB: the header declares " + std::to_string(length) + " bytes, the file has " + std::to_string(b.size()));
  }
  size_t at = 12;
  for (int chunk = 0; at < length; ++chunk) {
    if (at + 8 > length) return DataError(file + ": truncated GLB: chunk " + std::to_string(chunk) + " header cut at byte " + std::to_string(at));
    const uint32_t size = ReadU32(b, at);
    if (at + 8 + size > length) {
      return DataError(file + ": truncated GLB: chunk " + std::to_string(chunk) + " declares " + std::to_string(size) + " bytes at byte " +
                       std::to_string(at + 8) + ", the file has " + std::to_string(length - at - 8) + " left");
    }
    at += 8 + size;
  }
  return Status::Ok();
}


// Every bufferView within its buffer: tinygltf checks them only where an accessor is read, and
// a writer that copies the file through (WriteGltfWithAnimation) would copy the bad range on.
Status CheckBufferViews(const tinygltf::Model& model, const std::string& file) {
  for (size_t v = 0; v < model.bufferViews.size(); ++v) {
    const tinygltf::BufferView& view = model.bufferViews[v];
    const std::string where = file + ": bufferView " + std::to_string(v);
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) return DataError(where + " names no buffer");
    const size_t size = model.buffers[static_cast<size_t>(view.buffer)].data.size();
    if (view.byteOffset > size || view.byteLength > size - view.byteOffset) {
      return DataError(where + ": bytes " + std::to_string(view.byteOffset) + " to " + std::to_string(view.byteOffset) + " + " +
                       std::to_string(view.byteLength) + " lie beyond buffer " + std::to_string(view.buffer) + "'s " + std::to_string(size) + " bytes");
    }
  }
  return Status::Ok();
}

}  // namespace

Status LoadGltfModel(std::string_view bytes, const std::string& name, const fs::path& base_dir, const GltfLoadOptions& options,
                     tinygltf::Model* model, std::string* warnings) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) return UnsupportedError(name + ": larger than 4 GB");
  std::error_code ec;
  Confinement confinement{fs::absolute(base_dir.empty() ? fs::path(".") : base_dir, ec).lexically_normal(), {}};
  if (ec) return IoError(name + ": cannot resolve its folder: " + ec.message());
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&ConfinedExists, &ConfinedExpand, &ConfinedRead, &RefuseWrite, &confinement});
  if (!options.decode_images) loader.SetImageLoader(KeepImageEncoded, nullptr);
  std::string err, warn;
  const std::string base = confinement.root.string();
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  if (binary) GEOMOCAP_RETURN_IF_ERROR(CheckGlbContainer(name, bytes));
  const bool ok = binary ? loader.LoadBinaryFromMemory(model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()), size, base)
                         : loader.LoadASCIIFromString(model, &err, &warn, bytes.data(), size, base);
  if (!ok) {
    if (!confinement.refused.empty()) {
      return DataError(name + ": names the file '" + confinement.refused + "', outside its folder (refused)");
    }
    std::string why = err.empty() ? warn : err;
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    return DataError(name + ": not a readable glTF: " + why);
  }
  GEOMOCAP_RETURN_IF_ERROR(CheckBufferViews(*model, name));
  if (warnings != nullptr) *warnings = warn;
  return Status::Ok();
}

Status LoadGltfFile(const fs::path& path, const GltfLoadOptions& options, tinygltf::Model* model, std::string* warnings) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return NotFoundError(file + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(file + ": cannot open");
  std::string bytes;
  if (!ReadWhole(in, &bytes)) return IoError(file + ": read error");
  return LoadGltfModel(bytes, file, path.parent_path(), options, model, warnings);
}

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
  // Every bound in subtractions of known-smaller values: a file's offsets and counts are
  // 64-bit and may be chosen to wrap a sum around.
  auto past = [&] { return DataError(what + ": accessor " + std::to_string(index) + " runs past its buffer"); };
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) return past();
  if (a.byteOffset > view.byteLength) return past();
  const size_t start = view.byteOffset + a.byteOffset;
  const size_t room = view.byteLength - a.byteOffset;  // bytes from `start` to the view's end
  if (a.count > 0 && (element > room || (a.count - 1) > (room - element) / stride)) return past();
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

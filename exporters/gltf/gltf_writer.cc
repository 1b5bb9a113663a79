#include "geomocap/exporters/gltf_writer.h"
#include "geomocap/exporters/export_check.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/export_skeleton.h"
#include "geomocap/exporters/key_reduction.h"

namespace geomocap::exporters {
namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// One buffer; every accessor in a bufferView of its own, 4-byte aligned (the largest
// component here is 4 bytes, and vertex attributes must start on a multiple of their size).
// The bytes go into the model's buffer, or, given a sink, to the sink as they come (StreamGlb:
// only their count is kept).
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model, const ByteSink* sink = nullptr) : model_(model), sink_(sink) {}

  int Add(const void* data, size_t bytes, int target) {
    Pad();
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = size_;
    view.byteLength = bytes;
    if (target != 0) view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    if (sink_ != nullptr) {
      if (bytes > 0) (*sink_)(std::string_view(reinterpret_cast<const char*>(p), bytes));
    } else {
      std::vector<unsigned char>& buffer = model_->buffers[0].data;
      buffer.insert(buffer.end(), p, p + bytes);
    }
    size_ += bytes;
    model_->bufferViews.push_back(view);
    return static_cast<int>(model_->bufferViews.size()) - 1;
  }

  // Zeros up to a multiple of 4 bytes.
  void Pad() {
    static constexpr char kZeros[4] = {};
    const size_t pad = (4 - size_ % 4) % 4;
    if (pad == 0) return;
    if (sink_ != nullptr) {
      (*sink_)(std::string_view(kZeros, pad));
    } else {
      model_->buffers[0].data.insert(model_->buffers[0].data.end(), pad, 0);
    }
    size_ += pad;
  }

  size_t size() const { return size_; }

  // An accessor over `count` elements of `type` (TINYGLTF_TYPE_*) in a new bufferView.
  template <typename T>
  int Accessor(const std::vector<T>& values, int component, int type, size_t count, int target = 0,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = Add(values.data(), values.size() * sizeof(T), target);
    a.componentType = component;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model_->accessors.push_back(a);
    return static_cast<int>(model_->accessors.size()) - 1;
  }

 private:
  tinygltf::Model* model_;
  const ByteSink* sink_;
  size_t size_ = 0;
};

std::vector<double> Vec(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

// Nodes 0..n-1 are the joints; then one leaf node per End Site (named "<joint>_End"), so the
// last bones have a length and a direction in tools that build bones between nodes (Blender's
// head, finger and toe bones); then the body. The skeleton is export_skeleton.h's, with its
// bone frames.
struct Layout {
  ExportSkeleton skeleton;
  std::vector<std::string> names;  // per clip joint
};

void AddSkin(const Layout& layout, BufferBuilder* buffers, tinygltf::Model* model) {
  // The inverse of a rest world matrix [R t] is [R^T -R^T t]: no general matrix inversion.
  const size_t nodes = static_cast<size_t>(layout.skeleton.size());
  std::vector<float> ibm;
  ibm.reserve(16 * nodes);
  for (size_t j = 0; j < nodes; ++j) {
    const ExportJoint& e = layout.skeleton.joints[j];
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d rt = e.frame.toRotationMatrix().transpose();
    m.topLeftCorner<3, 3>() = rt;
    m.topRightCorner<3, 1>() = -(rt * e.rest_world);
    for (int k = 0; k < 16; ++k) ibm.push_back(static_cast<float>(m.data()[k]));  // column-major, as glTF
  }
  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.skeleton = 0;
  for (size_t j = 0; j < nodes; ++j) skin.joints.push_back(static_cast<int>(j));
  skin.inverseBindMatrices = buffers->Accessor(ibm, kFloat, TINYGLTF_TYPE_MAT4, nodes);
  model->skins.push_back(skin);
}

void AddMesh(const rig::Clip& clip, const GltfExportOptions& options, BufferBuilder* buffers, tinygltf::Model* model) {
  const rig::Skeleton& s = clip.skeleton;
  const BodyMesh body = MakeCapsuleBody(s, options.map, options.mesh);
  if (body.positions.empty()) return;
  const size_t n = model->skins[0].joints.size();  // the weights' joints index the skin
  const size_t vertices = body.positions.size();

  std::vector<float> positions, normals, weights;
  positions.reserve(3 * vertices);
  normals.reserve(3 * vertices);
  weights.reserve(4 * vertices);
  for (size_t v = 0; v < vertices; ++v) {
    positions.insert(positions.end(), body.positions[v].data(), body.positions[v].data() + 3);
    normals.insert(normals.end(), body.normals[v].data(), body.normals[v].data() + 3);
    weights.insert(weights.end(), body.weights[v].begin(), body.weights[v].end());
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      buffers->Accessor(positions, kFloat, TINYGLTF_TYPE_VEC3, vertices, TINYGLTF_TARGET_ARRAY_BUFFER, Vec(body.min), Vec(body.max));
  primitive.attributes["NORMAL"] = buffers->Accessor(normals, kFloat, TINYGLTF_TYPE_VEC3, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (n <= 256) {
    std::vector<std::uint8_t> joints;
    joints.reserve(4 * vertices);
    for (const auto& j : body.joints) {
      for (std::uint16_t k : j) joints.push_back(static_cast<std::uint8_t>(k));
    }
    primitive.attributes["JOINTS_0"] =
        buffers->Accessor(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
  } else {
    std::vector<std::uint16_t> joints;
    joints.reserve(4 * vertices);
    for (const auto& j : body.joints) joints.insert(joints.end(), j.begin(), j.end());
    primitive.attributes["JOINTS_0"] =
        buffers->Accessor(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  primitive.attributes["WEIGHTS_0"] = buffers->Accessor(weights, kFloat, TINYGLTF_TYPE_VEC4, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (vertices <= 65535) {
    std::vector<std::uint16_t> indices(body.indices.begin(), body.indices.end());
    primitive.indices = buffers->Accessor(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR,
                                          indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  } else {
    primitive.indices = buffers->Accessor(body.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                          body.indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  primitive.material = 0;

  tinygltf::Material material;
  material.name = "body";
  material.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.50, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model->materials.push_back(material);

  tinygltf::Mesh mesh;
  mesh.name = "body";
  mesh.primitives.push_back(primitive);
  model->meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = "body";
  node.mesh = 0;
  node.skin = 0;
  model->nodes.push_back(node);
  model->scenes[0].nodes.push_back(static_cast<int>(model->nodes.size()) - 1);
}

// Per-frame values of one channel, then its keys (all frames, or the reduced set) as a
// sampler sharing time accessors between channels with the same keys.
class AnimationBuilder {
 public:
  AnimationBuilder(const rig::Clip& clip, BufferBuilder* buffers, tinygltf::Animation* animation)
      : clip_(clip), buffers_(buffers), animation_(animation) {}

  void Translation(int node, const std::vector<Eigen::Vector3d>& values, double tolerance) {
    const std::vector<int> keys = ReduceVectorKeys(values, tolerance);
    std::vector<float> out;
    out.reserve(3 * keys.size());
    for (int k : keys) {
      for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(values[static_cast<size_t>(k)][c]));
    }
    Channel(node, "translation", keys, buffers_->Accessor(out, kFloat, TINYGLTF_TYPE_VEC3, keys.size()));
  }

  // `values` already sign-continuous.
  void Rotation(int node, const std::vector<Eigen::Quaterniond>& values, double tolerance_rad) {
    const std::vector<int> keys = ReduceRotationKeys(values, tolerance_rad);
    std::vector<float> out;
    out.reserve(4 * keys.size());
    for (int k : keys) {
      // Normalised again in float, so a reader that checks unit length in float sees 1.
      Eigen::Vector4f q = values[static_cast<size_t>(k)].coeffs().cast<float>();  // x y z w: glTF's order
      q /= q.norm();
      out.insert(out.end(), q.data(), q.data() + 4);
    }
    Channel(node, "rotation", keys, buffers_->Accessor(out, kFloat, TINYGLTF_TYPE_VEC4, keys.size()));
  }

  long keys() const { return keys_; }
  long keys_every_frame() const { return every_frame_; }

 private:
  void Channel(int node, const char* path, const std::vector<int>& keys, int output) {
    auto [it, added] = times_.try_emplace(keys, -1);
    if (added) {
      std::vector<float> t;
      t.reserve(keys.size());
      // Each key's time computed from its frame number, never accumulated: frame k is at
      // exactly k * frame time (to float precision).
      for (int k : keys) t.push_back(static_cast<float>(k * clip_.frame_time_s));
      it->second = buffers_->Accessor(t, kFloat, TINYGLTF_TYPE_SCALAR, t.size(), 0, {t.front()}, {t.back()});
    }
    tinygltf::AnimationSampler sampler;
    sampler.input = it->second;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation_->samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation_->samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation_->channels.push_back(channel);
    keys_ += static_cast<long>(keys.size());
    every_frame_ += clip_.num_frames();
  }

  const rig::Clip& clip_;
  BufferBuilder* buffers_;
  tinygltf::Animation* animation_;
  std::map<std::vector<int>, int> times_;
  long keys_ = 0, every_frame_ = 0;
};

// Three decimals: the tracker's levels are coarse, and the JSON stays a few bytes a value.
int ConfidenceMillis(const rig::Clip& clip, int frame, int joint) {
  return static_cast<int>(std::round(1000.0 * static_cast<double>(clip.confidence_at(frame, joint))));
}

// `frames_placeholder` null: the table itself; else this string stands for its "frames".
tinygltf::Value ConfidenceExtras(const rig::Clip& clip, const Layout& layout, const char* frames_placeholder) {
  tinygltf::Value::Array joints;
  for (const std::string& name : layout.names) joints.emplace_back(name);
  tinygltf::Value::Object confidence;
  confidence["joints"] = tinygltf::Value(std::move(joints));
  if (frames_placeholder != nullptr) {
    confidence["frames"] = tinygltf::Value(std::string(frames_placeholder));
  } else {
    tinygltf::Value::Array frames;
    frames.reserve(clip.poses.size());
    const int n = clip.skeleton.num_joints();
    for (int f = 0; f < clip.num_frames(); ++f) {
      tinygltf::Value::Array row;
      row.reserve(static_cast<size_t>(n));
      for (int j = 0; j < n; ++j) row.emplace_back(ConfidenceMillis(clip, f, j) / 1000.0);
      frames.emplace_back(std::move(row));
    }
    confidence["frames"] = tinygltf::Value(std::move(frames));
  }
  confidence["description"] = tinygltf::Value(std::string(
      "per frame, per joint (in the order of 'joints'), in [0, 1]: 1 seen in both views, 0.5 one view, 0.2 held by the "
      "tracker, 0 not seen"));
  tinygltf::Value::Object geomocap;
  geomocap["confidence"] = tinygltf::Value(std::move(confidence));
  tinygltf::Value::Object extras;
  extras["geomocap"] = tinygltf::Value(std::move(geomocap));
  return tinygltf::Value(std::move(extras));
}

Status CheckExport(const rig::Clip& clip, const GltfExportOptions& options, GltfContainer container, const std::string& bin_name) {
  GEOMOCAP_RETURN_IF_ERROR(CheckClipForExport(clip, "glTF", 1, StoredAs::kFloat));
  if (!(options.rotation_tolerance_deg >= 0) || !(options.translation_tolerance_m >= 0)) {
    return InvalidArgumentError("glTF export: key reduction tolerances must be 0 or more");
  }
  const size_t n = clip.skeleton.joints.size();
  if (n > 65536) return InvalidArgumentError("glTF export: " + std::to_string(n) + " joints, more than 65536");
  if (container == GltfContainer::kGltf && bin_name.empty()) return InvalidArgumentError("glTF export: a .gltf needs its .bin's name");
  return Status::Ok();
}

Layout MakeLayout(const rig::Clip& clip, const GltfExportOptions& options) {
  Layout layout;
  layout.skeleton = MakeExportSkeleton(clip.skeleton, options.names, options.map, options.bone_axes);
  for (size_t j = 0; j < clip.skeleton.joints.size(); ++j) layout.names.push_back(layout.skeleton.joints[j].name);
  return layout;
}

struct BuiltModel {
  tinygltf::Model model;
  size_t buffer_bytes = 0;  // padded to 4
  long keys = 0, keys_every_frame = 0;
};

// The model of a checked clip. The buffer's bytes stay in the model, or go to `sink`;
// `frames_placeholder` as ConfidenceExtras.
BuiltModel BuildModel(const rig::Clip& clip, const GltfExportOptions& options, const Layout& layout, const ByteSink* sink,
                      const char* frames_placeholder) {
  const rig::Skeleton& s = clip.skeleton;
  const size_t n = s.joints.size();
  BuiltModel built;
  tinygltf::Model& model = built.model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("geomocap ") + GEOMOCAP_VERSION;
  model.buffers.emplace_back();
  model.scenes.emplace_back();
  model.scenes[0].name = "capture";
  model.defaultScene = 0;
  const ExportSkeleton& skeleton = layout.skeleton;
  for (int j = 0; j < skeleton.size(); ++j) {
    tinygltf::Node node;
    node.name = skeleton.joints[static_cast<size_t>(j)].name;
    const Eigen::Vector3d t = skeleton.RestTranslation(j);
    if (!t.isZero(0)) node.translation = {t.x(), t.y(), t.z()};
    const Eigen::Quaterniond q = skeleton.RestRotation(j);
    if (q.vec().squaredNorm() > 0) node.rotation = {q.x(), q.y(), q.z(), q.w()};
    for (int c : skeleton.children[static_cast<size_t>(j)]) node.children.push_back(c);
    model.nodes.push_back(node);
  }
  model.scenes[0].nodes.push_back(0);

  BufferBuilder buffers(&model, sink);
  // The skin even without a body: tools that build an armature from a skin (Blender) would
  // otherwise import the joints as empties.
  AddSkin(layout, &buffers, &model);
  if (options.body_mesh) AddMesh(clip, options, &buffers, &model);

  tinygltf::Animation animation;
  animation.name = options.animation_name.empty() ? "capture" : options.animation_name;
  AnimationBuilder builder(clip, &buffers, &animation);
  const double rotation_tolerance = options.rotation_tolerance_deg * std::numbers::pi / 180;
  std::vector<Eigen::Vector3d> translations(clip.poses.size());
  for (size_t f = 0; f < clip.poses.size(); ++f) translations[f] = skeleton.FileTranslation(0, clip.poses[f].root_translation);
  builder.Translation(0, translations, options.translation_tolerance_m);
  const bool per_joint = std::any_of(clip.poses.begin(), clip.poses.end(), [](const rig::Pose& p) { return !p.local_translations.empty(); });
  std::vector<Eigen::Quaterniond> rotations(clip.poses.size());
  for (size_t j = 0; j < n; ++j) {
    for (size_t f = 0; f < clip.poses.size(); ++f) {
      Eigen::Quaterniond q = skeleton.FileRotation(static_cast<int>(j), clip.poses[f].local_rotations[j].normalized());
      // q and -q are one rotation; a reader interpolating component-wise (as LINEAR on
      // quaternions is often implemented) needs neighbours in the same hemisphere.
      if (f > 0 && rotations[f - 1].dot(q) < 0) q.coeffs() = -q.coeffs();
      rotations[f] = q;
    }
    builder.Rotation(static_cast<int>(j), rotations, rotation_tolerance);
    if (per_joint && j > 0) {
      for (size_t f = 0; f < clip.poses.size(); ++f) {
        translations[f] = skeleton.FileTranslation(
            static_cast<int>(j), clip.poses[f].local_translations.empty() ? s.joints[j].rest_offset : clip.poses[f].local_translations[j]);
      }
      builder.Translation(static_cast<int>(j), translations, options.translation_tolerance_m);
    }
  }
  if (!clip.confidence.empty()) animation.extras = ConfidenceExtras(clip, layout, frames_placeholder);
  model.animations.push_back(std::move(animation));

  // The GLB's BIN chunk is padded to 4 bytes; the buffer says the same length.
  buffers.Pad();
  built.buffer_bytes = buffers.size();
  built.keys = builder.keys();
  built.keys_every_frame = builder.keys_every_frame();
  return built;
}

// What stands for the confidence table's "frames" in StreamGlb's JSON, quoted as the JSON
// writes it.
constexpr const char* kFramesPlaceholder = "geomocap:confidence-frames";

void PutUint32(std::uint32_t v, std::string* out) {
  for (int k = 0; k < 4; ++k) out->push_back(static_cast<char>((v >> (8 * k)) & 0xffu));  // little-endian, as GLB
}

// The confidence table's frames as tinygltf writes them through nlohmann::json:
// [[c,c,...],...]. A value is k / 1000 for k in 0..1000 (ConfidenceMillis), so the numbers are
// written once by nlohmann and looked up. Handed to `sink` in pieces; returns the byte count.
size_t StreamConfidenceFrames(const rig::Clip& clip, const ByteSink* sink) {
  std::vector<std::string> numbers(1001);
  for (int k = 0; k <= 1000; ++k) numbers[static_cast<size_t>(k)] = nlohmann::json(k / 1000.0).dump();
  const int n = clip.skeleton.num_joints();
  std::string out = "[";
  size_t total = 0;
  for (int f = 0; f < clip.num_frames(); ++f) {
    out += f == 0 ? "[" : ",[";
    for (int j = 0; j < n; ++j) {
      if (j > 0) out += ',';
      out += numbers[static_cast<size_t>(std::clamp(ConfidenceMillis(clip, f, j), 0, 1000))];
    }
    out += ']';
    if (out.size() >= (size_t{1} << 16)) {
      total += out.size();
      if (sink != nullptr) (*sink)(out);
      out.clear();
    }
  }
  out += ']';
  total += out.size();
  if (sink != nullptr) (*sink)(out);
  return total;
}

}  // namespace

StatusOr<GltfFile> FormatGltf(const rig::Clip& clip, const GltfExportOptions& options, GltfContainer container,
                              const std::string& bin_name) {
  GEOMOCAP_RETURN_IF_ERROR(CheckExport(clip, options, container, bin_name));
  BuiltModel built = BuildModel(clip, options, MakeLayout(clip, options), nullptr, nullptr);
  tinygltf::Model& model = built.model;
  GltfFile file;
  file.keys = built.keys;
  file.keys_every_frame = built.keys_every_frame;
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (container == GltfContainer::kGlb) {
    if (!writer.WriteGltfSceneToStream(&model, stream, false, true)) return InternalError("glTF export: tinygltf could not serialise the GLB");
    file.main = stream.str();
    return file;
  }
  // A .gltf refers to its .bin by name; tinygltf's stream writer would embed it as base64, so
  // the buffer is written empty and its uri and length set here.
  file.bin.assign(model.buffers[0].data.begin(), model.buffers[0].data.end());
  model.buffers[0].data.clear();
  if (!writer.WriteGltfSceneToStream(&model, stream, true, false)) return InternalError("glTF export: tinygltf could not serialise the glTF");
  nlohmann::json json = nlohmann::json::parse(stream.str(), nullptr, false);
  if (json.is_discarded() || !json.contains("buffers")) return InternalError("glTF export: tinygltf wrote JSON that does not parse");
  json["buffers"][0] = {{"byteLength", file.bin.size()}, {"uri", bin_name}};
  file.main = json.dump(2);
  return file;
}

Status StreamGlb(const rig::Clip& clip, const GltfExportOptions& options, const ByteSink& sink, GltfFile* written) {
  GEOMOCAP_RETURN_IF_ERROR(CheckExport(clip, options, GltfContainer::kGlb, ""));
  const Layout layout = MakeLayout(clip, options);
  // First the JSON, with the buffer measured but not kept and the confidence frames left out.
  const ByteSink discard = [](std::string_view) {};
  BuiltModel measured = BuildModel(clip, options, layout, &discard, kFramesPlaceholder);
  tinygltf::TinyGLTF writer;
  std::string json;
  {
    std::ostringstream stream;
    if (!writer.WriteGltfSceneToStream(&measured.model, stream, false, true)) {
      return InternalError("glTF export: tinygltf could not serialise the GLB");
    }
    const std::string glb = stream.str();  // a JSON chunk only: the model's buffer is empty
    if (glb.size() < 20) return InternalError("glTF export: tinygltf wrote a GLB without a JSON chunk");
    std::uint32_t length = 0;
    for (int k = 0; k < 4; ++k) length |= static_cast<std::uint32_t>(static_cast<unsigned char>(glb[12 + static_cast<size_t>(k)])) << (8 * k);
    json = glb.substr(20, length);
    while (!json.empty() && json.back() == ' ') json.pop_back();  // the chunk's padding
  }
  auto replace_once = [&json](const std::string& from, const std::string& to) {
    const size_t at = json.find(from);
    if (at == std::string::npos || json.find(from, at + 1) != std::string::npos) return false;
    json.replace(at, from.size(), to);
    return true;
  };
  if (!replace_once("\"buffers\":[{\"byteLength\":0}]", "\"buffers\":[{\"byteLength\":" + std::to_string(measured.buffer_bytes) + "}]")) {
    return InternalError("glTF export: the GLB's JSON does not give its buffer's length where expected");
  }
  // The JSON around the confidence frames, and their length.
  std::string before = json, after;
  size_t frames_bytes = 0;
  if (!clip.confidence.empty()) {
    const std::string token = std::string("\"") + kFramesPlaceholder + "\"";
    const size_t at = json.find(token);
    if (at == std::string::npos || json.find(token, at + 1) != std::string::npos) {
      return InternalError("glTF export: the GLB's JSON does not hold the confidence table where expected");
    }
    before = json.substr(0, at);
    after = json.substr(at + token.size());
    frames_bytes = StreamConfidenceFrames(clip, nullptr);
  }
  json.clear();
  json.shrink_to_fit();

  // The GLB (as tinygltf's WriteBinaryGltfStream): header, JSON chunk padded with spaces, BIN
  // chunk (already padded to 4).
  const size_t content = before.size() + frames_bytes + after.size();
  const size_t content_padding = (4 - content % 4) % 4;
  const bool bin = measured.buffer_bytes > 0;  // tinygltf writes no BIN chunk for an empty buffer
  const size_t total = 12 + 8 + content + content_padding + (bin ? 8 + measured.buffer_bytes : 0);
  if (total > 0xffffffffu) return InvalidArgumentError("glTF export: the GLB would be " + std::to_string(total) + " bytes, more than 4 GB");
  std::string head = "glTF";
  PutUint32(2, &head);
  PutUint32(static_cast<std::uint32_t>(total), &head);
  PutUint32(static_cast<std::uint32_t>(content + content_padding), &head);
  PutUint32(0x4E4F534Au, &head);  // "JSON"
  sink(head);
  sink(before);
  if (!clip.confidence.empty()) StreamConfidenceFrames(clip, &sink);
  std::string tail = after + std::string(content_padding, ' ');
  if (bin) {
    PutUint32(static_cast<std::uint32_t>(measured.buffer_bytes), &tail);
    PutUint32(0x004E4942u, &tail);  // "BIN\0"
  }
  sink(tail);
  // Then the same model again, its buffer's bytes to `sink`.
  measured = BuiltModel{};
  const BuiltModel emitted = BuildModel(clip, options, layout, &sink, kFramesPlaceholder);
  if (written != nullptr) {
    *written = GltfFile{};
    written->keys = emitted.keys;
    written->keys_every_frame = emitted.keys_every_frame;
  }
  return Status::Ok();
}

Status WriteGltf(const std::filesystem::path& path, const rig::Clip& clip, const GltfExportOptions& options, GltfFile* written) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb" && ext != ".gltf") {
    return InvalidArgumentError("glTF export: " + path.string() + ": the name must end in .glb or .gltf");
  }
  const GltfContainer container = ext == ".glb" ? GltfContainer::kGlb : GltfContainer::kGltf;
  std::filesystem::path bin_path = path;
  bin_path.replace_extension(".bin");
  GEOMOCAP_ASSIGN_OR_RETURN(GltfFile file, FormatGltf(clip, options, container, bin_path.filename().string()));
  if (container == GltfContainer::kGlb) {
    GEOMOCAP_RETURN_IF_ERROR(WriteFileAtomically(path, file.main).WithContext("glTF export: "));
  } else {
    // Both files complete before either is renamed into place; the .gltf last, so a .gltf
    // never names a .bin that is not there.
    AtomicFile bin, main;
    GEOMOCAP_RETURN_IF_ERROR(bin.Open(bin_path).WithContext("glTF export: "));
    GEOMOCAP_RETURN_IF_ERROR(main.Open(path).WithContext("glTF export: "));
    bin.Write(file.bin);
    main.Write(file.main);
    GEOMOCAP_RETURN_IF_ERROR(bin.Commit().WithContext("glTF export: "));
    if (Status s = main.Commit(); !s.ok()) {
      std::error_code ignored;
      std::filesystem::remove(bin_path, ignored);
      return s.WithContext("glTF export: ");
    }
  }
  if (written != nullptr) *written = std::move(file);
  return Status::Ok();
}

}  // namespace geomocap::exporters

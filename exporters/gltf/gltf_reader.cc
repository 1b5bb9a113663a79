#include "geomocap/exporters/gltf_reader.h"
#include "geomocap/exporters/export_check.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>

#include <Eigen/Geometry>
#include <sstream>

#include "geomocap/core/atomic_file.h"
#include "gltf_accessor.h"

namespace geomocap::exporters {
namespace {

struct Trs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
};

Trs NodeTrs(const tinygltf::Node& node) {
  Trs trs;
  if (node.matrix.size() == 16) {
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<size_t>(4 * c + r)];
    }
    trs.t = m.block<3, 1>(0, 3);
    Eigen::Matrix3d a = m.block<3, 3>(0, 0);
    for (int k = 0; k < 3; ++k) trs.s[k] = a.col(k).norm();
    for (int k = 0; k < 3; ++k) a.col(k) /= trs.s[k];
    trs.r = Eigen::Quaterniond(a).normalized();
    return trs;
  }
  if (node.translation.size() == 3) trs.t = {node.translation[0], node.translation[1], node.translation[2]};
  if (node.rotation.size() == 4) trs.r = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized();
  if (node.scale.size() == 3) trs.s = {node.scale[0], node.scale[1], node.scale[2]};
  return trs;
}

struct Channel {
  int joint = -1;
  bool rotation = false;  // else translation
  std::vector<float> times, values;
  bool step = false, cubic = false;
};

// Channel value at `t`: clamped at the ends, LINEAR (slerp for rotations), STEP; CUBICSPLINE
// read at its keys' values (the tangents ignored, with a warning).
template <int W>
Eigen::Matrix<double, W, 1> Value(const Channel& c, size_t key) {
  const size_t stride = c.cubic ? 3 * W : W;
  const size_t off = key * stride + (c.cubic ? W : 0);
  Eigen::Matrix<double, W, 1> v;
  for (int k = 0; k < W; ++k) v[k] = c.values[off + static_cast<size_t>(k)];
  return v;
}

void Sample(const Channel& c, double t, rig::Pose* pose) {
  const auto it = std::upper_bound(c.times.begin(), c.times.end(), static_cast<float>(t));
  size_t b = static_cast<size_t>(it - c.times.begin());
  size_t a = b == 0 ? 0 : b - 1;
  if (b >= c.times.size()) b = a = c.times.size() - 1;
  double u = 0;
  if (b != a && !c.step) u = std::clamp((t - static_cast<double>(c.times[a])) / static_cast<double>(c.times[b] - c.times[a]), 0.0, 1.0);
  if (b == 0) a = 0;
  const size_t j = static_cast<size_t>(c.joint);
  if (c.rotation) {
    const Eigen::Vector4d qa = Value<4>(c, a), qb = Value<4>(c, b);
    const Eigen::Quaterniond q = Eigen::Quaterniond(qa[3], qa[0], qa[1], qa[2]).normalized().slerp(u, Eigen::Quaterniond(qb[3], qb[0], qb[1], qb[2]).normalized());
    pose->local_rotations[j] = q.normalized();
  } else {
    const Eigen::Vector3d v = (1 - u) * Value<3>(c, a) + u * Value<3>(c, b);
    if (j == 0) pose->root_translation = v;
    else pose->local_translations[j] = v;
  }
}

}  // namespace

StatusOr<GltfClip> ReadGltfClip(const std::filesystem::path& path, const GltfReadOptions& options) {
  const std::string file = path.string();
  tinygltf::Model model;
  // Binary or JSON by the file's first bytes, not its name: .vrm and .vrma are GLBs.
  GEOMOCAP_RETURN_IF_ERROR(LoadGltfFile(path, GltfLoadOptions{}, &model));
  GltfClip out;
  const auto nodes = static_cast<int>(model.nodes.size());
  std::vector<int> parent(static_cast<size_t>(nodes), -1);
  for (int p = 0; p < nodes; ++p) {
    for (int c : model.nodes[static_cast<size_t>(p)].children) {
      if (c < 0 || c >= nodes || parent[static_cast<size_t>(c)] >= 0) return DataError(file + ": node " + std::to_string(p) + " has an invalid or shared child");
      parent[static_cast<size_t>(c)] = p;
    }
  }
  // One parent each still allows a cycle (a node its own ancestor), which every walk below
  // would follow for ever; and the walks recurse, so the nesting is bounded as the BVH
  // reader's is. Each node's depth is found once: linear in the nodes.
  {
    constexpr int kMaxDepth = rig::kMaxSkeletonDepth;  // as every skeleton reader; real rigs are < 20 deep
    std::vector<int> depth(static_cast<size_t>(nodes), -1);  // -1 unknown, -2 on the chain being walked
    std::vector<int> chain;
    for (int n = 0; n < nodes; ++n) {
      chain.clear();
      int m = n;
      while (m >= 0 && depth[static_cast<size_t>(m)] == -1) {
        depth[static_cast<size_t>(m)] = -2;
        chain.push_back(m);
        m = parent[static_cast<size_t>(m)];
      }
      if (m >= 0 && depth[static_cast<size_t>(m)] == -2) return DataError(file + ": node " + std::to_string(m) + " is its own ancestor (the nodes form a cycle)");
      int d = m < 0 ? 0 : depth[static_cast<size_t>(m)] + 1;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it, ++d) {
        if (d > kMaxDepth) return DataError(file + ": node " + std::to_string(*it) + " is nested deeper than " + std::to_string(kMaxDepth) + " levels");
        depth[static_cast<size_t>(*it)] = d;
      }
    }
  }
  if (options.animation < 0 || (options.animation >= static_cast<int>(model.animations.size()) && !model.animations.empty())) {
    return DataError(file + ": no animation " + std::to_string(options.animation) + " (the file has " + std::to_string(model.animations.size()) + ")");
  }
  const tinygltf::Animation* animation = model.animations.empty() ? nullptr : &model.animations[static_cast<size_t>(options.animation)];
  if (animation != nullptr) out.animation_name = animation->name;

  // A VRM humanoid's bones (VRMC_vrm in an avatar, VRMC_vrm_animation in a clip): node by
  // VRM bone name.
  std::vector<std::pair<std::string, int>> human_nodes;
  for (const char* ext : {"VRMC_vrm", "VRMC_vrm_animation"}) {
    const auto it = model.extensions.find(ext);
    if (it == model.extensions.end()) continue;
    const tinygltf::Value& bones = it->second.Get("humanoid").Get("humanBones");
    if (!bones.IsObject()) continue;
    for (const std::string& key : bones.Keys()) {
      const tinygltf::Value& node = bones.Get(key).Get("node");
      if (node.IsInt() && node.Get<int>() >= 0 && node.Get<int>() < nodes) human_nodes.emplace_back(key, node.Get<int>());
    }
  }
  auto mark = [&](std::vector<char>& is_joint, int top) {
    std::function<void(int)> visit = [&](int n) {
      is_joint[static_cast<size_t>(n)] = 1;
      for (int c : model.nodes[static_cast<size_t>(n)].children) visit(c);
    };
    visit(top);
  };
  // The joints: the first skin's, or the VRM humanoid's hips and all below, or the subtree of
  // the first animated node's top ancestor.
  std::vector<char> is_joint(static_cast<size_t>(nodes), 0);
  const auto hips = std::find_if(human_nodes.begin(), human_nodes.end(), [](const auto& b) { return b.first == "hips"; });
  if (!model.skins.empty()) {
    if (model.skins.size() > 1) out.warnings.push_back("the file has " + std::to_string(model.skins.size()) + " skins; the first is read");
    for (int j : model.skins[0].joints) {
      if (j < 0 || j >= nodes) return DataError(file + ": skin 0 names node " + std::to_string(j) + ", which does not exist");
      is_joint[static_cast<size_t>(j)] = 1;
    }
  } else if (hips != human_nodes.end()) {
    mark(is_joint, hips->second);
  } else if (animation != nullptr && !animation->channels.empty()) {
    int top = animation->channels[0].target_node;
    if (top < 0 || top >= nodes) return DataError(file + ": animation channel 0 targets no node");
    while (parent[static_cast<size_t>(top)] >= 0) top = parent[static_cast<size_t>(top)];
    mark(is_joint, top);
  } else {
    return DataError(file + ": no skin and no animation: nothing to read as a skeleton");
  }
  if (const auto joints = std::count(is_joint.begin(), is_joint.end(), 1); joints > rig::kMaxSkeletonJoints) {
    return DataError(file + ": a skeleton of " + std::to_string(joints) + " joints, more than the " + std::to_string(rig::kMaxSkeletonJoints) +
                     " any skeleton file may hold");
  }
  int root = -1;
  for (int n = 0; n < nodes; ++n) {
    if (!is_joint[static_cast<size_t>(n)]) continue;
    int p = parent[static_cast<size_t>(n)];
    while (p >= 0 && !is_joint[static_cast<size_t>(p)]) p = parent[static_cast<size_t>(p)];
    if (p < 0) {
      if (root >= 0) return DataError(file + ": the skin's joints have more than one root (nodes " + std::to_string(root) + " and " + std::to_string(n) + ")");
      root = n;
    }
  }
  // Non-joint ancestors of the root (an Armature node), folded into the root. Their scale
  // must be uniform: a skeleton's offsets can take one scale, not a shear.
  Eigen::Isometry3d above = Eigen::Isometry3d::Identity();
  double scale = 1;
  for (int p = parent[static_cast<size_t>(root)]; p >= 0; p = parent[static_cast<size_t>(p)]) {
    const Trs trs = NodeTrs(model.nodes[static_cast<size_t>(p)]);
    if ((trs.s.array() - trs.s.x()).abs().maxCoeff() > 1e-6 * std::abs(trs.s.x())) {
      return DataError(file + ": node '" + model.nodes[static_cast<size_t>(p)].name + "' has a non-uniform scale");
    }
    // above = ancestor * above, with the ancestor's scale carried separately.
    Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
    a.translate(trs.t);
    a.rotate(trs.r);
    above.translation() *= trs.s.x();
    above = a * above;
    scale *= trs.s.x();
  }

  std::vector<int> joint_of(static_cast<size_t>(nodes), -1);
  rig::Clip& clip = out.clip;
  std::vector<Eigen::Quaterniond> rest_rotation;
  std::function<void(int, int)> visit = [&](int n, int parent_joint) {
    if (!is_joint[static_cast<size_t>(n)]) return;  // a mesh or a helper under a joint
    const tinygltf::Node& node = model.nodes[static_cast<size_t>(n)];
    Trs trs = NodeTrs(node);
    if ((trs.s - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() > 1e-4) {
      out.warnings.push_back("joint '" + node.name + "' has a scale, which is ignored");
    }
    rig::Joint joint;
    joint.name = node.name.empty() ? "node" + std::to_string(n) : node.name;
    joint.parent = parent_joint;
    joint.rest_offset = parent_joint < 0 ? Eigen::Vector3d(above * (scale * trs.t)) : Eigen::Vector3d(scale * trs.t);
    if (parent_joint < 0) trs.r = Eigen::Quaterniond(above.rotation()) * trs.r;
    joint_of[static_cast<size_t>(n)] = static_cast<int>(clip.skeleton.joints.size());
    out.joint_nodes.push_back(n);
    clip.skeleton.joints.push_back(joint);
    rest_rotation.push_back(trs.r);
    const int me = joint_of[static_cast<size_t>(n)];
    for (int c : node.children) visit(c, me);
  };
  visit(root, -1);
  // Duplicate names make a skeleton invalid; a file may have them (glTF does not forbid it).
  for (size_t j = 0; j < clip.skeleton.joints.size(); ++j) {
    for (size_t k = 0; k < j; ++k) {
      if (clip.skeleton.joints[k].name == clip.skeleton.joints[j].name) {
        clip.skeleton.joints[j].name += "_" + std::to_string(out.joint_nodes[j]);
        break;
      }
    }
  }

  std::vector<Channel> channels;
  double end = 0;
  std::vector<double> steps;
  if (animation != nullptr) {
    for (size_t c = 0; c < animation->channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = animation->channels[c];
      if (ch.target_node < 0 || ch.target_node >= nodes) return DataError(file + ": animation channel " + std::to_string(c) + " targets no node");
      const int joint = joint_of[static_cast<size_t>(ch.target_node)];
      // Scale and morph weights are not a skeleton's motion; nodes outside it are not ours.
      if (joint < 0 || (ch.target_path != "rotation" && ch.target_path != "translation")) continue;
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(animation->samplers.size())) {
        return DataError(file + ": animation channel " + std::to_string(c) + " has no sampler");
      }
      const tinygltf::AnimationSampler& s = animation->samplers[static_cast<size_t>(ch.sampler)];
      Channel channel;
      channel.joint = joint;
      channel.rotation = ch.target_path == "rotation";
      channel.step = s.interpolation == "STEP";
      channel.cubic = s.interpolation == "CUBICSPLINE";
      const std::string what = file + ": animation channel " + std::to_string(c);
      GEOMOCAP_ASSIGN_OR_RETURN(channel.times, ReadAccessorFloats(model, s.input, 1, what + " times"));
      GEOMOCAP_ASSIGN_OR_RETURN(channel.values, ReadAccessorFloats(model, s.output, channel.rotation ? 4 : 3, what + " values"));
      const size_t per_key = static_cast<size_t>((channel.rotation ? 4 : 3) * (channel.cubic ? 3 : 1));
      if (channel.times.empty() || channel.values.size() != channel.times.size() * per_key) {
        return DataError(what + ": " + std::to_string(channel.times.size()) + " times for " + std::to_string(channel.values.size() / per_key) + " values");
      }
      if (!channel.rotation) {
        for (float& v : channel.values) v = static_cast<float>(static_cast<double>(v) * scale);
      }
      // The spec's rule for an animation input (finite, not negative, increasing), checked:
      // the times decide how many frames the clip gets.
      for (size_t k = 0; k < channel.times.size(); ++k) {
        const float t = channel.times[k];
        if (!std::isfinite(t) || t < 0 || (k > 0 && t < channel.times[k - 1])) {
          return DataError(what + " times: key " + std::to_string(k) + " at " + std::to_string(t) +
                           " s is not a finite, non-negative, increasing time");
        }
      }
      if (channel.cubic) out.warnings.push_back(what + ": CUBICSPLINE read at its keys, tangents ignored");
      end = std::max(end, static_cast<double>(channel.times.back()));
      for (size_t k = 1; k < channel.times.size(); ++k) steps.push_back(channel.times[k] - channel.times[k - 1]);
      channels.push_back(std::move(channel));
    }
  }
  double rate = options.frame_rate_hz;
  if (rate <= 0) {
    if (steps.empty()) {
      rate = 30;
    } else {
      std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
      const double step = steps[steps.size() / 2];
      rate = step > 0 ? 1 / step : 30;
    }
  }
  clip.frame_time_s = 1 / rate;
  // Frames on the rate's grid up to the last key (float times: within a thousandth of a frame).
  // Ten million frames is 46 hours at 60 Hz: more means key times or spacing no real clip has,
  // and a clip that could not be held in memory.
  constexpr double kMaxFrames = 1e7;
  const double grid = std::floor(end * rate + 1e-3) + 1;
  if (!(grid <= kMaxFrames)) {
    return DataError(file + ": animation " + std::to_string(options.animation) + " would be " + std::to_string(grid) + " frames at " +
                     std::to_string(rate) + " Hz (keys up to " + std::to_string(end) + " s): more than 10 million");
  }
  const int frames = static_cast<int>(grid);
  const bool moves_joints = std::any_of(channels.begin(), channels.end(), [](const Channel& c) { return !c.rotation && c.joint > 0; });
  const size_t n = clip.skeleton.joints.size();
  rig::Pose rest;
  rest.root_translation = clip.skeleton.joints[0].rest_offset;
  rest.local_rotations = rest_rotation;
  if (moves_joints) {
    rest.local_translations.resize(n);
    for (size_t j = 0; j < n; ++j) rest.local_translations[j] = clip.skeleton.joints[j].rest_offset;
  }
  clip.poses.assign(static_cast<size_t>(frames), rest);
  for (int f = 0; f < frames; ++f) {
    rig::Pose& pose = clip.poses[static_cast<size_t>(f)];
    for (const Channel& c : channels) {
      Sample(c, f * clip.frame_time_s, &pose);
      if (c.joint == 0 && !c.rotation) pose.root_translation = above * pose.root_translation;
      if (c.joint == 0 && c.rotation) pose.local_rotations[0] = Eigen::Quaterniond(above.rotation()) * pose.local_rotations[0];
    }
    if (moves_joints) pose.local_translations[0] = pose.root_translation;
  }
  if (Status s = clip.Validate(); !s.ok()) return DataError(file + ": " + s.message());
  out.rest = rest;
  out.rest.local_translations.clear();
  for (const auto& [bone, node] : human_nodes) {
    if (joint_of[static_cast<size_t>(node)] >= 0) out.humanoid.emplace_back(bone, joint_of[static_cast<size_t>(node)]);
  }
  out.above = above;
  out.above_scale = scale;
  for (const tinygltf::Mesh& mesh : model.meshes) {
    for (const tinygltf::Primitive& p : mesh.primitives) {
      if (!p.targets.empty()) {
        out.warnings.push_back("mesh '" + mesh.name + "' has morph targets, which are kept in the file but not animated");
        break;
      }
    }
  }
  return out;
}

}  // namespace geomocap::exporters

namespace geomocap::exporters {

Status WriteGltfWithAnimation(const std::filesystem::path& avatar, const GltfClip& read, const rig::Clip& clip, const std::string& name,
                              const std::filesystem::path& out, ExistingClips existing) {
  const std::string file = avatar.string();
  if (clip.skeleton.joints.size() != read.joint_nodes.size()) {
    return InvalidArgumentError("glTF export: the clip has " + std::to_string(clip.skeleton.joints.size()) + " joints, '" + file + "' " +
                                std::to_string(read.joint_nodes.size()));
  }
  GEOMOCAP_RETURN_IF_ERROR(CheckClipForExport(clip, "glTF", 1, StoredAs::kFloat));
  tinygltf::Model model;
  // The images decoded: tinygltf writes a decoded image back as it read it, and the avatar's
  // textures must survive.
  GltfLoadOptions load;
  load.decode_images = true;
  GEOMOCAP_RETURN_IF_ERROR(LoadGltfFile(avatar, load, &model));
  tinygltf::TinyGLTF loader;
  if (model.buffers.size() > 1) return UnsupportedError(file + ": " + std::to_string(model.buffers.size()) + " buffers; a GLB holds one");
  if (model.buffers.empty()) model.buffers.emplace_back();
  for (int node : read.joint_nodes) {
    if (node < 0 || node >= static_cast<int>(model.nodes.size())) return DataError(file + ": a joint maps to no node");
  }
  std::vector<unsigned char>& data = model.buffers[0].data;
  model.buffers[0].uri.clear();  // one GLB: the BIN chunk
  auto append = [&](const std::vector<float>& values, int type, size_t count, bool minmax) {
    while (data.size() % 4 != 0) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = values.size() * sizeof(float);
    const auto* p = reinterpret_cast<const unsigned char*>(values.data());
    data.insert(data.end(), p, p + view.byteLength);
    model.bufferViews.push_back(view);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = count;
    if (minmax) {
      a.minValues = {values.front()};
      a.maxValues = {values.back()};
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  };
  const size_t frames = clip.poses.size();
  std::vector<float> times(frames);
  for (size_t f = 0; f < frames; ++f) times[f] = static_cast<float>(static_cast<double>(f) * clip.frame_time_s);
  const int input = append(times, TINYGLTF_TYPE_SCALAR, frames, true);
  tinygltf::Animation animation;
  animation.name = name;
  auto channel = [&](int node, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(animation.samplers.size()) - 1;
    c.target_node = node;
    c.target_path = path;
    animation.channels.push_back(c);
  };
  // Back into the file's frames: the root under its non-joint ancestors, offsets unscaled.
  const Eigen::Isometry3d to_parent = read.above.inverse();
  const Eigen::Quaterniond to_parent_rotation(to_parent.rotation());
  const double unscale = 1 / read.above_scale;
  const bool per_joint = std::any_of(clip.poses.begin(), clip.poses.end(), [](const rig::Pose& p) { return !p.local_translations.empty(); });
  std::vector<float> values;
  for (size_t j = 0; j < clip.skeleton.joints.size(); ++j) {
    values.clear();
    Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
    for (size_t f = 0; f < frames; ++f) {
      Eigen::Quaterniond q = clip.poses[f].local_rotations[j];
      if (j == 0) q = to_parent_rotation * q;
      q.normalize();
      if (f > 0 && previous.dot(q) < 0) q.coeffs() = -q.coeffs();
      previous = q;
      Eigen::Vector4f v = q.coeffs().cast<float>();
      v /= v.norm();
      values.insert(values.end(), v.data(), v.data() + 4);
    }
    channel(read.joint_nodes[j], "rotation", append(values, TINYGLTF_TYPE_VEC4, frames, false));
    if (j == 0 || per_joint) {
      values.clear();
      for (size_t f = 0; f < frames; ++f) {
        const rig::Pose& p = clip.poses[f];
        const Eigen::Vector3d t = j == 0 ? Eigen::Vector3d(unscale * (to_parent * p.root_translation))
                                         : unscale * (p.local_translations.empty() ? clip.skeleton.joints[j].rest_offset : p.local_translations[j]);
        for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(t[c]));
      }
      channel(read.joint_nodes[j], "translation", append(values, TINYGLTF_TYPE_VEC3, frames, false));
    }
  }
  // First: the clip a viewer or an importer plays is the first one.
  if (existing == ExistingClips::kReplace) model.animations.clear();
  model.animations.insert(model.animations.begin(), std::move(animation));
  while (data.size() % 4 != 0) data.push_back(0);
  std::ostringstream stream;
  if (!loader.WriteGltfSceneToStream(&model, stream, false, true)) return InternalError("glTF export: tinygltf could not serialise " + out.string());
  return WriteFileAtomically(out, stream.str()).WithContext("glTF export: ");
}

}  // namespace geomocap::exporters

#include "geomocap/exporters/gltf_keys.h"

#include <tiny_gltf.h>

#include <utility>

#include "gltf_accessor.h"

namespace geomocap::exporters {
namespace {

std::string NodeName(const tinygltf::Model& model, int node) {
  if (node < 0 || node >= static_cast<int>(model.nodes.size())) return "node " + std::to_string(node);
  const std::string& n = model.nodes[static_cast<size_t>(node)].name;
  return n.empty() ? "node " + std::to_string(node) : "'" + n + "'";
}

}  // namespace

StatusOr<GltfFileKeys> ReadGltfKeys(std::string_view bytes, const std::string& name, const std::filesystem::path& base_dir) {
  tinygltf::Model model;
  GltfFileKeys out;
  // Textures are not the clip: they stay encoded (GltfLoadOptions' default).
  GEOMOCAP_RETURN_IF_ERROR(LoadGltfModel(bytes, name, base_dir, {}, &model, &out.warnings));
  out.node_names.reserve(model.nodes.size());
  for (const tinygltf::Node& n : model.nodes) out.node_names.push_back(n.name);
  out.skins = static_cast<int>(model.skins.size());
  out.meshes = static_cast<int>(model.meshes.size());
  out.animations.reserve(model.animations.size());
  for (size_t ai = 0; ai < model.animations.size(); ++ai) {
    const tinygltf::Animation& anim = model.animations[ai];
    GltfAnimationKeys& a = out.animations.emplace_back();
    a.name = anim.name;
    a.samplers = static_cast<int>(anim.samplers.size());
    const std::string aname = "animation " + std::to_string(ai) + (anim.name.empty() ? "" : " '" + anim.name + "'");
    a.channels.reserve(anim.channels.size());
    for (size_t ci = 0; ci < anim.channels.size(); ++ci) {
      const tinygltf::AnimationChannel& ch = anim.channels[ci];
      GltfChannelKeys& c = a.channels.emplace_back();
      c.target_node = ch.target_node;
      c.target_path = ch.target_path;
      c.sampler = ch.sampler;
      c.where = aname + " channel " + std::to_string(ci) + " (" + NodeName(model, ch.target_node) + " " + ch.target_path + ")";
      c.width = ch.target_path == "rotation" ? 4 : ch.target_path == "weights" ? 1 : 3;
      if (ch.sampler < 0 || ch.sampler >= a.samplers) continue;
      const tinygltf::AnimationSampler& s = anim.samplers[static_cast<size_t>(ch.sampler)];
      c.interpolation = s.interpolation;
      auto times = ReadAccessorFloats(model, s.input, 1, c.where + " input");
      auto values = ReadAccessorFloats(model, s.output, c.width, c.where + " output");
      if (!times.ok()) {
        c.keys_status = times.status();
      } else if (!values.ok()) {
        c.keys_status = values.status();
      } else {
        c.times = std::move(times).value();
        c.values = std::move(values).value();
      }
    }
  }
  return out;
}

}  // namespace geomocap::exporters

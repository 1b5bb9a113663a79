// Loading glTF files someone handed us: external files stay inside the file's folder, and an
// accessor's offsets and count cannot wrap its bounds check around (both found while fuzzing
// the reader, tests/fuzz/fuzz_gltf.cc).
#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gltf/gltf_accessor.h"  // private to export_gltf
#include "geomocap/exporters/gltf_keys.h"
#include "geomocap/exporters/gltf_reader.h"
#include "support/test_paths.h"

namespace geomocap::exporters {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& p) {
  // By size, not through istreambuf_iterator (GCC 12 warns falsely of a null dereference there).
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  std::string s(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

// The fuzz seed with its embedded buffer replaced by `uri`, written into `dir`.
fs::path SeedWithBufferUri(const fs::path& dir, const std::string& uri) {
  std::string text = ReadText(test::SourceDir() / "tests/fuzz/corpus/gltf/skin_embedded.gltf");
  const size_t at = text.find("\"uri\":\"data:");
  EXPECT_NE(at, std::string::npos);
  const size_t end = text.find('"', at + 7);
  text.replace(at, end + 1 - at, "\"uri\":\"" + uri + "\"");
  const fs::path path = dir / "avatar.gltf";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The seed's buffer as a file, for the external-buffer variants.
void WriteSeedBuffer(const fs::path& path) {
  tinygltf::Model model;
  ASSERT_TRUE(LoadGltfFile(test::SourceDir() / "tests/fuzz/corpus/gltf/skin_embedded.gltf", {}, &model).ok());
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(model.buffers[0].data.data()), static_cast<std::streamsize>(model.buffers[0].data.size()));
}

TEST(GltfLoad, ExternalBufferInTheFilesFolderReads) {
  const fs::path dir = test::MakeTempDir("gltf_load_inside");
  WriteSeedBuffer(dir / "bin" / "avatar.bin");
  auto read = ReadGltfClip(SeedWithBufferUri(dir, "bin/avatar.bin"));
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->clip.skeleton.joints.size(), 3u);
  fs::remove_all(dir);
}

TEST(GltfLoad, BufferOutsideTheFilesFolderIsRefused) {
  const fs::path dir = test::MakeTempDir("gltf_load_outside");
  WriteSeedBuffer(dir / "secret.bin");  // beside the folder the glTF is in
  fs::create_directories(dir / "avatar");
  for (const std::string& uri : {std::string("../secret.bin"), std::string("sub/../../secret.bin")}) {
    auto read = ReadGltfClip(SeedWithBufferUri(dir / "avatar", uri));
    ASSERT_FALSE(read.ok()) << uri;
    EXPECT_NE(read.status().message().find("outside its folder"), std::string::npos) << read.status().message();
    EXPECT_NE(read.status().message().find("avatar.gltf"), std::string::npos) << read.status().message();
  }
  // tinygltf joins even an absolute URI to the folder; whatever it then looks for, it must not
  // read the file.
  EXPECT_FALSE(ReadGltfClip(SeedWithBufferUri(dir / "avatar", (dir / "secret.bin").string())).ok());
  fs::remove_all(dir);
}

TEST(GltfLoad, AccessorWhoseCountWrapsTheBoundIsRefused) {
  tinygltf::Model model;
  model.buffers.resize(1);
  model.buffers[0].data.resize(64);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteLength = 64;
  model.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = TINYGLTF_TYPE_SCALAR;
  // (count - 1) * 4 + 4 wraps to 0 in 64 bits.
  a.count = (std::numeric_limits<size_t>::max() / 4) + 1;
  model.accessors.push_back(a);
  auto values = ReadAccessorFloats(model, 0, 1, "test");
  ASSERT_FALSE(values.ok());
  EXPECT_NE(values.status().message().find("runs past its buffer"), std::string::npos);

  // An offset past the view's end, and a view past its buffer.
  model.accessors[0].count = 1;
  model.accessors[0].byteOffset = std::numeric_limits<size_t>::max() - 2;
  EXPECT_FALSE(ReadAccessorFloats(model, 0, 1, "test").ok());
  model.accessors[0].byteOffset = 0;
  model.bufferViews[0].byteOffset = 8;
  EXPECT_FALSE(ReadAccessorFloats(model, 0, 1, "test").ok());
  model.bufferViews[0].byteOffset = 0;
  auto one = ReadAccessorFloats(model, 0, 1, "test");
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->size(), 1u);
}

// The checker's plain view of a file: the seed's one animation ("bend": a rotation channel on
// Spine and a translation on Hips, two samplers), its keys as stored, each channel named for messages.
TEST(GltfKeys, ReadsChannelsSamplersAndKeysAsStored) {
  const fs::path seed = test::SourceDir() / "tests/fuzz/corpus/gltf/skin_embedded.gltf";
  auto keys = ReadGltfKeys(ReadText(seed), seed.string(), seed.parent_path());
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  EXPECT_EQ(keys->node_names, (std::vector<std::string>{"Armature", "Hips", "Spine", "Head"}));
  EXPECT_EQ(keys->skins, 1);
  ASSERT_EQ(keys->animations.size(), 1u);
  const GltfAnimationKeys& a = keys->animations[0];
  EXPECT_EQ(a.name, "bend");
  EXPECT_EQ(a.samplers, 2);
  ASSERT_EQ(a.channels.size(), 2u);
  const GltfChannelKeys& c = a.channels[0];
  EXPECT_EQ(c.where, "animation 0 'bend' channel 0 ('Spine' rotation)");
  EXPECT_EQ(c.target_node, 2);
  EXPECT_EQ(c.width, 4);
  ASSERT_TRUE(c.keys_status.ok()) << c.keys_status.message();
  ASSERT_FALSE(c.times.empty());
  EXPECT_EQ(c.values.size(), 4 * c.times.size());
  EXPECT_TRUE(std::is_sorted(c.times.begin(), c.times.end()));
}

TEST(GltfKeys, AChannelsBadAccessorIsItsOwnStatusNotTheFiles) {
  const fs::path seed = test::SourceDir() / "tests/fuzz/corpus/gltf/skin_embedded.gltf";
  std::string text = ReadText(seed);
  // The first sampler's input pointed at an accessor that does not exist.
  const size_t at = text.find("\"input\"");
  ASSERT_NE(at, std::string::npos);
  const size_t colon = text.find(':', at), end = text.find_first_of(",}", colon);
  text.replace(colon + 1, end - colon - 1, "99");
  auto keys = ReadGltfKeys(text, "bad.gltf", seed.parent_path());
  ASSERT_TRUE(keys.ok()) << keys.status().message();
  const GltfChannelKeys& c = keys->animations.at(0).channels.at(0);
  EXPECT_EQ(c.keys_status.code(), StatusCode::kDataError);
  EXPECT_NE(c.keys_status.message().find("channel 0 ('Spine' rotation) input: no accessor 99"), std::string::npos) << c.keys_status.message();
  EXPECT_TRUE(c.times.empty());
}

}  // namespace
}  // namespace geomocap::exporters

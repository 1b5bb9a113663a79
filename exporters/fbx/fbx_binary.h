// The binary FBX container (version 7400): a tree of named records, each with typed properties
// and nested records. Private to the FBX writer.
//
// A file is the 23-byte magic "Kaydara FBX Binary  \0\x1a\0", the version (uint32), the top-level
// records, a 13-byte null record, and a footer. A record is
//   uint32 end offset (absolute), uint32 property count, uint32 property bytes, uint8 name
//   length, the name, the properties, the nested records and, when there are nested records
//   (or no properties at all), a 13-byte null record closing them.
// A property is a type code and its little-endian value: 'C' bool (1 byte), 'Y' int16,
// 'I' int32, 'L' int64, 'F' float, 'D' double, 'S' string and 'R' raw bytes (uint32 length,
// then the bytes), and arrays 'i' 'l' 'f' 'd' 'b' (uint32 count, uint32 encoding 0 = raw,
// uint32 byte length, the values). Arrays are written raw (uncompressed), which every reader
// accepts.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace geomocap::exporters::fbx {

class Record {
 public:
  explicit Record(std::string name) : name_(std::move(name)) {}

  Record& Bool(bool v);
  Record& Int32(std::int32_t v);
  Record& Int64(std::int64_t v);
  Record& Double(double v);
  Record& String(std::string_view v);  // 'S'; may hold "\0\1" (FBX's name/class separator)
  Record& Raw(std::string_view v);     // 'R'
  Record& Int32s(std::span<const std::int32_t> v);
  Record& Int64s(std::span<const std::int64_t> v);
  Record& Floats(std::span<const float> v);
  Record& Doubles(std::span<const double> v);

  // A nested record, appended and returned for filling (the reference stays valid).
  Record& Add(std::string name);
  // The same, placed before the first nested record named `before` (at the end without one).
  Record& AddBefore(const std::string& before, std::string name);
  // Records of this name always close with a null record (AnimationStack and AnimationLayer:
  // readers expect it even without nested records).
  void AlwaysClose() { always_close_ = true; }

  const std::string& name() const { return name_; }

 private:
  friend class Writer;
  friend void AppendFile(const Record& root, std::uint32_t version, std::string* out);
  std::string name_;
  std::string properties_;  // encoded
  std::uint32_t property_count_ = 0;
  std::vector<std::unique_ptr<Record>> children_;
  bool always_close_ = false;
};

// Appends the whole file: header, `root`'s nested records (the file's top level), the null
// record and the footer. `root`'s own name and properties are not written.
void AppendFile(const Record& root, std::uint32_t version, std::string* out);

}  // namespace geomocap::exporters::fbx

#include "fbx_binary.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace geomocap::exporters::fbx {
namespace {

constexpr size_t kNullRecord = 13;  // 3 uint32 and a uint8, all zero (7400: 32-bit offsets)

template <typename T>
void PutLittle(T v, std::string* out) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  // Every platform we build on is little-endian, as the format is; a big-endian one would swap here.
  static_assert(std::endian::native == std::endian::little, "FBX is little-endian");
  out->append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

template <typename T>
void PutArray(char type, std::span<const T> values, std::string* out) {
  out->push_back(type);
  PutLittle(static_cast<std::uint32_t>(values.size()), out);
  PutLittle(std::uint32_t{0}, out);  // raw
  PutLittle(static_cast<std::uint32_t>(values.size_bytes()), out);
  for (const T& v : values) PutLittle(v, out);
}

}  // namespace

Record& Record::Bool(bool v) {
  properties_.push_back('C');
  properties_.push_back(v ? 1 : 0);
  ++property_count_;
  return *this;
}
Record& Record::Int32(std::int32_t v) {
  properties_.push_back('I');
  PutLittle(v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::Int64(std::int64_t v) {
  properties_.push_back('L');
  PutLittle(v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::Double(double v) {
  properties_.push_back('D');
  PutLittle(v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::String(std::string_view v) {
  properties_.push_back('S');
  PutLittle(static_cast<std::uint32_t>(v.size()), &properties_);
  properties_.append(v);
  ++property_count_;
  return *this;
}
Record& Record::Raw(std::string_view v) {
  properties_.push_back('R');
  PutLittle(static_cast<std::uint32_t>(v.size()), &properties_);
  properties_.append(v);
  ++property_count_;
  return *this;
}
Record& Record::Int32s(std::span<const std::int32_t> v) {
  PutArray('i', v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::Int64s(std::span<const std::int64_t> v) {
  PutArray('l', v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::Floats(std::span<const float> v) {
  PutArray('f', v, &properties_);
  ++property_count_;
  return *this;
}
Record& Record::Doubles(std::span<const double> v) {
  PutArray('d', v, &properties_);
  ++property_count_;
  return *this;
}

Record& Record::Add(std::string name) {
  children_.push_back(std::make_unique<Record>(std::move(name)));
  return *children_.back();
}

Record& Record::AddBefore(const std::string& before, std::string name) {
  auto at = std::find_if(children_.begin(), children_.end(), [&](const std::unique_ptr<Record>& r) { return r->name_ == before; });
  return **children_.insert(at, std::make_unique<Record>(std::move(name)));
}

class Writer {
 public:
  explicit Writer(std::string* out) : out_(out) {}

  // The bytes `r` takes, nested records included.
  static size_t Size(const Record& r) {
    size_t size = 13 + r.name_.size() + r.properties_.size();
    for (const auto& c : r.children_) size += Size(*c);
    if (Closes(r)) size += kNullRecord;
    return size;
  }

  void Put(const Record& r) {
    const size_t end = out_->size() + Size(r);
    PutLittle(static_cast<std::uint32_t>(end), out_);
    PutLittle(r.property_count_, out_);
    PutLittle(static_cast<std::uint32_t>(r.properties_.size()), out_);
    out_->push_back(static_cast<char>(r.name_.size()));
    out_->append(r.name_);
    out_->append(r.properties_);
    for (const auto& c : r.children_) Put(*c);
    if (Closes(r)) out_->append(kNullRecord, '\0');
  }

 private:
  static bool Closes(const Record& r) { return !r.children_.empty() || r.property_count_ == 0 || r.always_close_; }
  std::string* out_;
};

void AppendFile(const Record& root, std::uint32_t version, std::string* out) {
  static constexpr char kMagic[] = "Kaydara FBX Binary  \0\x1a";  // 21 characters and the array's own '\0': 23 bytes
  out->append(kMagic, sizeof kMagic);
  PutLittle(version, out);
  Writer writer(out);
  for (const auto& r : root.children_) writer.Put(*r);
  out->append(kNullRecord, '\0');
  // The footer as the FBX SDK writes it: a 16-byte code, 4 zeros, zeros up to the next multiple
  // of 16 (16 when already there), the version, 120 zeros and a closing 16-byte code. The codes
  // go with the fixed FileId and CreationTime the writer puts in the header.
  static constexpr unsigned char kFooterCode[16] = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66,
                                                    0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
  static constexpr unsigned char kClosingCode[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e,
                                                     0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};
  out->append(reinterpret_cast<const char*>(kFooterCode), sizeof kFooterCode);
  out->append(4, '\0');
  const size_t pad = 16 - out->size() % 16;  // 1..16
  out->append(pad, '\0');
  PutLittle(version, out);
  out->append(120, '\0');
  out->append(reinterpret_cast<const char*>(kClosingCode), sizeof kClosingCode);
}

}  // namespace geomocap::exporters::fbx

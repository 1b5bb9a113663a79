#include "fbx_records.h"

#include <cmath>
#include <cstring>

namespace geomocap::exporters::test_fbx {
namespace {

class Reader {
 public:
  Reader(const std::string& bytes, bool wide) : b_(bytes), wide_(wide) {}

  template <typename T>
  bool Get(T* v) {
    if (at_ + sizeof(T) > b_.size()) return false;
    std::memcpy(v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  bool Offset(std::uint64_t* v) {
    if (wide_) return Get(v);
    std::uint32_t u = 0;
    if (!Get(&u)) return false;
    *v = u;
    return true;
  }
  bool Bytes(size_t n, std::string* out) {
    if (at_ + n > b_.size()) return false;
    out->assign(b_.data() + at_, n);
    at_ += n;
    return true;
  }
  size_t at() const { return at_; }
  void Seek(size_t at) { at_ = at; }

 private:
  const std::string& b_;
  bool wide_;
  size_t at_ = 0;
};

Status Error(const Reader& r, const std::string& what) { return DataError("FBX at byte " + std::to_string(r.at()) + ": " + what); }

template <typename T, typename Out>
bool ReadArray(Reader* r, std::vector<Out>* out) {
  std::uint32_t count = 0, encoding = 0, length = 0;
  if (!r->Get(&count) || !r->Get(&encoding) || !r->Get(&length)) return false;
  if (encoding != 0 || length != count * sizeof(T)) return false;
  out->resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    T v{};
    if (!r->Get(&v)) return false;
    (*out)[i] = static_cast<Out>(v);
  }
  return true;
}

Status ReadProperty(Reader* r, Value* v) {
  char type = 0;
  if (!r->Get(&type)) return Error(*r, "truncated property");
  bool ok = true;
  switch (type) {
    case 'C': { std::uint8_t x = 0; ok = r->Get(&x); *v = x != 0; break; }
    case 'Y': { std::int16_t x = 0; ok = r->Get(&x); *v = std::int64_t{x}; break; }
    case 'I': { std::int32_t x = 0; ok = r->Get(&x); *v = std::int64_t{x}; break; }
    case 'L': { std::int64_t x = 0; ok = r->Get(&x); *v = x; break; }
    case 'F': { float x = 0; ok = r->Get(&x); *v = double{x}; break; }
    case 'D': { double x = 0; ok = r->Get(&x); *v = x; break; }
    case 'S':
    case 'R': {
      std::uint32_t n = 0;
      std::string s;
      ok = r->Get(&n) && r->Bytes(n, &s);
      *v = s;
      break;
    }
    case 'i': { std::vector<std::int64_t> a; ok = ReadArray<std::int32_t>(r, &a); *v = a; break; }
    case 'l': { std::vector<std::int64_t> a; ok = ReadArray<std::int64_t>(r, &a); *v = a; break; }
    case 'b': { std::vector<std::int64_t> a; ok = ReadArray<std::uint8_t>(r, &a); *v = a; break; }
    case 'f': { std::vector<double> a; ok = ReadArray<float>(r, &a); *v = a; break; }
    case 'd': { std::vector<double> a; ok = ReadArray<double>(r, &a); *v = a; break; }
    default: return Error(*r, std::string("unknown property type '") + type + "'");
  }
  return ok ? Status::Ok() : Error(*r, std::string("bad property of type '") + type + "'");
}

// One record; *null when it was a null record.
Status ReadRecord(Reader* r, size_t header_bytes, Node* node, bool* null) {
  const size_t start = r->at();
  std::uint64_t end = 0, count = 0, length = 0;
  std::uint8_t name_length = 0;
  if (!r->Offset(&end) || !r->Offset(&count) || !r->Offset(&length) || !r->Get(&name_length)) return Error(*r, "truncated record");
  *null = end == 0;
  if (*null) {
    if (count != 0 || length != 0 || name_length != 0) return Error(*r, "a null record that is not all zero");
    return Status::Ok();
  }
  if (!r->Bytes(name_length, &node->name)) return Error(*r, "truncated name");
  const size_t properties = r->at();
  for (std::uint64_t i = 0; i < count; ++i) {
    Value v;
    GEOMOCAP_RETURN_IF_ERROR(ReadProperty(r, &v));
    node->properties.push_back(std::move(v));
  }
  if (r->at() - properties != length) return Error(*r, node->name + ": property bytes do not match the declared length");
  bool closed = false;
  while (r->at() < end) {
    Node child;
    bool child_null = false;
    GEOMOCAP_RETURN_IF_ERROR(ReadRecord(r, header_bytes, &child, &child_null));
    if (child_null) {
      closed = true;
      if (r->at() != end) return Error(*r, node->name + ": a null record before the record's end");
      break;
    }
    node->children.push_back(std::move(child));
  }
  if (r->at() != end) return Error(*r, node->name + " (from byte " + std::to_string(start) + "): ends past its end offset");
  if (!node->children.empty() && !closed) return Error(*r, node->name + ": nested records without a closing null record");
  return Status::Ok();
}

}  // namespace

const Node* Node::Child(const std::string& n) const {
  for (const Node& c : children) {
    if (c.name == n) return &c;
  }
  return nullptr;
}

std::vector<const Node*> Node::Children(const std::string& n) const {
  std::vector<const Node*> out;
  for (const Node& c : children) {
    if (c.name == n) out.push_back(&c);
  }
  return out;
}

const Node* Node::Property70(const std::string& p) const {
  const Node* props = Child("Properties70");
  if (props == nullptr) return nullptr;
  for (const Node& c : props->children) {
    if (c.name == "P" && !c.properties.empty() && std::get_if<std::string>(&c.properties[0]) && c.Text(0) == p) return &c;
  }
  return nullptr;
}

double Node::Number(size_t i) const {
  const Value& v = properties.at(i);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* l = std::get_if<std::int64_t>(&v)) return static_cast<double>(*l);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? 1 : 0;
  return std::nan("");
}

const std::string& Node::Text(size_t i) const { return std::get<std::string>(properties.at(i)); }

StatusOr<File> ParseFbx(const std::string& bytes) {
  static const std::string kMagic("Kaydara FBX Binary  \0\x1a\0", 23);
  if (bytes.size() < 27 || bytes.compare(0, 23, kMagic) != 0) return DataError("FBX: not a binary FBX file (no magic)");
  File file;
  std::memcpy(&file.version, bytes.data() + 23, 4);
  Reader r(bytes, file.version >= 7500);
  r.Seek(27);
  for (;;) {
    Node node;
    bool null = false;
    GEOMOCAP_RETURN_IF_ERROR(ReadRecord(&r, 27, &node, &null));
    if (null) break;
    file.root.children.push_back(std::move(node));
  }
  file.footer_bytes = bytes.size() - r.at();
  return file;
}

}  // namespace geomocap::exporters::test_fbx

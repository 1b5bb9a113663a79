#include "geomocap/exporters/fbx_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "fbx_binary.h"
#include "geomocap/core/atomic_file.h"
#include "geomocap/exporters/export_check.h"

namespace geomocap::exporters {
namespace {

using fbx::Record;

constexpr std::uint32_t kVersion = 7400;
constexpr std::int64_t kTicksPerSecond = 46186158000;  // FBX time
constexpr double kToDeg = 180 / std::numbers::pi;

// FBX's named rates (FbxTime::EMode) and their TimeMode values; anything else is 14 (custom).
constexpr std::array<std::pair<double, int>, 15> kRates = {{{120.0, 1}, {100.0, 2}, {60.0, 3}, {50.0, 4}, {48.0, 5}, {30.0, 6},
                                                             {30.0 / 1.001, 9}, {25.0, 10}, {24.0, 11}, {1000.0, 12},
                                                             {24.0 / 1.001, 13}, {96.0, 15}, {72.0, 16}, {60.0 / 1.001, 17},
                                                             {120.0 / 1.001, 18}}};
constexpr int kCustomRate = 14;

// The FileId and CreationTime that go with the footer's codes (fbx_binary.cc): the FBX SDK
// checks the three against each other.
constexpr unsigned char kFileId[16] = {0x28, 0xb3, 0x2a, 0xeb, 0xb6, 0x24, 0xcc, 0xc2, 0xbf, 0xc8, 0xb0, 0x2a, 0xa9, 0x2b, 0xfc, 0xf1};
constexpr const char* kCreationTime = "1970-01-01 10:00:00:000";

// "name\0\1Class": how FBX names an object of a class.
std::string NameClass(const std::string& name, const char* cls) { return name + std::string("\0\1", 2) + cls; }

// FBX's Euler orders (the RotationOrder enum: 0 XYZ = X applied first, about the parent's axes,
// so R = Rz Ry Rx) as ours (named by the listing order of R's factors: kZYX is Rz Ry Rx).
constexpr std::array<rig::RotationOrder, 6> kFbxOrders = {rig::RotationOrder::kZYX, rig::RotationOrder::kYZX, rig::RotationOrder::kXZY,
                                                          rig::RotationOrder::kZXY, rig::RotationOrder::kYXZ, rig::RotationOrder::kXYZ};

// Properties70 entries.
class Properties {
 public:
  explicit Properties(Record* parent) : p_(&parent->Add("Properties70")) {}
  Record& P(const std::string& name, const char* type, const char* label, const char* flags) {
    return p_->Add("P").String(name).String(type).String(label).String(flags);
  }
  void Int(const std::string& name, int v) { P(name, "int", "Integer", "").Int32(v); }
  void Enum(const std::string& name, int v) { P(name, "enum", "", "").Int32(v); }
  void Double(const std::string& name, double v) { P(name, "double", "Number", "").Double(v); }
  void Time(const std::string& name, std::int64_t v) { P(name, "KTime", "Time", "").Int64(v); }
  void String(const std::string& name, const std::string& v) { P(name, "KString", "", "").String(v); }
  void Vector(const std::string& name, const char* type, const char* label, const char* flags, const Eigen::Vector3d& v) {
    P(name, type, label, flags).Double(v.x()).Double(v.y()).Double(v.z());
  }

 private:
  Record* p_;
};

std::vector<double> Matrix(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return std::vector<double>(m.data(), m.data() + 16);  // column-major, as FBX stores them
}

std::int64_t FbxTime(int frame, double frame_time_s) { return std::llround(static_cast<double>(frame) * frame_time_s * static_cast<double>(kTicksPerSecond)); }

// The unwrapped Euler angles (by axis, radians) of `rotations` in `order`: each frame's triple
// the one nearest the previous frame's, starting near `start`.
std::vector<Eigen::Vector3d> Unwrapped(const std::vector<Eigen::Quaterniond>& rotations, rig::RotationOrder order, const Eigen::Vector3d& start) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(rotations.size());
  Eigen::Vector3d previous = start;
  for (const Eigen::Quaterniond& q : rotations) {
    previous = rig::QuaternionToEuler(q, order, previous);
    out.push_back(previous);
  }
  return out;
}

// The index into kFbxOrders whose unwrapped curves step least between consecutive keys (FBX's
// default XYZ on ties): away from its gimbal lock a joint's angles move as it moves, near it two
// of them swing fast, and a reader that takes a step of 180 degrees or more for a wrap
// (three.js's FBXLoader) would mis-play it.
int PickOrder(const std::vector<Eigen::Quaterniond>& rotations, const Eigen::Quaterniond& rest) {
  int best = 0;
  double best_step = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    const rig::RotationOrder order = kFbxOrders[static_cast<size_t>(k)];
    const std::vector<Eigen::Vector3d> angles = Unwrapped(rotations, order, rig::QuaternionToEuler(rest, order));
    double step = 0;
    for (size_t f = 1; f < angles.size(); ++f) step = std::max(step, (angles[f] - angles[f - 1]).cwiseAbs().maxCoeff());
    if (step < best_step - 1e-9) {
      best_step = step;
      best = k;
    }
  }
  return best;
}

class Document {
 public:
  Document(const rig::Clip& clip, const FbxExportOptions& options)
      : clip_(clip), options_(options), unit_(options.units_per_metre),
        skeleton_(MakeExportSkeleton(clip.skeleton, options.names, options.map, options.bone_axes)) {}

  std::string Build() {
    Record root("");
    Header(&root);
    Record& objects = root.Add("Objects");
    Record& connections = root.Add("Connections");
    Objects(&objects, &connections);
    Takes(&root);
    Definitions(&root);
    std::string out;
    fbx::AppendFile(root, kVersion, &out);
    return out;
  }

 private:
  std::int64_t NewId() { return next_id_++; }

  int& Count(const std::string& type) {
    for (auto& [t, c] : counts_) {
      if (t == type) return c;
    }
    counts_.emplace_back(type, 0);
    return counts_.back().second;
  }

  void Connect(Record* c, const char* kind, std::int64_t child, std::int64_t parent, const char* property = nullptr) {
    Record& r = c->Add("C").String(kind).Int64(child).Int64(parent);
    if (property != nullptr) r.String(property);
  }

  std::int64_t Stop() const { return FbxTime(clip_.num_frames() - 1, clip_.frame_time_s); }

  void Header(Record* top) {
    Record& ext = top->Add("FBXHeaderExtension");
    ext.Add("FBXHeaderVersion").Int32(1003);
    ext.Add("FBXVersion").Int32(static_cast<std::int32_t>(kVersion));
    ext.Add("EncryptionType").Int32(0);
    Record& stamp = ext.Add("CreationTimeStamp");
    for (auto [name, v] : {std::pair{"Version", 1000}, {"Year", 1970}, {"Month", 1}, {"Day", 1}, {"Hour", 10}, {"Minute", 0}, {"Second", 0},
                           {"Millisecond", 0}}) {
      stamp.Add(name).Int32(v);
    }
    const std::string creator = std::string("geomocap ") + GEOMOCAP_VERSION;
    ext.Add("Creator").String(creator);
    Record& info = ext.Add("SceneInfo").String(NameClass("GlobalInfo", "SceneInfo")).String("UserData");
    info.Add("Type").String("UserData");
    info.Add("Version").Int32(100);
    Record& meta = info.Add("MetaData");
    meta.Add("Version").Int32(100);
    for (const char* field : {"Title", "Subject", "Author", "Keywords", "Revision", "Comment"}) meta.Add(field).String("");
    Properties props(&info);
    props.P("DocumentUrl", "KString", "Url", "").String(options_.animation_name + ".fbx");
    props.P("SrcDocumentUrl", "KString", "Url", "").String(options_.animation_name + ".fbx");
    props.P("Original", "Compound", "", "");
    props.String("Original|ApplicationVendor", "geomocap");
    props.String("Original|ApplicationName", "geomocap");
    props.String("Original|ApplicationVersion", GEOMOCAP_VERSION);
    props.P("LastSaved", "Compound", "", "");
    props.String("LastSaved|ApplicationVendor", "geomocap");
    props.String("LastSaved|ApplicationName", "geomocap");
    props.String("LastSaved|ApplicationVersion", GEOMOCAP_VERSION);

    top->Add("FileId").Raw(std::string_view(reinterpret_cast<const char*>(kFileId), sizeof kFileId));
    top->Add("CreationTime").String(kCreationTime);
    top->Add("Creator").String(creator);

    Record& settings = top->Add("GlobalSettings");
    settings.Add("Version").Int32(1000);
    Properties gs(&settings);
    // Y up, front +Z, coordinate axis +X: the right-handed frame of our clips.
    gs.Int("UpAxis", 1);
    gs.Int("UpAxisSign", 1);
    gs.Int("FrontAxis", 2);
    gs.Int("FrontAxisSign", 1);
    gs.Int("CoordAxis", 0);
    gs.Int("CoordAxisSign", 1);
    gs.Int("OriginalUpAxis", 1);
    gs.Int("OriginalUpAxisSign", 1);
    gs.Double("UnitScaleFactor", 100 / unit_);  // centimetres per file unit
    gs.Double("OriginalUnitScaleFactor", 100 / unit_);
    gs.Vector("AmbientColor", "ColorRGB", "Color", "", Eigen::Vector3d::Zero());
    gs.String("DefaultCamera", "Producer Perspective");
    gs.Enum("TimeMode", FbxTimeMode(clip_.frame_rate_hz()));
    gs.Enum("TimeProtocol", 2);
    gs.Enum("SnapOnFrameMode", 0);
    gs.Time("TimeSpanStart", 0);
    gs.Time("TimeSpanStop", Stop());
    gs.Double("CustomFrameRate", clip_.frame_rate_hz());

    Record& docs = top->Add("Documents");
    docs.Add("Count").Int32(1);
    Record& doc = docs.Add("Document").Int64(NewId()).String("Scene").String("Scene");
    Properties dp(&doc);
    dp.P("SourceObject", "object", "", "");
    dp.String("ActiveAnimStackName", options_.animation_name);
    doc.Add("RootNode").Int64(0);
    top->Add("References");
  }

  Record& Model(Record* objects, std::int64_t id, const std::string& name, const char* type, const Eigen::Vector3d& t,
                const Eigen::Vector3d& r_deg, int order) {
    Record& m = objects->Add("Model").Int64(id).String(NameClass(name, "Model")).String(type);
    m.Add("Version").Int32(232);
    Properties p(&m);
    if (order != 0) {
      // The FBX SDK (and Blender's importer) honour RotationOrder only with RotationActive set.
      p.P("RotationActive", "bool", "", "").Int32(1);
      p.Enum("RotationOrder", order);
    }
    p.Enum("InheritType", 1);  // RSrs: the parent's scale does not shear the child
    p.Int("DefaultAttributeIndex", 0);
    p.Vector("Lcl Translation", "Lcl Translation", "", "A", t);
    p.Vector("Lcl Rotation", "Lcl Rotation", "", "A", r_deg);
    p.Vector("Lcl Scaling", "Lcl Scaling", "", "A", Eigen::Vector3d::Ones());
    m.Add("MultiLayer").Int32(0);
    m.Add("MultiTake").Int32(0);
    m.Add("Shading").Bool(true);
    m.Add("Culling").String("CullingOff");
    ++Count("Model");
    return m;
  }

  // The per-frame values of joint j: file rotations (sign-continuous) and translations.
  struct Track {
    std::vector<Eigen::Quaterniond> rotations;
    std::vector<Eigen::Vector3d> translations;  // empty: not animated
  };

  Track MakeTrack(int j, bool per_joint) const {
    Track t;
    const size_t frames = clip_.poses.size();
    t.rotations.reserve(frames);
    for (size_t f = 0; f < frames; ++f) {
      Eigen::Quaterniond q = skeleton_.FileRotation(j, clip_.poses[f].local_rotations[static_cast<size_t>(j)].normalized());
      if (f > 0 && t.rotations.back().dot(q) < 0) q.coeffs() = -q.coeffs();
      t.rotations.push_back(q);
    }
    const rig::Joint& joint = clip_.skeleton.joints[static_cast<size_t>(j)];
    if (j == 0 || per_joint) {
      t.translations.reserve(frames);
      for (const rig::Pose& pose : clip_.poses) {
        const Eigen::Vector3d local = j == 0 ? pose.root_translation
                                             : (pose.local_translations.empty() ? joint.rest_offset : pose.local_translations[static_cast<size_t>(j)]);
        t.translations.push_back(unit_ * skeleton_.FileTranslation(j, local));
      }
    }
    return t;
  }

  // A curve node (T or R) on `model`'s `property` with three curves of per-frame values.
  void CurveNode(Record* objects, Record* connections, std::int64_t layer, std::int64_t model, const char* short_name,
                 const char* property, const std::array<std::vector<float>, 3>& values, const Eigen::Vector3d& rest) {
    const std::int64_t node = NewId();
    Record& cn = objects->Add("AnimationCurveNode").Int64(node).String(NameClass(short_name, "AnimCurveNode")).String("");
    Properties p(&cn);
    static constexpr const char* kAxes[3] = {"d|X", "d|Y", "d|Z"};
    for (int a = 0; a < 3; ++a) p.P(kAxes[a], "Number", "", "A").Double(rest[a]);
    ++Count("AnimationCurveNode");
    Connect(connections, "OO", node, layer);
    Connect(connections, "OP", node, model, property);
    for (int a = 0; a < 3; ++a) {
      const std::int64_t curve = NewId();
      Record& c = objects->Add("AnimationCurve").Int64(curve).String(NameClass("", "AnimCurve")).String("");
      c.Add("Default").Double(values[static_cast<size_t>(a)].front());
      c.Add("KeyVer").Int32(4008);
      c.Add("KeyTime").Int64s(times_);
      c.Add("KeyValueFloat").Floats(values[static_cast<size_t>(a)]);
      // One attribute for every key: linear interpolation (0x4, as glTF's LINEAR and our
      // samplers), with the tangent-mode bits and data words other FBX writers (Blender's)
      // give their keys; readers use neither for linear keys.
      const std::int32_t flags[1] = {(1 << 2) | (1 << 8) | (1 << 13) | (1 << 14)};
      c.Add("KeyAttrFlags").Int32s(flags);
      float third = 0;
      const std::uint32_t third_bits = 0x0f3f0f3fu;
      std::memcpy(&third, &third_bits, sizeof third);
      const float data[4] = {0, 0, third, 0};
      c.Add("KeyAttrDataFloat").Floats(data);
      const std::int32_t refs[1] = {static_cast<std::int32_t>(times_.size())};
      c.Add("KeyAttrRefCount").Int32s(refs);
      ++Count("AnimationCurve");
      Connect(connections, "OP", curve, node, kAxes[a]);
    }
  }

  void Objects(Record* objects, Record* connections) {
    const int n = skeleton_.size();
    const size_t clip_joints = clip_.skeleton.joints.size();
    const bool per_joint = std::any_of(clip_.poses.begin(), clip_.poses.end(), [](const rig::Pose& p) { return !p.local_translations.empty(); });
    times_.resize(clip_.poses.size());
    for (size_t f = 0; f < times_.size(); ++f) times_[f] = FbxTime(static_cast<int>(f), clip_.frame_time_s);

    // Joints: LimbNode models and their attributes, in the skeleton's order (parents first).
    std::vector<Track> tracks(clip_joints);
    std::vector<int> orders(static_cast<size_t>(n), 0);
    for (size_t j = 0; j < clip_joints; ++j) {
      tracks[j] = MakeTrack(static_cast<int>(j), per_joint);
      orders[j] = PickOrder(tracks[j].rotations, skeleton_.RestRotation(static_cast<int>(j)));
    }
    std::vector<std::int64_t> ids(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const ExportJoint& e = skeleton_.joints[static_cast<size_t>(j)];
      ids[static_cast<size_t>(j)] = NewId();
      const rig::RotationOrder order = kFbxOrders[static_cast<size_t>(orders[static_cast<size_t>(j)])];
      const Eigen::Vector3d rest_deg = kToDeg * rig::QuaternionToEuler(skeleton_.RestRotation(j), order);
      Model(objects, ids[static_cast<size_t>(j)], e.name, "LimbNode", unit_ * skeleton_.RestTranslation(j), rest_deg,
            orders[static_cast<size_t>(j)]);
      const std::int64_t attribute = NewId();
      Record& a = objects->Add("NodeAttribute").Int64(attribute).String(NameClass(e.name, "NodeAttribute")).String("LimbNode");
      a.Add("TypeFlags").String("Skeleton");
      Properties(&a).Double("Size", 0.03 * unit_);  // the bone's display size: 3 cm
      ++Count("NodeAttribute");
      Connect(connections, "OO", attribute, ids[static_cast<size_t>(j)]);
      Connect(connections, "OO", ids[static_cast<size_t>(j)], e.parent < 0 ? 0 : ids[static_cast<size_t>(e.parent)]);
    }

    if (options_.body_mesh) Body(objects, connections, ids);

    // The animation: one stack, one layer, a rotation curve node per joint, translations where
    // they move.
    const std::int64_t stack = NewId();
    Record& s = objects->Add("AnimationStack").Int64(stack).String(NameClass(options_.animation_name, "AnimStack")).String("");
    s.AlwaysClose();
    Properties sp(&s);
    sp.Time("LocalStart", 0);
    sp.Time("LocalStop", Stop());
    sp.Time("ReferenceStart", 0);
    sp.Time("ReferenceStop", Stop());
    ++Count("AnimationStack");
    const std::int64_t layer = NewId();
    objects->Add("AnimationLayer").Int64(layer).String(NameClass("BaseLayer", "AnimLayer")).String("").AlwaysClose();
    ++Count("AnimationLayer");
    Connect(connections, "OO", layer, stack);
    for (size_t j = 0; j < clip_joints; ++j) {
      const int order_index = orders[j];
      const rig::RotationOrder order = kFbxOrders[static_cast<size_t>(order_index)];
      std::array<std::vector<float>, 3> r;
      const Eigen::Vector3d rest = rig::QuaternionToEuler(skeleton_.RestRotation(static_cast<int>(j)), order);
      for (const Eigen::Vector3d& e : Unwrapped(tracks[j].rotations, order, rest)) {
        for (int a = 0; a < 3; ++a) r[static_cast<size_t>(a)].push_back(static_cast<float>(kToDeg * e[a]));
      }
      const Eigen::Vector3d rest_deg = kToDeg * rest;
      CurveNode(objects, connections, layer, ids[j], "R", "Lcl Rotation", r, rest_deg);
      if (!tracks[j].translations.empty()) {
        std::array<std::vector<float>, 3> t;
        for (const Eigen::Vector3d& v : tracks[j].translations) {
          for (int a = 0; a < 3; ++a) t[static_cast<size_t>(a)].push_back(static_cast<float>(v[a]));
        }
        CurveNode(objects, connections, layer, ids[j], "T", "Lcl Translation", t, unit_ * skeleton_.RestTranslation(static_cast<int>(j)));
      }
    }
  }

  void Body(Record* objects, Record* connections, const std::vector<std::int64_t>& joint_ids) {
    const BodyMesh body = MakeCapsuleBody(clip_.skeleton, options_.map, options_.mesh);
    if (body.positions.empty()) return;
    const std::int64_t model = NewId();
    Model(objects, model, "body", "Mesh", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0);
    Connect(connections, "OO", model, 0);

    const std::int64_t geometry = NewId();
    Record& g = objects->Add("Geometry").Int64(geometry).String(NameClass("body", "Geometry")).String("Mesh");
    std::vector<double> vertices, normals;
    vertices.reserve(3 * body.positions.size());
    normals.reserve(3 * body.normals.size());
    for (size_t v = 0; v < body.positions.size(); ++v) {
      for (int a = 0; a < 3; ++a) {
        vertices.push_back(unit_ * static_cast<double>(body.positions[v][a]));
        normals.push_back(static_cast<double>(body.normals[v][a]));
      }
    }
    std::vector<std::int32_t> polygons;
    polygons.reserve(body.indices.size());
    for (size_t k = 0; k < body.indices.size(); ++k) {
      const auto index = static_cast<std::int32_t>(body.indices[k]);
      polygons.push_back(k % 3 == 2 ? -index - 1 : index);  // a polygon's last index is stored as ~index
    }
    g.Add("Vertices").Doubles(vertices);
    g.Add("PolygonVertexIndex").Int32s(polygons);
    g.Add("GeometryVersion").Int32(124);
    Record& ln = g.Add("LayerElementNormal").Int32(0);
    ln.Add("Version").Int32(101);
    ln.Add("Name").String("");
    ln.Add("MappingInformationType").String("ByVertice");
    ln.Add("ReferenceInformationType").String("Direct");
    ln.Add("Normals").Doubles(normals);
    Record& lm = g.Add("LayerElementMaterial").Int32(0);
    lm.Add("Version").Int32(101);
    lm.Add("Name").String("");
    lm.Add("MappingInformationType").String("AllSame");
    lm.Add("ReferenceInformationType").String("IndexToDirect");
    const std::int32_t material_index[1] = {0};
    lm.Add("Materials").Int32s(material_index);
    Record& layer = g.Add("Layer").Int32(0);
    layer.Add("Version").Int32(100);
    for (const char* type : {"LayerElementNormal", "LayerElementMaterial"}) {
      Record& le = layer.Add("LayerElement");
      le.Add("Type").String(type);
      le.Add("TypedIndex").Int32(0);
    }
    ++Count("Geometry");
    Connect(connections, "OO", geometry, model);

    const std::int64_t material = NewId();
    Record& mat = objects->Add("Material").Int64(material).String(NameClass("body", "Material")).String("");
    mat.Add("Version").Int32(102);
    mat.Add("ShadingModel").String("Phong");
    mat.Add("MultiLayer").Int32(0);
    Properties mp(&mat);
    mp.Vector("DiffuseColor", "Color", "", "A", Eigen::Vector3d(0.80, 0.62, 0.50));
    mp.P("DiffuseFactor", "Number", "", "A").Double(1.0);
    mp.Vector("SpecularColor", "Color", "", "A", Eigen::Vector3d::Constant(0.2));
    mp.P("SpecularFactor", "Number", "", "A").Double(0.2);
    mp.P("Shininess", "Number", "", "A").Double(20.0);
    ++Count("Material");
    Connect(connections, "OO", material, model);

    // Skin: a cluster per joint that carries weight; bind matrices from the rest pose.
    const std::int64_t skin = NewId();
    Record& sk = objects->Add("Deformer").Int64(skin).String(NameClass("skeleton", "Deformer")).String("Skin");
    sk.Add("Version").Int32(101);
    sk.Add("Link_DeformAcuracy").Double(50.0);
    ++Count("Deformer");
    Connect(connections, "OO", skin, geometry);
    std::vector<std::vector<std::int32_t>> indexes(joint_ids.size());
    std::vector<std::vector<double>> weights(joint_ids.size());
    for (size_t v = 0; v < body.positions.size(); ++v) {
      for (size_t k = 0; k < 4; ++k) {
        if (body.weights[v][k] <= 0) continue;
        indexes[body.joints[v][k]].push_back(static_cast<std::int32_t>(v));
        weights[body.joints[v][k]].push_back(static_cast<double>(body.weights[v][k]));
      }
    }
    for (size_t j = 0; j < joint_ids.size(); ++j) {
      if (indexes[j].empty()) continue;
      const ExportJoint& e = skeleton_.joints[j];
      const std::int64_t cluster = NewId();
      Record& c = objects->Add("Deformer").Int64(cluster).String(NameClass(e.name, "SubDeformer")).String("Cluster");
      c.Add("Version").Int32(100);
      c.Add("UserData").String("").String("");
      c.Add("Indexes").Int32s(indexes[j]);
      c.Add("Weights").Doubles(weights[j]);
      // Transform: the mesh in the bone's bind frame (the mesh's own frame is the world's);
      // TransformLink: the bone's bind frame in the world.
      const Eigen::Vector3d t = unit_ * e.rest_world;
      c.Add("Transform").Doubles(Matrix(e.frame.conjugate(), -(e.frame.conjugate() * t)));
      c.Add("TransformLink").Doubles(Matrix(e.frame, t));
      ++Count("Deformer");
      Connect(connections, "OO", cluster, skin);
      Connect(connections, "OO", joint_ids[j], cluster);
    }
    // The bind pose: the mesh and every joint, world matrices.
    const std::int64_t pose = NewId();
    Record& bp = objects->Add("Pose").Int64(pose).String(NameClass("body", "Pose")).String("BindPose");
    bp.Add("Type").String("BindPose");
    bp.Add("Version").Int32(100);
    bp.Add("NbPoseNodes").Int32(static_cast<std::int32_t>(joint_ids.size() + 1));
    Record& mesh_node = bp.Add("PoseNode");
    mesh_node.Add("Node").Int64(model);
    mesh_node.Add("Matrix").Doubles(Matrix(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()));
    for (size_t j = 0; j < joint_ids.size(); ++j) {
      Record& node = bp.Add("PoseNode");
      node.Add("Node").Int64(joint_ids[j]);
      node.Add("Matrix").Doubles(Matrix(skeleton_.joints[j].frame, unit_ * skeleton_.joints[j].rest_world));
    }
    ++Count("Pose");
  }

  void Takes(Record* top) {
    Record& takes = top->Add("Takes");
    takes.Add("Current").String(options_.animation_name);
    Record& take = takes.Add("Take").String(options_.animation_name);
    take.Add("FileName").String(options_.animation_name + ".tak");
    take.Add("LocalTime").Int64(0).Int64(Stop());
    take.Add("ReferenceTime").Int64(0).Int64(Stop());
  }

  // Definitions: how many objects of each type, before Objects (readers resolve an object's
  // type before the objects).
  void Definitions(Record* top) {
    Record& defs = top->AddBefore("Objects", "Definitions");
    defs.Add("Version").Int32(100);
    int total = 1;
    for (const auto& [type, count] : counts_) total += count;
    defs.Add("Count").Int32(total);
    defs.Add("ObjectType").String("GlobalSettings").Add("Count").Int32(1);
    for (const auto& [type, count] : counts_) defs.Add("ObjectType").String(type).Add("Count").Int32(count);
  }

  const rig::Clip& clip_;
  const FbxExportOptions& options_;
  const double unit_;
  const ExportSkeleton skeleton_;
  std::vector<std::int64_t> times_;
  std::vector<std::pair<std::string, int>> counts_;  // objects of each type, in order of first use
  std::int64_t next_id_ = 1000000;
};

}  // namespace

int FbxTimeMode(double frame_rate_hz) {
  for (const auto& [rate, mode] : kRates) {
    if (std::abs(frame_rate_hz - rate) < 1e-6 * rate) return mode;
  }
  return kCustomRate;
}

StatusOr<std::string> FormatFbx(const rig::Clip& clip, const FbxExportOptions& options) {
  if (Status s = clip.Validate(); !s.ok()) return InvalidArgumentError("FBX export: " + s.message());
  if (clip.poses.empty()) return InvalidArgumentError("FBX export: the clip has no frames");
  if (!(options.units_per_metre > 0) || !std::isfinite(options.units_per_metre)) {
    return InvalidArgumentError("FBX export: the unit must be a positive number of units per metre");
  }
  if (clip.skeleton.joints.size() > 0x7fffffffu / 2) return InvalidArgumentError("FBX export: too many joints");
  // Animation curves hold floats: every value finite once in the file's unit and stored so.
  GEOMOCAP_RETURN_IF_ERROR(CheckClipForExport(clip, "FBX", options.units_per_metre, StoredAs::kFloat));
  return Document(clip, options).Build();
}

Status WriteFbx(const std::filesystem::path& path, const rig::Clip& clip, const FbxExportOptions& options) {
  GEOMOCAP_ASSIGN_OR_RETURN(const std::string bytes, FormatFbx(clip, options));
  return WriteFileAtomically(path, bytes).WithContext("FBX export: ");
}

}  // namespace geomocap::exporters

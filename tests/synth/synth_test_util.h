// Hand-posed vitruvian subjects for the synth tests: load the rig, set a few joints by Euler
// angles, and render one view in memory.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "geomocap/rig/kinematics.h"
#include "geomocap/rig/rig_json.h"
#include "geomocap/synth/body.h"
#include "geomocap/synth/camera.h"
#include "geomocap/synth/motions.h"
#include "geomocap/synth/render.h"
#include "geomocap/synth/sequence.h"
#include "support/test_paths.h"

namespace geomocap::synth::test {

inline rig::RigDefinition Vitruvian() {
  auto rig = rig::LoadRigJson(geomocap::test::SourceDir() / "rigs" / "vitruvian.json");
  EXPECT_TRUE(rig.ok()) << rig.status().ToString();
  return *rig;
}

inline rig::BoneMap VitruvianMap() {
  auto map = rig::LoadBoneMapJson(geomocap::test::SourceDir() / "rigs" / "maps" / "vitruvian.json");
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return *map;
}

// Joint name -> Euler angles in degrees (x, y, z about the joint's axes, its rotation order).
using Angles = std::map<std::string, Eigen::Vector3d>;

// A one-frame clip of the vitruvian rig in the given pose (T-pose for no angles).
inline PreparedMotion Posed(const Angles& angles, double height_m = 1.75, double limb_factor = 1.0) {
  const rig::RigDefinition r = Vitruvian();
  rig::Clip clip;
  clip.skeleton = r.skeleton;
  rig::Pose pose = rig::RestPose(r.skeleton);
  for (const auto& [name, a] : angles) {
    const int j = r.skeleton.FindJoint(name);
    EXPECT_GE(j, 0) << name;
    pose.local_rotations[static_cast<size_t>(j)] =
        rig::EulerToQuaternion(a * (3.14159265358979323846 / 180), r.skeleton.joints[static_cast<size_t>(j)].rotation_order);
  }
  clip.poses.push_back(pose);
  PrepareOptions o;
  o.height_m = height_m;
  o.facing = Facing::kFileAxes;
  o.limb_length_factor = limb_factor;
  auto prepared = PrepareMotion(clip, VitruvianMap(), o);
  EXPECT_TRUE(prepared.ok()) << prepared.status().ToString();
  return *prepared;
}

struct Rendered {
  Camera camera;
  std::vector<Primitive2D> projected;
  cv::Mat mask, regions;
  FrameTruth truth;
  SubjectFrame subject;
  double body_height_px = 0;  // the standing height projected at the hips' depth
};

// `margin` is the visibility margin as a share of the standing height in the image, as
// SequenceOptions::visibility_margin.
inline Rendered RenderOne(const PreparedMotion& motion, const ViewOptions& view, const CameraOptions& camera = {},
                          const BodyOptions& body = {}, double margin = kDefaultVisibilityMargin) {
  Rendered r;
  SubjectContext ctx;
  SubjectAt(motion, 0.0, &ctx, &r.subject);
  std::vector<std::vector<Primitive>> frames(1);
  BuildBody(r.subject.roles, body, &frames[0]);
  const ViewRig rig = FrameView(camera, view, body.height_m, frames);
  r.camera = CameraAt(rig, 0, 1);
  ProjectBody(frames[0], r.camera, &r.projected);
  RasteriseMask(r.projected, r.camera.image_size, 0, &r.mask);
  TruthContext tctx;
  const Eigen::Vector3d& hips = r.subject.roles[static_cast<size_t>(rig::BoneRole::kHips)];
  r.body_height_px = r.camera.ProjectLength(body.height_m, r.camera.ToCamera(hips).z());
  ComputeRegionsAndVisibility(r.projected, r.mask, margin * r.body_height_px, &tctx, &r.regions, &r.truth);
  return r;
}

inline const ViewOptions kFront{"front", 0, 0};
inline const ViewOptions kSide{"side", 90, 0};

inline size_t L(Label l) { return static_cast<size_t>(l); }

}  // namespace geomocap::synth::test

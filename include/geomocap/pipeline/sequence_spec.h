// Benchmark sequences as data: a JSON (or CSV) manifest says what to render, so that a
// researcher's batch is a folder of small files (bench/sequences/*.json) rather than a script.
//
// JSON: one object per sequence, or an array of them, or {"sequences": [...]}. Keys (all
// optional but `name`, and one of `motion` / `bvh`):
//   name        [A-Za-z0-9_.-]+, the output folder's name
//   motion      a procedural motion (dodge, ballet, wave, jumping_jacks, walk, wheelchair)
//   bvh, map    a BVH clip and its bone map (rigs/maps/*.json); relative paths are resolved
//               against the manifest's folder
//   views       "front" | "side" | "both"                        default "front"
//   size        [width, height] pixels                           default [320, 240]
//   projection  "pinhole" | "orthographic"                       default "pinhole"
//   fps         output frame rate, Hz                            default 30
//   frames      frame count (0 = the whole motion)               default 0
//   max_frames  cap after that (0 = none)                        default 0
//   seed        variation and noise seed                         default 0
//   start_frame output frames skipped at the motion's start      default 0
//   visibility_margin  truth.json's protrusion margin, share of the subject's height in the
//               image (0 = the overlap rule; docs/GROUND_TRUTH.md)  default synth::kDefaultVisibilityMargin
//   body        {"shape": average|thin|broad|child, "clothing": tight|loose|skirt, "height_m": 1.75}
//   camera      {"fill": 0.8, "distance_start": 1, "distance_end": 1, "fov_y_deg": 40, "pitch_deg": 0,
//                "yaw_deg": 0 (every view turned about the subject, > 0 toward its left)}
//   noise       {"shadow": s, "blocks": s, "speckle": s, "fragment": s}, strengths in [0, 1]
//   rgb, video  booleans                                         default false
//   appearance  (needs rgb) the colour frames' look, appearance.h: {"wall", "floor",
//               "wall_objects", "floor_tile_px", "wall_texture_px", "skin", "sleeves",
//               "shirt" / "trousers" / "shoes": {"colour", "pattern", "camouflage_toward"},
//               "camouflage", "pattern_period_px", "sensor_noise", "drift": {"amplitude",
//               "period_frames", "rate_per_s", "shape", "gain_min", "gain_max", "gradient",
//               "gradient_turn_deg_per_s"}, "shadow": {"strength", "ratio", "softness_px",
//               "behind", "reach_px", "depth_px", "light_side"}, "shake_px"}; every key with its
//               range and default in bench/segmentation_hard/README.md
//   codec       (needs video) "ffv1" | "mjpg" | "h264"           default "ffv1"
//   mjpg_quality  (codec mjpg) JPEG quality 0-100                default 75
//   profile     the tracking profile (rigs/profiles/<name>.json) that `batch eval --stage track`
//               labels it with                                   default "biped_standing"
// CSV: a header naming any of the flat keys above (name, motion, bvh, map, views, width,
// height, projection, fps, frames, max_frames, seed, start_frame, visibility_margin, shape,
// clothing, height_m, shadow, blocks, speckle, fragment, rgb, video, codec, mjpg_quality, profile),
// or a nested one by its dotted path ("appearance.camouflage", "appearance.drift.rate_per_s"),
// one sequence per row.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomocap/core/status.h"
#include "geomocap/synth/sequence.h"

namespace geomocap::pipeline {

struct SequenceSpec {
  std::string name;
  synth::SequenceOptions options;
  std::string profile = "biped_standing";  // tracking profile name (rigs/profiles)
  std::filesystem::path manifest;  // where it was declared, for messages
};

// Reads every manifest named (files, directories of *.json / *.csv, or glob patterns), in
// order. Errors name the manifest and the field ("bench/sequences/x.json: size: expected
// [width, height]"); duplicate sequence names across manifests are an error too.
StatusOr<std::vector<SequenceSpec>> LoadSequenceSpecs(const std::vector<std::string>& paths);

// The same for one manifest's text (`name` in messages, `base_dir` for relative paths).
StatusOr<std::vector<SequenceSpec>> ParseSequenceManifest(const std::string& text, const std::string& name,
                                                          const std::filesystem::path& base_dir);

}  // namespace geomocap::pipeline

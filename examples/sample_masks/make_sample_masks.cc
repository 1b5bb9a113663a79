// Draws the bundled sample mask sequence (examples/sample_masks/masks/*.png): a capsule figure
// moving through a few poses, so that the demo and the tests need no third-party silhouette.
//
//   make_sample_masks OUT_DIR [--size WxH] [--frames-per-pose N]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "geomocap/synth/stick_figure.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [--size WxH] [--frames-per-pose N]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  int width = 320, height = 240, per_pose = 6;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--size" && std::sscanf(argv[i + 1], "%dx%d", &width, &height) == 2) continue;
    if (flag == "--frames-per-pose") {
      per_pose = std::atoi(argv[i + 1]);
      continue;
    }
    std::fprintf(stderr, "unknown or malformed option '%s'\n", flag.c_str());
    return 2;
  }
  if (width < 16 || height < 16 || per_pose < 1) {
    std::fprintf(stderr, "size must be at least 16x16 and frames per pose at least 1\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  const std::vector<std::string> keys = {"stand", "star", "wave", "t_pose", "arms_up", "jump", "kick", "crouch", "stand"};
  geomocap::synth::StickFigureGeometry geometry;
  geometry.height_px = 0.85 * height;
  int frame = 0;
  for (size_t k = 0; k + 1 < keys.size(); ++k) {
    geomocap::synth::StickFigurePose a, b;
    geomocap::synth::NamedStickFigurePose(keys[k], &a);
    geomocap::synth::NamedStickFigurePose(keys[k + 1], &b);
    for (int f = 0; f < per_pose; ++f, ++frame) {
      const double t = static_cast<double>(f) / per_pose;
      // The figure drifts sideways a little so that the sequence is not static.
      geometry.pelvis = cv::Point2d(width * (0.42 + 0.16 * frame / (per_pose * 8.0)), 0.5 * height);
      if (keys[k + 1] == "crouch") geometry.pelvis.y += 0.08 * height * t;
      if (keys[k] == "crouch") geometry.pelvis.y += 0.08 * height * (1 - t);
      cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
      geomocap::synth::DrawStickFigure(geomocap::synth::Blend(a, b, t), geometry, &mask);
      char name[32];
      std::snprintf(name, sizeof name, "mask_%03d.png", frame);
      if (!cv::imwrite((out / name).string(), mask)) {
        std::fprintf(stderr, "cannot write %s\n", (out / name).c_str());
        return 1;
      }
    }
  }
  std::printf("wrote %d masks of %dx%d to %s\n", frame, width, height, out.c_str());
  return 0;
}

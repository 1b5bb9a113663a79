// Which body part each pixel of the silhouette shows, and how it is lit, for dressing it
// (appearance.h): the shirt then follows the arms and the trousers the legs wherever they go,
// instead of a horizontal split of the silhouette, and limbs are shaded as the round things
// they are.
#pragma once

#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "geomocap/synth/body.h"
#include "geomocap/synth/camera.h"
#include "geomocap/synth/render.h"

namespace geomocap::synth {

// The part value of the hair: the head's pixels on the head top's side of a chord a little
// below the head's centre (BodyPart values are index + 1, 1..kNumBodyParts).
inline constexpr uint8_t kHairPartValue = kNumBodyParts + 1;

// Fills `parts` (created as CV_8UC1 of the camera's image size, cleared) with BodyPart index
// + 1 where that part is the nearest to the camera (kHairPartValue on the top of the head), 0
// outside the body. `body` is the frame's BuildBody output and `projected` its ProjectBody
// output through `camera` (same order). Painter's order: primitives are drawn from the
// farthest to the nearest by the depth of their nearest end sphere's surface, so a hand in
// front of the chest shows as the hand. The union of the non-zero pixels is exactly
// RasteriseMask's silhouette (the same discs and hulls are drawn).
//
// `shade` (optional, CV_8UC1 of the same size): 255 x the light a pixel receives, Lambert on
// the primitive as a cylinder (sphere) facing the camera, lit from above, front and left:
// 0.35 + 0.65 max(0, n . l); 0 outside the body. No allocation once the outputs have the size.
void RasteriseParts(std::span<const Primitive> body, std::span<const Primitive2D> projected, const Camera& camera,
                    cv::Mat* parts, cv::Mat* shade = nullptr);

}  // namespace geomocap::synth

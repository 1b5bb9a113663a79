// Tracking profile text -> label::ParseProfileJson; a profile that reads drives the Bayesian
// tracker over a few synthetic frames.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "geomocap/label/bayes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  auto profile = label::ParseProfileJson(std::string(fuzz::AsText(data, size)), "fuzz-profile.json");
  if (!profile.ok()) return 0;
  label::TrackerOptions options;
  options.profile = *profile;
  label::BayesTracker tracker(options);
  if (!tracker.Validate().ok()) return 0;
  label::BayesObservation obs;
  obs.has_silhouette = true;
  obs.measures.centre_of_gravity = {80, 60};
  obs.measures.height = 100;
  obs.measures.head_limit_y = 25;
  obs.measures.bottom_y = 110;
  obs.measures.torso_angle = 1.5707963f;
  obs.measures.torso_valid = true;
  obs.candidates = {{{80, 12}, 30, 0}, {{40, 60}, 20, 1}, {{120, 60}, 20, 2}, {{70, 110}, 25, 3}, {{90, 110}, 25, 4}};
  label::TrackedFrame out;
  for (int f = 0; f < 4; ++f) {
    obs.frame = f;
    for (Candidate& c : obs.candidates) c.position.x += static_cast<float>(f % 2 == 0 ? 1 : -1);
    tracker.Step(obs, &out);
  }
  return 0;
}

// The CSV readers: track (eval::ParseTrackCsv), candidates (io::ParseCandidatesCsv) and
// silhouette measures (io::ParseMeasuresCsv). The first byte picks the reader, the rest is the
// text; candidates that read are fed to the Bayesian tracker, which must take any values.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "geomocap/eval/track_csv.h"
#include "geomocap/io/candidates_csv.h"
#include "geomocap/io/measures_csv.h"
#include "geomocap/label/bayes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace geomocap;
  if (size == 0) return 0;
  const std::string text(fuzz::AsText(data + 1, size - 1));
  switch (data[0] % 3) {
    case 0:
      (void)eval::ParseTrackCsv(text, "fuzz-track.csv");
      break;
    case 1: {
      auto frames = io::ParseCandidatesCsv(text, "fuzz-candidates.csv");
      if (!frames.ok()) break;
      label::BayesTracker tracker{label::TrackerOptions{}};
      label::BayesObservation obs;
      label::TrackedFrame out;
      for (const FrameCandidates& f : *frames) {
        obs.frame = f.frame;
        obs.has_silhouette = true;  // a fixed silhouette: the candidates' values are what is fuzzed
        obs.measures.centre_of_gravity = {80, 60};
        obs.measures.height = 100;
        obs.measures.head_limit_y = 25;
        obs.measures.bottom_y = 110;
        obs.candidates = f.candidates;
        tracker.Step(obs, &out);
      }
      break;
    }
    default:
      (void)io::ParseMeasuresCsv(text, "fuzz-measures.csv");
      break;
  }
  return 0;
}

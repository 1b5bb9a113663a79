// Inter-image Bayesian labelling and tracking (thesis Chapter 3): every frame's crucial-point
// candidates (position, intensity) become head, hands, feet or noise, with no initial pose.
// Plain data in, plain data out: this module links no image library and is tested on numbers.
//
//   prior maps (3.3.1)   rebuilt every frame from the silhouette's CoG, height, head height
//                        limit, lowest row and torso angle (the vitruvian model): one truncated,
//                        unnormalised 2D Gaussian per class (BuildPriorMaps, PriorMaps::At)
//   tracking (3.2, 3.4)  for every class seen in the previous frame, in reliability order
//                        (head, feet, hands), the remaining candidate maximising
//                        p(z|w) p(z_t|z_t-1,w) P(w) among those passing the hard gate
//                        p(z|w) p(z_t|z_t-1,w) > delta_hard; then a second pass with the soft
//                        gate for candidates of high intensity; each class and candidate is
//                        removed once assigned (sequential classification)
//   detection (3.3)      candidates left over, with intensity >= m_a, against the classes left
//                        over: the maximum of p(z|w) P(w) (p(I|w) is one uniform density for
//                        every class, eq 3.12), noise when p(z|w) <= delta_2 (eq 3.17). The first
//                        frame, and every class not seen in the previous frame, go through it.
//
// Beyond the thesis, each switchable in TrackerOptions and measured in docs/ACCURACY.md: short
// gaps filled by holding the last position (flagged inferred), joined feet (one foot point
// labelling both feet, as thesis 2.3.3 does intra-image), left/right repair after same-class
// fusion, an intensity floor on tracking hands and feet, a lost head detected before the other
// classes are tracked, and a One Euro filter on the output trajectories.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geomocap/core/candidates.h"
#include "geomocap/core/status.h"
#include "geomocap/label/intra.h"

namespace geomocap::label {

// Thesis Omega without the noise class, in the track file's order (kExtremityNames).
inline constexpr int kNumClasses = kNumExtremities;

// One class's parameters. Lengths are fractions of the silhouette height h unless noted.
// Map coordinates (u, v): v along the torso axis towards the head, u perpendicular to it,
// positive towards the image's right (the subject's left when facing the camera, DESIGN.md).
struct ClassProfile {
  bool enabled = true;             // a disabled class is never labelled (wheelchair: no feet)
  double prior = 1.0;              // P(w), in (0, 1]
  std::array<double, 2> walk_sigma{0.05, 0.05};  // sqrt of S_a's diagonal (x, y), h per frame
  // Map centre mu_a: head, relative to the head point (the torso axis at the head height
  // limit), in (u, v); hands, relative to the CoG in (u, v); feet, relative to the CoG in image
  // axes (x right, y up), because feet stand on the floor whatever the torso does.
  std::array<double, 2> map_centre{0, 0};
  std::array<double, 2> map_sigma{0.2, 0.2};     // the map Gaussian's standard deviations
  // Truncation: hands, a disc of radius `reach` (x h) about `shoulder` (u, v from the CoG);
  // feet, `reach` x CoG_down from the CoG, below the CoG and above the lowest row (+ margin);
  // head, the "pie slice" of opening cone_deg about the torso axis, r <= CoG_up (+ margin).
  std::array<double, 2> shoulder{0, 0};
  double reach = 0;
  double cone_deg = 0;
};

struct TrackingProfile {
  std::string name;
  std::string description;
  std::array<ClassProfile, kNumClasses> classes{};  // kExtremityNames order
  // The order classes are classified in (thesis 3.2.2: head, feet, hands), kExtremityNames
  // indices; disabled classes may be listed and are skipped.
  std::array<int, kNumClasses> order{0, 3, 4, 1, 2};
  double gate_hard = 0.1;          // delta of eq 3.9, first pass
  double gate_soft = 0.005;        // second pass, for candidates of intensity >= soft_intensity
  double soft_intensity = 0.08;    // x h
  double m_a = 0.03;               // eq 3.13: detection considers intensities >= m_a x h
  double m_b = 0.5;                // upper end of the uniform intensity density, x h (eq 3.11)
  double delta_2 = 0.1;            // eq 3.17 detection threshold on p(z|w)
  double margin = 0.04;            // x h, slack of every truncation limit (pixels are discrete)

  bool IsValid(std::string* error) const;
};

// The built-in default (`biped_standing`), identical to rigs/profiles/biped_standing.json.
TrackingProfile DefaultProfile();

// Reads a profile file (rigs/profiles/*.json). Every field of every class is required; errors
// name the file and the field ("wheelchair.json: classes.left_hand.walk_sigma: expected two
// positive numbers").
StatusOr<TrackingProfile> LoadProfileJson(const std::filesystem::path& path);
StatusOr<TrackingProfile> ParseProfileJson(const std::string& text, const std::string& name);
std::string ProfileToJson(const TrackingProfile& profile);

struct BayesObservation {
  int frame = -1;
  bool has_silhouette = false;
  SilhouetteMeasures measures;
  std::vector<Candidate> candidates;
};

// The five maps of one frame, ready to evaluate at any point.
struct PriorMaps {
  bool valid = false;
  double h = 0;
  ImagePoint cog;
  double up_x = 0, up_y = -1;    // unit vector along the torso axis towards the head
  double right_x = 1, right_y = 0;  // perpendicular, towards the image's right when upright
  double cog_up = 0;             // distance from the CoG to the head point
  double cog_down = 0;           // vertical distance from the CoG to the lowest row
  double bottom_y = 0;
  std::array<ImagePoint, kNumClasses> centre{};   // mu_a in image pixels
  std::array<ClassProfile, kNumClasses> classes{};  // the profile's classes (a copy: plain data)
  double margin = 0;                                // the profile's margin

  // p(z | w): the truncated unnormalised Gaussian, in [0, 1]; 0 for a disabled class.
  double At(int cls, ImagePoint z) const;
};
PriorMaps BuildPriorMaps(const SilhouetteMeasures& m, const TrackingProfile& profile);

// p(z_t | z_t-1, w) of eq 3.4, unnormalised: exp(-d^2 / 2) with d the Mahalanobis distance
// under S_a scaled by the silhouette height h.
double RandomWalk(const ClassProfile& c, double h, ImagePoint previous, ImagePoint z);

enum class LabelState { kNone, kTracked, kDetected, kInferred };
std::string_view LabelStateName(LabelState s);

struct TrackedLabel {
  LabelState state = LabelState::kNone;
  ImagePoint position;
  float intensity = 0;
  int source = -1;             // candidate index in the observation, -1 when inferred
  double score = 0;            // the posterior (unnormalised) it won with
};

struct TrackedFrame {
  int frame = -1;
  std::array<TrackedLabel, kNumClasses> labels{};
  int noise = 0;               // candidates left as noise
  bool present(int k) const { return labels[static_cast<size_t>(k)].state != LabelState::kNone; }
};

struct OneEuroOptions {
  bool enabled = false;
  double min_cutoff_hz = 5.0;  // smoothing at rest: lower = smoother, more lag
  double beta = 0.05;          // speed coefficient (per pixel/s): higher = less lag when moving
  double d_cutoff_hz = 1.0;
};

struct TrackerOptions {
  TrackingProfile profile = DefaultProfile();
  // The tracking step follows a hand or a foot only onto candidates of intensity >= this (x h;
  // the detection step's m_a is the thesis's floor for new labels only): a hand drawn against
  // the body leaves a faint maximum (an elbow, a fold) that tracking would otherwise take.
  // 0.02 measured best of 0 / 0.02 / 0.03 / 0.05 on both benchmark suites (docs/ACCURACY.md).
  double track_min_intensity = 0.02;
  // A head lost for this many frames in a row is detected before any other class is tracked
  // (the thesis detects it after every tracking step): otherwise a hand tracked up to the head
  // takes its crucial point, and the head, left without a candidate, stays lost while the hand
  // holds it (a dance turning upside down and back: the head lost for 140 frames). Not at once:
  // hands joined above the head, briefly the silhouette's top, would take the head. 0 = never.
  int head_first_after = 5;
  // ... and only on a candidate of intensity <= this (x h): a head sticks out of the shoulders
  // by a neck and a head (about 0.1-0.2 h); raised arms stick out far more (0.2 measured better than 0.3 on the noisy views).
  double head_first_max_intensity = 0.2;
  // Hold a lost label at its last position for at most this many frames, flagged inferred
  // (0 = off, as the thesis).
  int hold_frames = 0;
  // One foot found and the other not: the found point is the joined feet (thesis 2.3.3) and
  // labels both, when the other foot's map also accepts it.
  bool joined_feet = true;
  // Left/right repair: when the swapped assignment of a pair explains both points better by the
  // prior maps alone (ratio >= swap_ratio) for swap_frames frames in a row, swap (thesis 3.5,
  // Fig. 3.20: inversions after fusion "eventually get corrected"; this makes it prompt). The
  // maps are drawn for a subject facing the camera, so off the front (a profile, a yawed
  // camera) they "repair" right labels into wrong ones: swap_ratio 6 (was 4) measured best of
  // 2 / 4 / 6 / 8 / 16 / off on the two suites' clean means, the noisy ones flat (ACCURACY.md).
  bool swap_repair = true;
  double swap_ratio = 6.0;
  int swap_frames = 3;
  OneEuroOptions smoothing;
  double fps = 30;             // for the One Euro filter

  bool IsValid(std::string* error) const;
};

// Labels a sequence frame by frame; keeps only the previous frame's labels (and, with the
// options of step 6, a few counters), so memory does not grow with the sequence.
class BayesTracker {
 public:
  explicit BayesTracker(const TrackerOptions& options);
  Status Validate() const;
  void Reset();
  // `out` is overwritten. Never fails: no silhouette, no candidate, NaN or huge values all give a
  // defined frame (no labels, or held ones).
  void Step(const BayesObservation& obs, TrackedFrame* out);
  const PriorMaps& maps() const { return maps_; }

 private:
  void Classify(const BayesObservation& obs, TrackedFrame* out);
  void RepairSwaps(TrackedFrame* out);
  void FillGaps(TrackedFrame* out);
  void Smooth(TrackedFrame* out);

  TrackerOptions options_;
  PriorMaps maps_;
  TrackedFrame previous_;      // the raw (unsmoothed) labels of the previous frame
  bool has_previous_ = false;
  std::array<int, kNumClasses> lost_for_{};
  std::array<int, 2> swap_votes_{};   // hands, feet
  int head_lost_ = 0;                 // frames in a row without a head label
  struct Euro {
    bool init = false;
    double x = 0, y = 0, dx = 0, dy = 0;
  };
  std::array<Euro, kNumClasses> euro_{};
  std::vector<uint8_t> taken_;  // per candidate, reused
  std::vector<double> map_;     // p(z|w) per candidate and class, reused
};

// The track file of DESIGN.md plus the label's state (tracked, detected, inferred), which
// eval's reader ignores.
inline constexpr char kBayesTrackCsvHeader[] = "frame,label,x,y,intensity,state";
void AppendTrackRows(const TrackedFrame& frame, std::string* out);

}  // namespace geomocap::label

#include "geomocap/label/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>

namespace geomocap::label {
namespace {

constexpr int kHead = 0, kLeftHand = 1, kRightHand = 2, kLeftFoot = 3, kRightFoot = 4;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Finite(ImagePoint p) { return std::isfinite(p.x) && std::isfinite(p.y); }
double Distance(ImagePoint a, ImagePoint b) { return std::hypot(static_cast<double>(a.x) - static_cast<double>(b.x), static_cast<double>(a.y) - static_cast<double>(b.y)); }

struct Member {
  int frame = 0;      // index into the observations
  int candidate = 0;  // index into that frame's candidates
};

struct Tracklet {
  int first = 0, last = 0;  // observation indices, inclusive
  size_t begin = 0, end = 0;  // its members in Linker::members
  double vx = 0, vy = 0;    // velocity at its end, pixels per frame
  double ux = 0, uy = 0;    // velocity at its start (over its first frames)
  int label = -1;           // the class whose path took it
};

ImagePoint At(std::span<const BayesObservation> frames, const Member& m) {
  return frames[static_cast<size_t>(m.frame)].candidates[static_cast<size_t>(m.candidate)].position;
}

// Frame-to-frame linking: every candidate ends up in exactly one tracklet.
void Link(std::span<const BayesObservation> frames, const SequenceOptions& o, std::vector<Tracklet>* tracklets,
          std::vector<Member>* members) {
  // Members are collected per tracklet while it grows, then laid out contiguously.
  std::vector<std::vector<Member>> growing;
  std::vector<int> active, next_active;  // indices into growing / tracklets
  std::vector<double> dist;
  for (size_t f = 0; f < frames.size(); ++f) {
    const BayesObservation& obs = frames[f];
    const size_t n = obs.has_silhouette ? obs.candidates.size() : 0;
    const double h = std::max(1.0, static_cast<double>(obs.measures.height));
    std::vector<int> taken_by(n, -1);
    next_active.clear();
    if (!active.empty() && n > 0) {
      // Distances from every active tracklet's prediction to every candidate.
      dist.assign(active.size() * n, kInf);
      for (size_t a = 0; a < active.size(); ++a) {
        const Tracklet& t = (*tracklets)[static_cast<size_t>(active[a])];
        const ImagePoint last = At(frames, growing[static_cast<size_t>(active[a])].back());
        const ImagePoint predicted{static_cast<float>(static_cast<double>(last.x) + t.vx), static_cast<float>(static_cast<double>(last.y) + t.vy)};
        const double gate = o.link_gate * h + o.link_speed * std::hypot(t.vx, t.vy);
        for (size_t c = 0; c < n; ++c) {
          const ImagePoint p = obs.candidates[c].position;
          if (!Finite(p)) continue;
          const double d = Distance(p, predicted);
          if (d <= gate) dist[a * n + c] = d;
        }
      }
      // Mutual nearest, and clearly so both ways.
      for (size_t a = 0; a < active.size(); ++a) {
        size_t best = n;
        double d1 = kInf, d2 = kInf;
        for (size_t c = 0; c < n; ++c) {
          const double d = dist[a * n + c];
          if (d < d1) d2 = d1, d1 = d, best = c;
          else if (d < d2) d2 = d;
        }
        if (best == n || d2 < o.ambiguity_ratio * d1) continue;
        double e2 = kInf;  // the candidate's second-nearest tracklet
        bool mutual = true;
        for (size_t b = 0; b < active.size(); ++b) {
          if (b == a) continue;
          const double d = dist[b * n + best];
          if (d < d1) mutual = false;
          e2 = std::min(e2, d);
        }
        if (!mutual || e2 < o.ambiguity_ratio * d1) continue;
        taken_by[best] = active[a];
      }
      // Merges and splits: a link whose candidate also lies within the gate of a tracklet that
      // ends here (two points became one), or whose tracklet's gate also holds a candidate that
      // starts a tracklet here (one became two), is cut: which of the two continues is for the
      // paths to decide, not for the nearest.
      if (o.cut_events) {
        std::vector<int> linked(active.size(), -1);
        for (size_t c = 0; c < n; ++c) {
          for (size_t a = 0; a < active.size() && taken_by[c] >= 0; ++a) {
            if (active[a] == taken_by[c]) linked[a] = static_cast<int>(c);
          }
        }
        std::vector<uint8_t> cut(n, 0);
        for (size_t a = 0; a < active.size(); ++a) {
          if (linked[a] < 0) continue;
          for (size_t b = 0; b < active.size() && !cut[static_cast<size_t>(linked[a])]; ++b) {
            if (b != a && linked[b] < 0 && dist[b * n + static_cast<size_t>(linked[a])] < kInf) cut[static_cast<size_t>(linked[a])] = 1;
          }
          for (size_t c = 0; c < n && !cut[static_cast<size_t>(linked[a])]; ++c) {
            if (taken_by[c] < 0 && dist[a * n + c] < kInf) cut[static_cast<size_t>(linked[a])] = 1;
          }
        }
        for (size_t c = 0; c < n; ++c) {
          if (cut[c]) taken_by[c] = -1;
        }
      }
    }
    // Continue the linked tracklets; the others end.
    for (size_t c = 0; c < n; ++c) {
      if (!Finite(obs.candidates[c].position)) continue;
      const Member m{static_cast<int>(f), static_cast<int>(c)};
      int id = taken_by[c];
      if (id >= 0) {
        Tracklet& t = (*tracklets)[static_cast<size_t>(id)];
        const ImagePoint last = At(frames, growing[static_cast<size_t>(id)].back());
        const ImagePoint p = obs.candidates[c].position;
        // Smoothed velocity: one pixel of jitter should not send the prediction astray.
        t.vx = 0.5 * t.vx + 0.5 * (static_cast<double>(p.x) - static_cast<double>(last.x));
        t.vy = 0.5 * t.vy + 0.5 * (static_cast<double>(p.y) - static_cast<double>(last.y));
        t.last = static_cast<int>(f);
      } else {
        id = static_cast<int>(tracklets->size());
        Tracklet t;
        t.first = t.last = static_cast<int>(f);
        tracklets->push_back(t);
        growing.emplace_back();
      }
      growing[static_cast<size_t>(id)].push_back(m);
      next_active.push_back(id);
    }
    active.swap(next_active);
  }
  members->clear();
  for (size_t i = 0; i < tracklets->size(); ++i) {
    Tracklet& t = (*tracklets)[i];
    t.begin = members->size();
    members->insert(members->end(), growing[i].begin(), growing[i].end());
    t.end = members->size();
    const size_t k = std::min<size_t>(3, growing[i].size() - 1);
    if (k > 0) {
      const ImagePoint a = At(frames, growing[i][0]), b = At(frames, growing[i][k]);
      t.ux = (static_cast<double>(b.x) - static_cast<double>(a.x)) / static_cast<double>(k);
      t.uy = (static_cast<double>(b.y) - static_cast<double>(a.y)) / static_cast<double>(k);
    }
  }
}

// Min-cost flow of up to `paths` units from a source to a sink through tracklet nodes of
// capacity one (successive shortest paths; the first distances by the graph's order in time,
// later ones by Dijkstra on reduced costs).
class PathFlow {
 public:
  explicit PathFlow(int tracklets) : n_(2 + 2 * tracklets), head_(static_cast<size_t>(n_), -1) {}
  static int In(int t) { return 2 + 2 * t; }
  static int Out(int t) { return 3 + 2 * t; }
  static constexpr int kSource = 0, kSink = 1;

  void AddEdge(int from, int to, double cost) {
    edges_.push_back(Edge{to, head_[static_cast<size_t>(from)], 1, cost});
    head_[static_cast<size_t>(from)] = static_cast<int>(edges_.size()) - 1;
    edges_.push_back(Edge{from, head_[static_cast<size_t>(to)], 0, -cost});
    head_[static_cast<size_t>(to)] = static_cast<int>(edges_.size()) - 1;
  }

  // `order`: the nodes in an order every edge goes forward in (for the first potentials).
  void Solve(int paths, const std::vector<int>& order) {
    if (n_ <= kSink) return;  // no graph (and GCC, seeing n_ unbounded, warns of a null vector below)
    std::vector<double> potential(static_cast<size_t>(n_), kInf);
    potential[kSource] = 0;
    for (int v : order) {
      if (potential[static_cast<size_t>(v)] == kInf) continue;
      for (int e = head_[static_cast<size_t>(v)]; e >= 0; e = edges_[static_cast<size_t>(e)].next) {
        const Edge& ed = edges_[static_cast<size_t>(e)];
        if (ed.cap > 0) potential[static_cast<size_t>(ed.to)] = std::min(potential[static_cast<size_t>(ed.to)], potential[static_cast<size_t>(v)] + ed.cost);
      }
    }
    for (double& p : potential) {
      if (p == kInf) p = 0;  // unreachable: never on a path
    }
    std::vector<double> dist(static_cast<size_t>(n_));
    std::vector<int> via(static_cast<size_t>(n_));
    using Item = std::pair<double, int>;
    for (int k = 0; k < paths; ++k) {
      std::fill(dist.begin(), dist.end(), kInf);
      std::fill(via.begin(), via.end(), -1);
      dist[kSource] = 0;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
      queue.push({0, kSource});
      while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        if (d > dist[static_cast<size_t>(v)]) continue;
        for (int e = head_[static_cast<size_t>(v)]; e >= 0; e = edges_[static_cast<size_t>(e)].next) {
          const Edge& ed = edges_[static_cast<size_t>(e)];
          if (ed.cap <= 0) continue;
          // Reduced costs are >= 0 up to rounding.
          const double reduced = std::max(0.0, ed.cost + potential[static_cast<size_t>(v)] - potential[static_cast<size_t>(ed.to)]);
          if (d + reduced < dist[static_cast<size_t>(ed.to)]) {
            dist[static_cast<size_t>(ed.to)] = d + reduced;
            via[static_cast<size_t>(ed.to)] = e;
            queue.push({d + reduced, ed.to});
          }
        }
      }
      if (dist[kSink] == kInf) break;
      // The path's true cost: a path that does not lower the total is not taken.
      const double cost = dist[kSink] + potential[kSink] - potential[kSource];
      if (cost >= 0) break;
      for (int v = kSink; v != kSource;) {
        const int e = via[static_cast<size_t>(v)];
        edges_[static_cast<size_t>(e)].cap -= 1;
        edges_[static_cast<size_t>(e ^ 1)].cap += 1;
        v = edges_[static_cast<size_t>(e ^ 1)].to;
      }
      for (int v = 0; v < n_; ++v) {
        if (dist[static_cast<size_t>(v)] < kInf) potential[static_cast<size_t>(v)] += dist[static_cast<size_t>(v)];
      }
    }
  }

  // The tracklets of each unit of flow, in time order.
  std::vector<std::vector<int>> Paths() const {
    std::vector<std::vector<int>> out;
    for (int e = head_[kSource]; e >= 0; e = edges_[static_cast<size_t>(e)].next) {
      const Edge& first = edges_[static_cast<size_t>(e)];
      if ((e & 1) != 0 || first.cap != 0) continue;  // a forward edge that carries flow
      std::vector<int> path;
      int v = first.to;
      while (v != kSink) {
        const int t = (v - 2) / 2;
        path.push_back(t);
        int next = kSink;
        for (int f = head_[static_cast<size_t>(Out(t))]; f >= 0; f = edges_[static_cast<size_t>(f)].next) {
          if ((f & 1) == 0 && edges_[static_cast<size_t>(f)].cap == 0) {
            next = edges_[static_cast<size_t>(f)].to;
            break;
          }
        }
        v = next;
      }
      out.push_back(std::move(path));
    }
    return out;
  }

 private:
  struct Edge {
    int to, next, cap;
    double cost;
  };
  int n_;
  std::vector<int> head_;
  std::vector<Edge> edges_;
};

// A group of classes labelled by one flow: the head alone, or a pair (hands, feet) whose
// sides are decided afterwards. `classes` lists the enabled ones (1 or 2).
struct Group {
  std::vector<int> classes;
};

class Labeller {
 public:
  Labeller(std::span<const BayesObservation> frames, const SequenceOptions& o) : frames_(frames), o_(o) {
    maps_.reserve(frames.size());
    for (const BayesObservation& f : frames) {
      maps_.push_back(f.has_silhouette ? BuildPriorMaps(f.measures, o.profile) : PriorMaps{});
    }
    Link(frames, o, &tracklets_, &members_);
  }

  double Likelihood(int cls, const Member& m) const {
    const PriorMaps& maps = maps_[static_cast<size_t>(m.frame)];
    return std::max(o_.min_likelihood, maps.At(cls, At(frames_, m)));
  }

  // The cost of labelling tracklet t as a member of `group` (side-agnostic for a pair), and
  // whether any frame of it beats the noise threshold (else it is left out of the graph).
  double Cost(int t, const Group& group, bool* useful) const {
    const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
    const double noise = std::max(o_.profile.delta_2, o_.min_likelihood);
    double cost = 0;
    *useful = false;
    for (size_t i = tr.begin; i < tr.end; ++i) {
      double best = o_.min_likelihood;
      for (int c : group.classes) best = std::max(best, Likelihood(c, members_[i]));
      cost -= std::log(best / noise);
      if (best > noise) *useful = true;
    }
    return cost;
  }

  // The cost of chaining `u` after `t`, or +inf beyond the reach.
  double JoinCost(const Tracklet& t, const Tracklet& u) const {
    const int gap = u.first - t.last;
    if (gap < 1 || gap > o_.max_gap_frames + 1) return kInf;
    const ImagePoint end = At(frames_, members_[t.end - 1]);
    const ImagePoint start = At(frames_, members_[u.begin]);
    const double h = std::max(1.0, static_cast<double>(frames_[static_cast<size_t>(u.first)].measures.height));
    // The velocity is extrapolated over a few frames only: a hand does not keep its speed
    // through an occlusion.
    const double lead = std::min(gap, 3);
    const double px = static_cast<double>(end.x) + t.vx * lead, py = static_cast<double>(end.y) + t.vy * lead;
    const double z = std::hypot(static_cast<double>(start.x) - px, static_cast<double>(start.y) - py) / (o_.join_sigma * h * std::sqrt(static_cast<double>(gap)));
    if (z > o_.join_reach) return kInf;
    // The motion's direction across the join, between tracklets long enough to have one: two
    // hands that cross keep theirs, a bounce turns back. Its say fades over longer gaps.
    double turn = 0;
    if (t.end - t.begin > 1 && u.end - u.begin > 1) {
      const double zv = std::hypot(u.ux - t.vx, u.uy - t.vy) / (o_.join_velocity_sigma * h);
      turn = 0.5 * zv * zv / static_cast<double>(gap);
    }
    return 0.5 * z * z + turn + o_.gap_cost * (gap - 1);
  }

  std::vector<std::vector<int>> SolveGroup(const Group& group, int paths) {
    const int n = static_cast<int>(tracklets_.size());
    PathFlow flow(n);
    std::vector<int> nodes;  // the tracklets in the graph, by start frame (tracklets_ already is)
    for (int t = 0; t < n; ++t) {
      if (tracklets_[static_cast<size_t>(t)].label >= 0) continue;
      bool useful = false;
      const double c = Cost(t, group, &useful);
      if (!useful) continue;
      nodes.push_back(t);
      flow.AddEdge(PathFlow::kSource, PathFlow::In(t), 0.5 * o_.path_cost);
      flow.AddEdge(PathFlow::In(t), PathFlow::Out(t), c);
      flow.AddEdge(PathFlow::Out(t), PathFlow::kSink, 0.5 * o_.path_cost);
    }
    // Joins: tracklets are in order of their first frame, so the candidates for following t
    // start within a window after its last frame.
    for (size_t i = 0; i < nodes.size(); ++i) {
      const Tracklet& t = tracklets_[static_cast<size_t>(nodes[i])];
      for (size_t j = i + 1; j < nodes.size(); ++j) {
        const Tracklet& u = tracklets_[static_cast<size_t>(nodes[j])];
        if (u.first > t.last + o_.max_gap_frames + 1) break;  // and every later one
        const double c = JoinCost(t, u);
        if (c < kInf) flow.AddEdge(PathFlow::Out(nodes[i]), PathFlow::In(nodes[j]), c);
      }
    }
    std::vector<int> order{PathFlow::kSource};
    for (int t : nodes) order.push_back(PathFlow::In(t)), order.push_back(PathFlow::Out(t));
    flow.Solve(paths, order);
    return flow.Paths();
  }

  // Left against right over tracklets: the sum of the log-ratio of the two sides' maps, each
  // frame's within +-side_evidence: the maps are drawn for a subject facing the camera, so a frame
  // may say a side but never outweigh the motion's continuity (a turn, arms crossed).
  double Side(std::span<const int> path, int left, int right) const {
    double s = 0;
    const double c = o_.side_evidence;
    for (int t : path) {
      const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
      for (size_t i = tr.begin; i < tr.end; ++i) {
        s += std::clamp(std::log(Likelihood(left, members_[i]) / Likelihood(right, members_[i])), -c, c);
      }
    }
    return s;
  }

  // The feet's depth order, for the side of a piece seen off the front (a profile, a yawed
  // camera): standing on the floor below the camera, the nearer foot is the lower one in the
  // image, and the side nearer the camera is the side the subject faces away from on screen
  // (facing image-left shows the left side), which the toes tell: they point the way the body
  // faces, so the feet's mean lies ahead of the CoG. Per frame where both pieces hold a foot,
  // the evidence that p's foot is the left one is depth_gain x (p's foot lower, x h) x (the
  // feet's mean left of the CoG on screen, x h), within +-depth_evidence: nothing in a frontal view (feet level,
  // centred) and the say of a frame in profile.
  double FeetDepth(std::span<const int> p, std::span<const int> q) const {
    if (p.empty() || q.empty() || !(o_.depth_gain > 0)) return 0;
    const int first = tracklets_[static_cast<size_t>(p.front())].first, last = tracklets_[static_cast<size_t>(p.back())].last;
    std::vector<const Member*> at(static_cast<size_t>(last - first + 1), nullptr);
    for (int t : p) {
      const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
      for (size_t i = tr.begin; i < tr.end; ++i) at[static_cast<size_t>(members_[i].frame - first)] = &members_[i];
    }
    double s = 0;
    for (int t : q) {
      const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
      for (size_t i = tr.begin; i < tr.end; ++i) {
        const int f = members_[i].frame;
        if (f < first || f > last || at[static_cast<size_t>(f - first)] == nullptr) continue;
        const PriorMaps& maps = maps_[static_cast<size_t>(f)];
        if (!maps.valid) continue;
        const ImagePoint a = At(frames_, *at[static_cast<size_t>(f - first)]), b = At(frames_, members_[i]);
        const double lower = (static_cast<double>(a.y) - static_cast<double>(b.y)) / maps.h;
        const double toes_left = (static_cast<double>(maps.cog.x) - 0.5 * (static_cast<double>(a.x) + static_cast<double>(b.x))) / maps.h;
        s += std::clamp(o_.depth_gain * lower * toes_left, -o_.depth_evidence, o_.depth_evidence);
      }
    }
    return s;
  }

  // The two paths of a pair as the flow chained them, cut where both break at about the same
  // time (a junction: the feet joining and parting, the hands meeting): at each junction the
  // pieces after it may continue either path. Which piece is left and which right is decided
  // for the whole clip at once, by a two-state Viterbi over the junctions: the side the prior
  // maps give each piece against the cost of the chaining each choice implies (through the
  // junction as chained, or crossed over). A real crossing is kept where the motion carries
  // through it; a bounce is told from a crossing by the sides after it.
  void DecideSides(const std::vector<int>& p, const std::vector<int>& q, int left, int right, std::vector<int>* to_left,
                   std::vector<int>* to_right) const {
    // Cuts: pairs of links (index i in p: between p[i] and p[i + 1]; likewise j in q) whose gaps
    // overlap within a tolerance, in time order, each link in one cut at most.
    constexpr int kTolerance = 2;
    auto gap_of = [&](const std::vector<int>& path, size_t i) {
      return std::pair<int, int>{tracklets_[static_cast<size_t>(path[i])].last - kTolerance,
                                 tracklets_[static_cast<size_t>(path[i + 1])].first + kTolerance};
    };
    std::vector<std::pair<size_t, size_t>> cuts;
    size_t j0 = 0;
    for (size_t i = 0; i + 1 < p.size(); ++i) {
      const auto [a0, a1] = gap_of(p, i);
      for (size_t j = j0; j + 1 < q.size(); ++j) {
        const auto [b0, b1] = gap_of(q, j);
        if (b1 < a0) continue;
        if (b0 > a1) break;
        cuts.push_back({i, j});
        j0 = j + 1;
        break;
      }
    }
    // Pieces k = 0..cuts: p's and q's tracklets between cut k - 1 and cut k.
    const size_t n = cuts.size() + 1;
    std::vector<std::span<const int>> pp(n), qq(n);
    size_t pi = 0, qi = 0;
    for (size_t k = 0; k < n; ++k) {
      const size_t pe = k < cuts.size() ? cuts[k].first + 1 : p.size();
      const size_t qe = k < cuts.size() ? cuts[k].second + 1 : q.size();
      pp[k] = std::span<const int>(p).subspan(pi, pe - pi);
      qq[k] = std::span<const int>(q).subspan(qi, qe - qi);
      pi = pe, qi = qe;
    }
    // State 0: piece k of p is left (q's right); 1: the other way.
    std::vector<double> depth(n, 0.0);
    if (left == kLeftFoot) {
      for (size_t k = 0; k < n; ++k) depth[k] = FeetDepth(pp[k], qq[k]);
    }
    auto emit = [&](size_t k, int state) {
      const double d = Side(pp[k], left, right) - Side(qq[k], left, right) + depth[k];
      return state == 0 ? -d : d;
    };
    auto link = [&](std::span<const int> from, std::span<const int> to) {
      return JoinCost(tracklets_[static_cast<size_t>(from.back())], tracklets_[static_cast<size_t>(to.front())]);
    };
    std::vector<std::array<double, 2>> cost(n);
    std::vector<std::array<int, 2>> from(n);
    cost[0] = {emit(0, 0), emit(0, 1)};
    for (size_t k = 1; k < n; ++k) {
      const double straight = link(pp[k - 1], pp[k]) + link(qq[k - 1], qq[k]);
      const double crossed = link(pp[k - 1], qq[k]) + link(qq[k - 1], pp[k]);
      for (int s = 0; s < 2; ++s) {
        const double stay = cost[k - 1][static_cast<size_t>(s)] + straight, swap = cost[k - 1][static_cast<size_t>(1 - s)] + crossed;
        from[k][static_cast<size_t>(s)] = stay <= swap ? s : 1 - s;
        cost[k][static_cast<size_t>(s)] = std::min(stay, swap) + emit(k, s);
      }
    }
    int state = cost[n - 1][0] <= cost[n - 1][1] ? 0 : 1;
    std::vector<int> states(n);
    for (size_t k = n; k-- > 0;) {
      states[k] = state;
      if (k > 0) state = from[k][static_cast<size_t>(state)];
    }
    for (size_t k = 0; k < n; ++k) {
      std::vector<int>* lp = states[k] == 0 ? to_left : to_right;
      std::vector<int>* lq = states[k] == 0 ? to_right : to_left;
      lp->insert(lp->end(), pp[k].begin(), pp[k].end());
      lq->insert(lq->end(), qq[k].begin(), qq[k].end());
    }
  }

  void Assign(const std::vector<int>& path, int cls, std::vector<TrackedFrame>* out, SequenceSummary* summary) {
    for (int t : path) {
      Tracklet& tr = tracklets_[static_cast<size_t>(t)];
      tr.label = cls;
      for (size_t i = tr.begin; i < tr.end; ++i) {
        const Member& m = members_[i];
        const Candidate& c = frames_[static_cast<size_t>(m.frame)].candidates[static_cast<size_t>(m.candidate)];
        if (cls != kHead && static_cast<double>(c.intensity) < o_.min_intensity * maps_[static_cast<size_t>(m.frame)].h) continue;
        TrackedLabel& l = (*out)[static_cast<size_t>(m.frame)].labels[static_cast<size_t>(cls)];
        l.state = LabelState::kTracked;
        l.position = c.position;
        l.intensity = c.intensity;
        l.source = m.candidate;
        l.score = Likelihood(cls, m);
      }
    }
    summary->tracklets_per_label[static_cast<size_t>(cls)] += static_cast<int>(path.size());
  }

  void Run(std::vector<TrackedFrame>* out, SequenceSummary* summary) {
    const std::array<bool, kNumClasses> on = [&] {
      std::array<bool, kNumClasses> e{};
      for (int k = 0; k < kNumClasses; ++k) e[static_cast<size_t>(k)] = o_.profile.classes[static_cast<size_t>(k)].enabled;
      return e;
    }();
    // Groups in the profile's order (head, feet, hands by default): a class's group is solved
    // when its first member comes up.
    std::array<bool, kNumClasses> done{};
    for (int k : o_.profile.order) {
      if (done[static_cast<size_t>(k)] || !on[static_cast<size_t>(k)]) continue;
      const int partner = k == kLeftHand ? kRightHand : k == kRightHand ? kLeftHand : k == kLeftFoot ? kRightFoot
                                                      : k == kRightFoot ? kLeftFoot : -1;
      Group g;
      g.classes.push_back(k);
      if (partner >= 0 && on[static_cast<size_t>(partner)]) g.classes.push_back(partner);
      for (int c : g.classes) done[static_cast<size_t>(c)] = true;
      std::vector<std::vector<int>> paths = SolveGroup(g, static_cast<int>(g.classes.size()));
      if (g.classes.size() == 1) {
        if (!paths.empty()) Assign(paths[0], g.classes[0], out, summary);
        continue;
      }
      const int left = std::min(g.classes[0], g.classes[1]), right = std::max(g.classes[0], g.classes[1]);
      if (paths.size() == 1) {
        Assign(paths[0], Side(paths[0], left, right) >= 0 ? left : right, out, summary);
      } else if (paths.size() == 2) {
        std::vector<int> a, b;  // the pieces each label gets
        DecideSides(paths[0], paths[1], left, right, &a, &b);
        Assign(a, left, out, summary);
        Assign(b, right, out, summary);
      }
      if (!paths.empty()) ++summary->side_decisions;
      Fill(g, out, summary);
    }
    if (on[kLeftFoot] && on[kRightFoot] && o_.joined_feet > 0) JoinFeet(out, summary);
  }

  // The flow chains at most one path per label; a tracklet it could not chain (a jump beyond
  // the reach, a gap too long) but that its class explains better than noise is given, best
  // first, to the group's label that is free over its frames, the one whose pieces before and
  // after it chain to it best (by the side for a pair when neither chains).
  void Fill(const Group& g, std::vector<TrackedFrame>* out, SequenceSummary* summary) {
    std::vector<std::pair<double, int>> spare;
    for (int t = 0; t < static_cast<int>(tracklets_.size()); ++t) {
      if (tracklets_[static_cast<size_t>(t)].label >= 0) continue;
      bool useful = false;
      const double c = Cost(t, g, &useful) + o_.path_cost;
      if (useful && c < 0) spare.push_back({c, t});
    }
    std::sort(spare.begin(), spare.end());
    for (const auto& [cost, t] : spare) {
      const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
      int best = -1;
      double best_score = kInf;
      for (int cls : g.classes) {
        bool free = true;
        for (int f = tr.first; f <= tr.last && free; ++f) free = !(*out)[static_cast<size_t>(f)].present(cls);
        if (!free) continue;
        // Chaining from the label's last tracklet before, and to its first after.
        double score = 0;
        const int before = Neighbour(cls, tr.first, -1), after = Neighbour(cls, tr.last, +1);
        if (before >= 0) score += std::min(o_.path_cost, JoinCost(tracklets_[static_cast<size_t>(before)], tr));
        if (after >= 0) score += std::min(o_.path_cost, JoinCost(tr, tracklets_[static_cast<size_t>(after)]));
        if (g.classes.size() == 2) {
          const int left = std::min(g.classes[0], g.classes[1]), right = std::max(g.classes[0], g.classes[1]);
          const std::array<int, 1> one{t};
          const double side = Side(one, left, right);
          score += cls == left ? -side : side;
        }
        if (score < best_score) best_score = score, best = cls;
      }
      if (best >= 0) Assign(std::vector<int>{t}, best, out, summary);
    }
  }

  // The label's tracklet ending last before `frame` (direction -1) or starting first after it
  // (+1), within the chaining gap; -1 when none.
  int Neighbour(int cls, int frame, int direction) const {
    const int n = static_cast<int>(frames_.size());
    for (int d = 1; d <= o_.max_gap_frames + 1; ++d) {
      const int f = frame + direction * d;
      if (f < 0 || f >= n) break;
      for (int t = 0; t < static_cast<int>(tracklets_.size()); ++t) {
        const Tracklet& tr = tracklets_[static_cast<size_t>(t)];
        if (tr.label == cls && (direction < 0 ? tr.last == f : tr.first == f)) return t;
      }
    }
    return -1;
  }

  // A foot absent where the other foot's point lies near where its path puts it (the last and
  // next positions, interpolated): the two feet are together, one point for both.
  void JoinFeet(std::vector<TrackedFrame>* out, SequenceSummary* summary) const {
    for (int k : {kLeftFoot, kRightFoot}) {
      const int other = k == kLeftFoot ? kRightFoot : kLeftFoot;
      int previous = -1;
      for (size_t f = 0; f < out->size(); ++f) {
        if ((*out)[f].present(k)) {
          previous = static_cast<int>(f);
          continue;
        }
        if (!(*out)[f].present(other) || (*out)[f].labels[static_cast<size_t>(other)].state != LabelState::kTracked) continue;
        if (previous < 0 || static_cast<int>(f) - previous > o_.max_gap_frames) continue;
        size_t next = f + 1;
        while (next < out->size() && !(*out)[next].present(k) && static_cast<int>(next - f) <= o_.max_gap_frames) ++next;
        if (next >= out->size() || !(*out)[next].present(k)) continue;
        const double a = static_cast<double>(static_cast<int>(f) - previous) / static_cast<double>(static_cast<int>(next) - previous);
        const ImagePoint p0 = (*out)[static_cast<size_t>(previous)].labels[static_cast<size_t>(k)].position;
        const ImagePoint p1 = (*out)[next].labels[static_cast<size_t>(k)].position;
        const ImagePoint expected{static_cast<float>(static_cast<double>(p0.x) + a * static_cast<double>(p1.x - p0.x)),
                                  static_cast<float>(static_cast<double>(p0.y) + a * static_cast<double>(p1.y - p0.y))};
        const TrackedLabel& o = (*out)[f].labels[static_cast<size_t>(other)];
        const double h = std::max(1.0, static_cast<double>(frames_[f].measures.height));
        if (Distance(o.position, expected) > o_.joined_feet * h) continue;
        TrackedLabel& l = (*out)[f].labels[static_cast<size_t>(k)];
        l = o;
        l.state = LabelState::kInferred;
        ++summary->joined_feet;
      }
    }
  }

  int tracklets() const { return static_cast<int>(tracklets_.size()); }

 private:
  std::span<const BayesObservation> frames_;
  const SequenceOptions& o_;
  std::vector<PriorMaps> maps_;
  std::vector<Tracklet> tracklets_;
  std::vector<Member> members_;
};

}  // namespace

bool SequenceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  std::string why;
  if (!profile.IsValid(&why)) {
    if (error) *error = "profile: " + why;
    return false;
  }
  if (!(link_gate > 0 && link_gate < 1)) return fail("link_gate must be in (0, 1) (of the silhouette height)");
  if (!(link_speed >= 0 && link_speed <= 10)) return fail("link_speed must be in [0, 10]");
  if (!(ambiguity_ratio >= 1 && ambiguity_ratio < 100)) return fail("ambiguity_ratio must be in [1, 100)");
  if (max_gap_frames < 0 || max_gap_frames > 1000) return fail("max_gap_frames must be in [0, 1000]");
  if (!(join_sigma > 0 && join_sigma < 1)) return fail("join_sigma must be in (0, 1) (of the silhouette height)");
  if (!(gap_cost >= 0 && std::isfinite(gap_cost))) return fail("gap_cost must be >= 0");
  if (!(join_reach > 0 && std::isfinite(join_reach))) return fail("join_reach must be positive");
  if (!(join_velocity_sigma > 0 && join_velocity_sigma < 1)) return fail("join_velocity_sigma must be in (0, 1) (of the silhouette height per frame)");
  if (!(path_cost >= 0 && std::isfinite(path_cost))) return fail("path_cost must be >= 0");
  if (!(min_likelihood > 0 && min_likelihood < 1)) return fail("min_likelihood must be in (0, 1)");
  if (!(side_evidence > 0 && std::isfinite(side_evidence))) return fail("side_evidence must be positive");
  if (!(depth_gain >= 0 && std::isfinite(depth_gain))) return fail("depth_gain must be >= 0");
  if (!(depth_evidence > 0 && std::isfinite(depth_evidence))) return fail("depth_evidence must be positive");
  if (!(min_intensity >= 0 && min_intensity < 1)) return fail("min_intensity must be in [0, 1) (of the silhouette height)");
  if (!(joined_feet >= 0 && joined_feet < 1)) return fail("joined_feet must be in [0, 1) (of the silhouette height)");
  return true;
}

Status LabelSequence(std::span<const BayesObservation> frames, const SequenceOptions& options, std::vector<TrackedFrame>* out,
                     SequenceSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("sequence labelling options: " + why);
  out->assign(frames.size(), TrackedFrame{});
  for (size_t f = 0; f < frames.size(); ++f) (*out)[f].frame = frames[f].frame;
  SequenceSummary local;
  SequenceSummary& s = summary != nullptr ? *summary : local;
  s = SequenceSummary{};
  s.frames = static_cast<int>(frames.size());
  Labeller labeller(frames, options);
  s.tracklets = labeller.tracklets();
  labeller.Run(out, &s);
  for (size_t f = 0; f < frames.size(); ++f) {
    int labelled = 0;
    for (int k = 0; k < kNumClasses; ++k) labelled += (*out)[f].present(k) ? 1 : 0;
    const int n = frames[f].has_silhouette ? static_cast<int>(frames[f].candidates.size()) : 0;
    (*out)[f].noise = std::max(0, n - labelled);
  }
  return Status::Ok();
}

}  // namespace geomocap::label

#include "geomocap/rig/bvh_reader.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace geomocap::rig {
namespace {

constexpr std::array<const char*, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                      "Xrotation", "Yrotation", "Zrotation"};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }
bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::optional<BvhChannel> ChannelFromName(std::string_view name) {
  for (size_t i = 0; i < kChannelNames.size(); ++i) {
    if (name == kChannelNames[i]) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

bool IsRotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
int Axis(BvhChannel c) { return static_cast<int>(c) % 3; }  // 0 = X, 1 = Y, 2 = Z

RotationOrder OrderFromAxes(int first, int second) {
  // The third axis is implied; (first, second) identifies the order.
  if (first == 0) return second == 1 ? RotationOrder::kXYZ : RotationOrder::kXZY;
  if (first == 1) return second == 0 ? RotationOrder::kYXZ : RotationOrder::kYZX;
  return second == 0 ? RotationOrder::kZXY : RotationOrder::kZYX;
}

// A number the way BVH exporters write them: "12", "-0.5", ".0083333", "5.1072e-06", "+1".
// from_chars rejects a leading '+', so it is skipped here. False unless the whole token parses.
bool ParseDouble(std::string_view s, double* value) {
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto result = std::from_chars(s.data(), s.data() + s.size(), *value);
  if (result.ptr != s.data() + s.size()) return false;
  if (result.ec == std::errc::result_out_of_range) {
    // A well-formed number beyond double's range: "1e-999" underflows to 0, "1e999" is
    // infinite (and then rejected by the caller's finiteness check, with that message).
    const size_t e = s.find_first_of("eE");
    const bool underflow = e != std::string_view::npos && e + 1 < s.size() && s[e + 1] == '-';
    const bool negative = s.front() == '-';
    *value = underflow ? 0.0 : (negative ? -HUGE_VAL : HUGE_VAL);
    return true;
  }
  return result.ec == std::errc();
}

bool ParseInt64(std::string_view s, int64_t* value) {
  if (s.empty()) return false;
  const auto result = std::from_chars(s.data(), s.data() + s.size(), *value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size();
}

// A token for messages: quoted, cut to a readable length; "end of file" for the empty token.
constexpr double kMaxRotationDeg = 1e6;

std::string Describe(std::string_view token) {
  if (token.empty()) return "end of file";
  constexpr size_t kMax = 40;
  if (token.size() > kMax) return "'" + std::string(token.substr(0, kMax)) + "...'";
  return "'" + std::string(token) + "'";
}

struct Token {
  std::string_view text;  // empty at the end of the input
  int line = 1;
};

// Whitespace-separated tokens with their line numbers (lines counted at '\n', so CRLF and LF
// files number alike).
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {
    if (text_.starts_with("\xEF\xBB\xBF")) pos_ = 3;
  }

  Token Next() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return Token{{}, LastLine()};
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return Token{text_.substr(start, pos_ - start), line_};
  }

  // The last line an editor shows: a final '\n' ends that line rather than starting another.
  int LastLine() const {
    const int newlines = static_cast<int>(std::count(text_.begin(), text_.end(), '\n'));
    return text_.empty() || text_.back() == '\n' ? std::max(newlines, 1) : newlines + 1;
  }

  // The rest of the current line (after the last token), and moves past its '\n'.
  std::string_view RestOfLine() {
    const size_t end = std::min(text_.find('\n', pos_), text_.size());
    const std::string_view rest = text_.substr(pos_, end - pos_);
    pos_ = end;
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
    return rest;
  }

  // The next line (without '\n'; a trailing '\r' is left to the caller's blank handling), or
  // nullopt at the end of the input. line() is then that line's number.
  std::optional<std::string_view> NextLine() {
    if (pos_ >= text_.size()) return std::nullopt;
    if (started_lines_) ++line_;
    started_lines_ = true;
    const size_t end = std::min(text_.find('\n', pos_), text_.size());
    const std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end < text_.size() ? end + 1 : end;
    return line;
  }

  // Number of '\n' left: an upper bound on the frame lines, used to cap reservations.
  size_t RemainingNewlines() const {
    return static_cast<size_t>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_), text_.end(), '\n'));
  }

  // Makes NextLine() start at the current position with the current line number.
  void BeginLines() { started_lines_ = false; }

  int line() const { return line_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  bool started_lines_ = false;
};

// Column -> (joint, channel) for the MOTION values, in file order.
struct Column {
  int joint = 0;
  BvhChannel channel = BvhChannel::kXposition;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& name, const BvhReadOptions& options)
      : lexer_(text), name_(name), options_(options) {}

  StatusOr<BvhClip> Parse() {
    GEOMOCAP_RETURN_IF_ERROR(ParseHierarchy());
    GEOMOCAP_RETURN_IF_ERROR(ParseMotion());
    // The hierarchy parse guarantees what Validate() checks; a failure here is our bug.
    const Status valid = out_.clip.skeleton.Validate();
    if (!valid.ok()) return InternalError(name_ + ": parsed skeleton is invalid: " + valid.message());
    return std::move(out_);
  }

 private:
  Status Error(int line, const std::string& what) const {
    return DataError(name_ + ":" + std::to_string(line) + ": " + what);
  }

  std::string JointName(int joint) const {
    return "'" + out_.clip.skeleton.joints[static_cast<size_t>(joint)].name + "'";
  }

  Status Expect(std::string_view expected, const std::string& context) {
    const Token t = lexer_.Next();
    if (t.text != expected) {
      return Error(t.line, "expected '" + std::string(expected) + "' " + context + ", found " + Describe(t.text));
    }
    return Status::Ok();
  }

  Status ReadVector(const std::string& what, Eigen::Vector3d* v) {
    for (int k = 0; k < 3; ++k) {
      const Token t = lexer_.Next();
      double value = 0;
      if (!ParseDouble(t.text, &value)) {
        return Error(t.line, "expected 3 numbers for " + what + ", found " + Describe(t.text) + " as number " +
                                 std::to_string(k + 1));
      }
      if (!std::isfinite(value)) return Error(t.line, what + " has a non-finite value " + Describe(t.text));
      (*v)[k] = value;
    }
    return Status::Ok();
  }

  struct Open {
    int joint = 0;
    int line = 0;  // of the ROOT/JOINT keyword
    bool has_offset = false;
    bool has_channels = false;
  };

  // ROOT/JOINT <name> {
  Status BeginJoint(const Token& keyword, int parent) {
    const Token name = lexer_.Next();
    if (name.text.empty() || name.text == "{" || name.text == "}") {
      return Error(name.line,
                   "expected a joint name after '" + std::string(keyword.text) + "', found " + Describe(name.text));
    }
    Skeleton& skeleton = out_.clip.skeleton;
    if (skeleton.num_joints() >= options_.max_joints) {
      return Error(keyword.line, "more than " + std::to_string(options_.max_joints) +
                                     " joints (BvhReadOptions::max_joints): refusing to read further");
    }
    if (static_cast<int>(stack_.size()) + 1 > options_.max_depth) {
      return Error(keyword.line, "joint '" + std::string(name.text) + "' is nested deeper than " +
                                     std::to_string(options_.max_depth) + " levels (BvhReadOptions::max_depth)");
    }
    const auto [it, inserted] = name_lines_.emplace(std::string(name.text), keyword.line);
    if (!inserted) {
      return Error(keyword.line, "duplicate joint name '" + std::string(name.text) + "', already used at line " +
                                     std::to_string(it->second));
    }
    GEOMOCAP_RETURN_IF_ERROR(Expect("{", "after joint name '" + std::string(name.text) + "'"));
    Joint joint;
    joint.name = std::string(name.text);
    joint.parent = parent;
    skeleton.joints.push_back(std::move(joint));
    out_.channels.emplace_back();
    stack_.push_back(Open{skeleton.num_joints() - 1, keyword.line, false, false});
    return Status::Ok();
  }

  Status ReadChannels(Open* open) {
    const int j = open->joint;
    const Token count_token = lexer_.Next();
    int64_t count = 0;
    if (!ParseInt64(count_token.text, &count) || (count != 3 && count != 6)) {
      return Error(count_token.line,
                   "expected 3 or 6 channels for joint " + JointName(j) + ", found " + Describe(count_token.text));
    }
    if (open->has_channels) return Error(count_token.line, "second CHANNELS line for joint " + JointName(j));
    std::vector<BvhChannel>& channels = out_.channels[static_cast<size_t>(j)];
    std::array<bool, 6> seen{};
    int rotation_axes[3] = {-1, -1, -1};
    int rotations = 0;
    for (int64_t k = 0; k < count; ++k) {
      const Token t = lexer_.Next();
      const std::optional<BvhChannel> channel = ChannelFromName(t.text);
      if (!channel) {
        return Error(t.line,
                     "expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                     "Zrotation) for joint " +
                         JointName(j) + ", found " + Describe(t.text));
      }
      const size_t index = static_cast<size_t>(*channel);
      if (seen[index]) return Error(t.line, "channel " + Describe(t.text) + " listed twice for joint " + JointName(j));
      seen[index] = true;
      if (IsRotation(*channel)) {
        rotation_axes[rotations++] = Axis(*channel);
      } else if (count == 3) {
        return Error(t.line, "expected only rotation channels in CHANNELS 3 of joint " + JointName(j) + ", found " +
                                 Describe(t.text) + " (a joint with positions must have CHANNELS 6)");
      }
      channels.push_back(*channel);
    }
    // count is 3 or 6 without repeats, and a 3 holds only rotations: all three rotations are here.
    out_.clip.skeleton.joints[static_cast<size_t>(j)].rotation_order =
        OrderFromAxes(rotation_axes[0], rotation_axes[1]);
    for (const BvhChannel c : channels) columns_.push_back(Column{j, c});
    open->has_channels = true;
    return Status::Ok();
  }

  Status ReadEndSite(const Token& end_token) {
    Open& open = stack_.back();
    const std::string context = "in the End Site of joint " + JointName(open.joint);
    GEOMOCAP_RETURN_IF_ERROR(Expect("Site", "after 'End' (End Site) in joint " + JointName(open.joint)));
    Joint& joint = out_.clip.skeleton.joints[static_cast<size_t>(open.joint)];
    if (joint.end_site) return Error(end_token.line, "second End Site for joint " + JointName(open.joint));
    GEOMOCAP_RETURN_IF_ERROR(Expect("{", context));
    GEOMOCAP_RETURN_IF_ERROR(Expect("OFFSET", context));
    Eigen::Vector3d offset;
    GEOMOCAP_RETURN_IF_ERROR(ReadVector("the End Site OFFSET of joint " + JointName(open.joint), &offset));
    GEOMOCAP_RETURN_IF_ERROR(Expect("}", "closing the End Site of joint " + JointName(open.joint)));
    joint.end_site = offset;
    return Status::Ok();
  }

  Status ParseHierarchy() {
    const Token first = lexer_.Next();
    if (first.text != "HIERARCHY") {
      return Error(first.line, "expected 'HIERARCHY' at the start of a BVH file, found " + Describe(first.text));
    }
    const Token root = lexer_.Next();
    if (root.text != "ROOT") return Error(root.line, "expected 'ROOT' after 'HIERARCHY', found " + Describe(root.text));
    GEOMOCAP_RETURN_IF_ERROR(BeginJoint(root, -1));

    while (!stack_.empty()) {
      const Token t = lexer_.Next();
      Open& open = stack_.back();
      const int j = open.joint;
      if (t.text.empty()) {
        return Error(t.line, "unexpected end of file inside joint " + JointName(j) + " (opened at line " +
                                 std::to_string(open.line) + "): expected '}'");
      } else if (t.text == "OFFSET") {
        if (open.has_offset) return Error(t.line, "second OFFSET for joint " + JointName(j));
        GEOMOCAP_RETURN_IF_ERROR(ReadVector("the OFFSET of joint " + JointName(j),
                                            &out_.clip.skeleton.joints[static_cast<size_t>(j)].rest_offset));
        open.has_offset = true;
      } else if (t.text == "CHANNELS") {
        GEOMOCAP_RETURN_IF_ERROR(ReadChannels(&open));
      } else if (t.text == "JOINT") {
        GEOMOCAP_RETURN_IF_ERROR(BeginJoint(t, j));  // invalidates `open`
      } else if (t.text == "End") {
        GEOMOCAP_RETURN_IF_ERROR(ReadEndSite(t));
      } else if (t.text == "}") {
        if (!open.has_offset) {
          return Error(t.line, "joint " + JointName(j) + " (line " + std::to_string(open.line) + ") has no OFFSET");
        }
        if (!open.has_channels) {
          return Error(t.line, "joint " + JointName(j) + " (line " + std::to_string(open.line) + ") has no CHANNELS");
        }
        stack_.pop_back();
      } else {
        return Error(t.line, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint " + JointName(j) + ", found " +
                                 Describe(t.text));
      }
    }
    return Status::Ok();
  }

  Status ParseMotion() {
    const Token motion = lexer_.Next();
    if (motion.text == "ROOT") {
      return UnsupportedError(name_ + ":" + std::to_string(motion.line) +
                              ": a second ROOT: only single-root hierarchies are supported");
    }
    if (motion.text != "MOTION") {
      return Error(motion.line, "expected 'MOTION' after the HIERARCHY, found " + Describe(motion.text));
    }
    const Token frames_key = lexer_.Next();
    if (frames_key.text != "Frames:") {
      return Error(frames_key.line, "expected 'Frames:' after 'MOTION', found " + Describe(frames_key.text));
    }
    const Token frames_token = lexer_.Next();
    int64_t declared = 0;
    if (!ParseInt64(frames_token.text, &declared) || declared < 0) {
      return Error(frames_token.line,
                   "expected a non-negative integer frame count after 'Frames:', found " + Describe(frames_token.text));
    }
    GEOMOCAP_RETURN_IF_ERROR(Expect("Frame", "after the frame count ('Frame Time: <seconds>')"));
    GEOMOCAP_RETURN_IF_ERROR(Expect("Time:", "after 'Frame' ('Frame Time: <seconds>')"));
    const Token time_token = lexer_.Next();
    double frame_time = 0;
    if (!ParseDouble(time_token.text, &frame_time) || !std::isfinite(frame_time) || frame_time <= 0) {
      return Error(time_token.line,
                   "expected a positive number of seconds after 'Frame Time:', found " + Describe(time_token.text));
    }
    // Below a microsecond (a million frames a second) no capture system records, and such a
    // value cannot be written back in the writers' fixed 8 decimals (found by fuzzing).
    if (frame_time < 1e-6) {
      return Error(time_token.line, "frame time " + Describe(time_token.text) + " s is below a microsecond: not a real frame rate");
    }
    const std::string_view rest = lexer_.RestOfLine();
    if (!std::all_of(rest.begin(), rest.end(), IsBlank)) {
      return Error(time_token.line, "expected the end of the line after the frame time, found " +
                                        Describe(rest.substr(rest.find_first_not_of(" \t\r\v\f"))));
    }
    out_.clip.frame_time_s = frame_time;
    return ReadFrames(declared, frames_token.line);
  }

  Status ReadFrames(int64_t declared, int frames_line) {
    const Skeleton& skeleton = out_.clip.skeleton;
    const size_t n = skeleton.joints.size();
    const bool per_joint_translations = std::any_of(
        columns_.begin(), columns_.end(), [](const Column& c) { return c.joint > 0 && !IsRotation(c.channel); });
    std::vector<Pose>& poses = out_.clip.poses;
    // Never trust the declared count for the reservation: a corrupt header must not allocate
    // more than the file can hold.
    poses.reserve(std::min(static_cast<size_t>(declared), lexer_.RemainingNewlines() + 1));

    std::vector<double> values(columns_.size());
    lexer_.BeginLines();
    int64_t read = 0;
    int64_t extra = 0;
    int first_extra_line = 0;
    while (const std::optional<std::string_view> line = lexer_.NextLine()) {
      if (std::all_of(line->begin(), line->end(), IsBlank)) continue;
      if (read == declared) {
        if (extra++ == 0) first_extra_line = lexer_.line();
        continue;
      }
      GEOMOCAP_RETURN_IF_ERROR(ReadValues(*line, read, &values));
      poses.push_back(MakePose(values, n, per_joint_translations));
      ++read;
    }
    if (read < declared) {
      return Error(lexer_.line(), "the file ends after " + std::to_string(read) + " frame lines, but 'Frames:' (line " +
                                      std::to_string(frames_line) + ") declares " + std::to_string(declared));
    }
    if (extra > 0) {
      out_.warnings.push_back(name_ + ":" + std::to_string(first_extra_line) + ": " + std::to_string(extra) +
                              " frame line(s) beyond the " + std::to_string(declared) +
                              " declared by 'Frames:' ignored (the declared count is read)");
    }
    return Status::Ok();
  }

  std::string ColumnLabel(size_t k) const {
    return std::string(kChannelNames[static_cast<size_t>(columns_[k].channel)]) + " of joint " +
           JointName(columns_[k].joint);
  }

  Status ReadValues(std::string_view line, int64_t frame, std::vector<double>* values) {
    const int line_no = lexer_.line();
    const size_t expected = columns_.size();
    size_t count = 0;
    size_t pos = 0;
    while (true) {
      while (pos < line.size() && IsBlank(line[pos])) ++pos;
      if (pos >= line.size()) break;
      const size_t start = pos;
      while (pos < line.size() && !IsBlank(line[pos])) ++pos;
      const std::string_view token = line.substr(start, pos - start);
      if (count >= expected) {
        size_t total = count;
        for (size_t p = start; p < line.size();) {  // count the rest for the message
          while (p < line.size() && IsBlank(line[p])) ++p;
          if (p >= line.size()) break;
          ++total;
          while (p < line.size() && !IsBlank(line[p])) ++p;
        }
        return Error(line_no, "frame " + std::to_string(frame) + " has " + std::to_string(total) +
                                  " values, expected " + std::to_string(expected) +
                                  " (the channels declared in the HIERARCHY)");
      }
      double v = 0;
      if (!ParseDouble(token, &v)) {
        return Error(line_no, "expected a number for " + ColumnLabel(count) + " (value " + std::to_string(count + 1) +
                                  " of frame " + std::to_string(frame) + "), found " + Describe(token));
      }
      if (!std::isfinite(v)) {
        return Error(line_no, "value " + Describe(token) + " for " + ColumnLabel(count) + " (value " +
                                  std::to_string(count + 1) + " of frame " + std::to_string(frame) + ") is not finite");
      }
      // An angle a million degrees round is no motion any file records (a few thousand, unwrapped
      // over turns, at most); past it sin and cos lose their digits and the pose is noise.
      if (IsRotation(columns_[count].channel) && std::abs(v) > kMaxRotationDeg) {
        return Error(line_no, "value " + Describe(token) + " for " + ColumnLabel(count) + " (value " + std::to_string(count + 1) +
                                  " of frame " + std::to_string(frame) + ") is beyond +-1e6 degrees");
      }
      (*values)[count++] = v;
    }
    if (count != expected) {
      return Error(line_no, "frame " + std::to_string(frame) + " has " + std::to_string(count) + " values, expected " +
                                std::to_string(expected) + " (the channels declared in the HIERARCHY)");
    }
    return Status::Ok();
  }

  Pose MakePose(const std::vector<double>& values, size_t n, bool per_joint_translations) const {
    const Skeleton& skeleton = out_.clip.skeleton;
    Pose pose;
    pose.root_translation = skeleton.joints[0].rest_offset;
    pose.local_rotations.assign(n, Eigen::Quaterniond::Identity());
    if (per_joint_translations) {
      pose.local_translations.resize(n);
      for (size_t j = 0; j < n; ++j) pose.local_translations[j] = skeleton.joints[j].rest_offset;
    }
    constexpr double kDegToRad = std::numbers::pi / 180.0;
    for (size_t k = 0; k < columns_.size(); ++k) {
      const Column& c = columns_[k];
      const size_t j = static_cast<size_t>(c.joint);
      const int axis = Axis(c.channel);
      if (IsRotation(c.channel)) {
        // Composed left to right in listing order: "Z X Y" gives Rz * Rx * Ry.
        pose.local_rotations[j] *=
            Eigen::Quaterniond(Eigen::AngleAxisd(values[k] * kDegToRad, Eigen::Vector3d::Unit(axis)));
      } else if (j == 0) {
        pose.root_translation[axis] = values[k];
      } else {
        pose.local_translations[j][axis] = values[k];
      }
    }
    for (Eigen::Quaterniond& q : pose.local_rotations) q.normalize();
    if (per_joint_translations) pose.local_translations[0] = pose.root_translation;
    return pose;
  }

  Lexer lexer_;
  const std::string& name_;
  const BvhReadOptions& options_;
  BvhClip out_;
  std::vector<Open> stack_;
  std::vector<Column> columns_;
  std::unordered_map<std::string, int> name_lines_;  // joint name -> line it was declared on
};

}  // namespace

const char* BvhChannelName(BvhChannel channel) {
  const size_t i = static_cast<size_t>(channel);
  return i < kChannelNames.size() ? kChannelNames[i] : "unknown";
}

StatusOr<BvhClip> ParseBvh(std::string_view text, const std::string& name, const BvhReadOptions& options) {
  if (options.max_depth < 1 || options.max_joints < 1) {
    return InvalidArgumentError("BvhReadOptions: max_depth and max_joints must be at least 1");
  }
  return Parser(text, name, options).Parse();
}

StatusOr<BvhClip> ReadBvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return NotFoundError("cannot open BVH file '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) return IoError("cannot read BVH file '" + path.string() + "'");
  return ParseBvh(buffer.str(), path.string(), options);
}

}  // namespace geomocap::rig

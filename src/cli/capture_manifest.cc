#include "capture_manifest.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <string>

namespace geomocap::cli {

namespace fs = std::filesystem;

// The manifest's format, shown in --help and the README.
const char* const kCaptureManifestHelp =
    "Manifest: a text file, one clip per line, fields separated by tabs:\n"
    "  name <TAB> front_video [<TAB> side_video [<TAB> capture options]]\n"
    "'#' starts a comment line; blank lines are skipped; side_video may be empty or '-'. Paths are\n"
    "relative to the manifest, and so are the files named by a line's --background,\n"
    "--side-background, --target, --target-map, --profile, --side-profile, --profiles-dir, --rig and\n"
    "--rig-map when they exist there (paths after '--' are relative to the current folder). A\n"
    "line's options override the same options after '--'.\n"
    "Outputs per clip, in --out: NAME.bvh, NAME.glb, NAME.report.json, NAME.log (the capture's\n"
    "output) and NAME.done (the stamp: an XXH64 of the videos' bytes, the options, the files they\n"
    "name and the geomocap version). A clip whose stamp matches and whose outputs exist is skipped\n"
    "(--force redoes it); new bytes or other options rerun it (a touch alone does not). A failed or\n"
    "interrupted clip keeps only its log.";

namespace {

// Options the batch sets itself for every job; given by the user they would collide.
bool IsReservedCaptureOption(std::string_view name) {
  for (const char* r : {"-o", "--out", "--glb", "--report", "--confidence", "--overlay", "--contact-sheet", "--side"}) {
    if (name == r) return true;
  }
  return false;
}

// Options whose value may name a file (resolved against the manifest's folder).
bool IsPathCaptureOption(std::string_view name) {
  for (const char* r : {"--background", "--side-background", "--target", "--target-map", "--profile", "--side-profile",
                        "--profiles-dir", "--rig", "--rig-map"}) {
    if (name == r) return true;
  }
  return false;
}

std::string OptionName(const std::vector<std::string>& group) { return group[0].substr(0, group[0].find('=')); }

std::string Trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1));
}

Status ValidateName(const std::string& name, const std::string& origin) {
  const bool bad_char = std::any_of(name.begin(), name.end(), [](char c) { return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 32; });
  if (name.empty() || name[0] == '.' || bad_char) {
    return DataError(origin + ": clip name '" + name + "': must be non-empty, not start with '.', and hold no '/' or control character");
  }
  return Status::Ok();
}

bool IsVideoFile(const fs::path& p) {
  const std::string ext = [&] {
    std::string e = p.extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
  }();
  for (const char* v : {".mp4", ".avi", ".mkv", ".webm", ".mov"}) {
    if (ext == v) return true;
  }
  return false;
}

}  // namespace

bool LooksLikeOption(const std::string& t) {
  return t.size() > 1 && t[0] == '-' && !(std::isdigit(static_cast<unsigned char>(t[1])) || t[1] == '.');
}

// Capture options cut into groups: an option and the values after it ("--height 1.8",
// "--target=unity", "-q"). Fails on a value that no option precedes (a stray input path).
StatusOr<std::vector<std::vector<std::string>>> GroupOptions(const std::vector<std::string>& tokens) {
  std::vector<std::vector<std::string>> groups;
  for (const std::string& t : tokens) {
    if (LooksLikeOption(t)) {
      const std::string name = t.substr(0, t.find('='));
      if (IsReservedCaptureOption(name)) {
        return InvalidArgumentError("capture option " + name +
                                    ": set by batch capture itself (it writes NAME.bvh, NAME.glb, NAME.report.json in --out; "
                                    "the side video comes from the manifest)");
      }
      groups.push_back({t});
    } else if (groups.empty()) {
      return InvalidArgumentError("capture options: '" + t + "' is not an option (the videos come from --manifest or --folder)");
    } else {
      groups.back().push_back(t);
    }
  }
  return groups;
}

// The job's options: every shared one the line does not override, then the line's.
std::vector<std::string> MergeOptions(const std::vector<std::vector<std::string>>& shared,
                                      const std::vector<std::vector<std::string>>& own) {
  std::vector<std::string> out;
  for (const auto& g : shared) {
    const bool overridden = std::any_of(own.begin(), own.end(), [&](const auto& o) { return OptionName(o) == OptionName(g); });
    if (!overridden) out.insert(out.end(), g.begin(), g.end());
  }
  for (const auto& g : own) out.insert(out.end(), g.begin(), g.end());
  return out;
}

// Splits a manifest line's options at blanks; "double quotes" keep blanks in a value.
std::vector<std::string> SplitOptions(std::string_view s) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : s) {
    if (c == '"') {
      quoted = !quoted;
      any = true;
    } else if (!quoted && std::isspace(static_cast<unsigned char>(c))) {
      if (any) out.push_back(std::move(cur));
      cur.clear();
      any = false;
    } else {
      cur += c;
      any = true;
    }
  }
  if (any) out.push_back(std::move(cur));
  return out;
}

StatusOr<std::vector<CaptureItem>> LoadCaptureManifest(const fs::path& manifest) {
  std::ifstream in(manifest);
  if (!in) return NotFoundError("manifest '" + manifest.string() + "': cannot open");
  const fs::path base = fs::absolute(manifest).parent_path();
  auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : (base / p).lexically_normal(); };
  std::vector<CaptureItem> items;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::string origin = "manifest '" + manifest.string() + "' line " + std::to_string(number);
    std::vector<std::string> fields;
    for (size_t start = 0;;) {
      const size_t tab = line.find('\t', start);
      fields.push_back(Trim(std::string_view(line).substr(start, tab == std::string::npos ? std::string::npos : tab - start)));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    if (fields.size() < 2 || fields.size() > 4 || fields[1].empty()) {
      return DataError(origin + ": expected name <TAB> front_video [<TAB> side_video [<TAB> options]], got " +
                       std::to_string(fields.size()) + " tab-separated field(s)");
    }
    CaptureItem item;
    item.name = fields[0];
    item.origin = origin;
    GEOMOCAP_RETURN_IF_ERROR(ValidateName(item.name, origin));
    item.front = resolve(fields[1]);
    if (fields.size() > 2 && !fields[2].empty() && fields[2] != "-") item.side = resolve(fields[2]);
    if (fields.size() > 3) {
      std::vector<std::string> options = SplitOptions(fields[3]);
      auto groups = GroupOptions(options);
      if (!groups.ok()) return DataError(origin + ": " + groups.status().message());
      for (auto& g : *groups) {
        const std::string name = OptionName(g);
        if (!IsPathCaptureOption(name)) continue;
        // "--opt value" or "--opt=value": a relative value that exists beside the manifest is that file.
        const bool inline_value = g[0].size() > name.size();
        if (!inline_value && g.size() < 2) continue;
        const std::string v = inline_value ? g[0].substr(name.size() + 1) : g[1];
        if (v.empty() || fs::path(v).is_absolute() || !fs::exists(base / v)) continue;
        const std::string resolved = (base / v).lexically_normal().string();
        if (inline_value) {
          g[0] = name + "=" + resolved;
        } else {
          g[1] = resolved;
        }
      }
      for (auto& g : *groups) item.options.insert(item.options.end(), g.begin(), g.end());
    }
    items.push_back(std::move(item));
  }
  return items;
}

StatusOr<std::vector<CaptureItem>> ListCaptureFolder(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return NotFoundError("--folder '" + folder.string() + "': not a folder");
  std::vector<CaptureItem> items;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const fs::path& p = entry.path();
    if (p.filename().string()[0] == '.' || !entry.is_regular_file(ec) || !IsVideoFile(p)) continue;
    CaptureItem item;
    item.name = p.stem().string();
    item.front = fs::absolute(p);
    item.origin = "'" + p.string() + "'";
    GEOMOCAP_RETURN_IF_ERROR(ValidateName(item.name, item.origin));
    items.push_back(std::move(item));
  }
  if (ec) return IoError("--folder '" + folder.string() + "': " + ec.message());
  return items;
}

// "i/N", 0-based: this process takes the items whose sorted index k has k % N == i.
bool ParseShard(const std::string& s, size_t* index, size_t* count) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos) return false;
  auto number = [](std::string_view t, size_t* v) {
    if (t.empty() || t.size() > 9) return false;
    for (char c : t) {
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    }
    *v = static_cast<size_t>(std::stoul(std::string(t)));
    return true;
  };
  return number(std::string_view(s).substr(0, slash), index) && number(std::string_view(s).substr(slash + 1), count) &&
         *count >= 1 && *index < *count;
}

}  // namespace geomocap::cli

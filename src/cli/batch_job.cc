#include "batch_job.h"

#include <unistd.h>

#include <fstream>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

namespace geomocap::cli {

namespace fs = std::filesystem;

ClipPaths PathsFor(const fs::path& out, const std::string& name) {
  return {out / (name + ".bvh"), out / (name + ".glb"), out / (name + ".report.json"), out / (name + ".log"), out / (name + ".done")};
}

void ReadReportFigures(const fs::path& report, ClipOutcome* o) {
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return;
  auto get = [](const nlohmann::json& obj, const char* key) {
    return obj.is_object() && obj.contains(key) && obj[key].is_number_integer() ? obj[key].get<long>() : -1L;
  };
  o->frames = get(j, "frames");
  if (j.contains("summary")) {
    o->lost = get(j["summary"], "silhouette_lost_frames");
    o->merged = get(j["summary"], "merged_frames");
    o->inferred = get(j["summary"], "inferred_frames");
  }
}

void RemoveJobLeftovers(const fs::path& out, const std::string& name) {
  const pid_t pid = ::getpid();
  const ClipPaths p = PathsFor(out, name);
  std::error_code ec;
  for (const fs::path& f : {p.bvh, p.glb, p.report, p.done}) fs::remove(f, ec);
  std::vector<std::string> prefixes;
  for (const fs::path& f : {p.bvh, p.glb, p.report}) prefixes.push_back("." + f.stem().string() + ".tmp-" + std::to_string(pid) + "-");
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string file = entry.path().filename().string();
    for (const std::string& prefix : prefixes) {
      if (file.rfind(prefix, 0) == 0) fs::remove(entry.path(), ec);
    }
  }
}

std::string ExecutablePath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./:,@") == std::string::npos) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace geomocap::cli

// geomocap check: is a BVH or glTF/GLB clip sound before importing it (check/clip_check.h
// says what is checked and why).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "common.h"
#include "geomocap/check/clip_check.h"

#ifndef GEOMOCAP_SOURCE_DIR
#define GEOMOCAP_SOURCE_DIR "."
#endif

namespace geomocap::cli {
namespace {

struct CheckArgs {
  std::string file;
  std::string format = "text";
  bool quiet = false;
  bool strict = false;
  bool no_validator = false;
  check::ClipCheckOptions options;
};

// The first executable `name` on $PATH, or empty.
std::filesystem::path FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / name;
    std::error_code ec;
    const auto perms = std::filesystem::status(candidate, ec).permissions();
    if (!ec && std::filesystem::is_regular_file(candidate, ec) && (perms & std::filesystem::perms::owner_exec) != std::filesystem::perms::none) {
      return candidate;
    }
  }
  return {};
}

int RunCheck(const CheckArgs& args) {
  check::ClipCheckOptions options = args.options;
  if (!args.no_validator) {
    options.node = FindOnPath("node");
    const char* env = std::getenv("GEOMOCAP_GLTF_VALIDATOR");
    options.validator_module = env != nullptr && *env != '\0' ? std::filesystem::path(env)
                                                              : std::filesystem::path(GEOMOCAP_SOURCE_DIR "/tests/js/node_modules/gltf-validator");
  }
  const bool json = args.format == "json";
  auto report = check::CheckClipFile(args.file, options);
  if (!report.ok()) {
    Fail("check", report.status());
    if (json && !args.quiet) {
      const nlohmann::ordered_json j = {{"file", args.file}, {"passed", false}, {"error", report.status().message()}};
      std::printf("%s\n", j.dump(2).c_str());
    }
    return report.status().code() == StatusCode::kInvalidArgument && report.status().message().starts_with("check options") ? kExitUsage
                                                                                                                           : kExitFailure;
  }
  if (args.quiet) {
    for (const check::CheckIssue& i : report->issues) {
      if (i.severity == check::IssueSeverity::kError || args.strict) {
        std::fprintf(stderr, "%s: %s: %s\n", args.file.c_str(), i.severity == check::IssueSeverity::kError ? "error" : "warning",
                     i.message.c_str());
      }
    }
  } else {
    const std::string out = json ? check::FormatClipCheckJson(*report, args.strict) : check::FormatClipCheckText(*report, args.strict);
    std::fputs(out.c_str(), stdout);
  }
  return report->Passed(args.strict) ? kExitOk : kExitFailure;
}

}  // namespace

void AddCheckCommand(CLI::App& app, Runner* runner) {
  auto args = std::make_shared<CheckArgs>();
  check::ClipCheckOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Check a BVH or glTF/GLB clip before importing it: structure, frames, NaN/Inf values, quaternion norms (glTF), flipped bones, "
      "foot contact and skating, and the Khronos glTF validator when installed. Exit 0 no error, 1 errors or an unreadable file, 2 usage");
  cmd->add_option("file", args->file, "A .bvh, .glb, .gltf, .vrm or .vrma (recognised by content)")->required();
  cmd->add_option("--map", o.map, "Bone map for finding the feet: a rigs/maps/*.json file, or auto")->capture_default_str();
  cmd->add_option("--animation", o.animation, "Which of a glTF's animations to check for flips and feet")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--format", args->format, "Report format on stdout")->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No report: only the exit code, and errors on stderr");
  cmd->add_flag("--strict", args->strict, "Warnings (flips, skating, non-unit quaternions, the validator's warnings) fail too");
  cmd->add_flag("--no-validator", args->no_validator, "Do not run the Khronos glTF validator even when installed");
  cmd->add_option("--flip-deg", o.flip_deg, "A joint turning more than this between frames is a flip (degrees)")->capture_default_str();
  cmd->add_option("--contact-height", o.contact_height_m, "A foot within this of the ground is in contact (metres)")->capture_default_str();
  cmd->add_option("--skate-distance", o.skate_distance_m, "A contact foot moving more than this per 1/20 s skates (metres)")->capture_default_str();
  cmd->add_option("--units-per-metre", o.units_per_metre, "A BVH's unit (100: centimetres); 0 guesses it from the standing height")
      ->capture_default_str();
  cmd->callback([args, runner] { *runner = [args] { return RunCheck(*args); }; });
}

}  // namespace geomocap::cli

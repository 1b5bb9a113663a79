#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "check_util.h"

namespace geomocap::check {
namespace {

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// CommonJS, so require() takes the package folder; no single quotes (shell-quoted).
constexpr const char* kValidatorScript =
    "const v = require(process.argv[1]); const fs = require(\"fs\"); const path = require(\"path\");"
    "const file = process.argv[2];"
    "v.validateBytes(new Uint8Array(fs.readFileSync(file)), {uri: path.basename(file), maxIssues: 0, writeTimestamp: false,"
    "  externalResourceFunction: (uri) => fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)))"
    "    .then((d) => new Uint8Array(d))})"
    ".then((r) => process.stdout.write(JSON.stringify(r.issues)),"
    "      (e) => process.stdout.write(JSON.stringify({refused: String(e)})));";

}  // namespace

void RunValidator(const std::filesystem::path& path, const ClipCheckOptions& options, ClipCheckReport* r) {
  using V = ClipCheckReport::Validator;
  std::error_code ec;
  if (options.node.empty() || options.validator_module.empty()) {
    r->validator = {V::State::kNotInstalled, options.node.empty() ? "node not found" : "no gltf-validator package given"};
    return;
  }
  if (!std::filesystem::exists(options.validator_module / "package.json", ec)) {
    r->validator = {V::State::kNotInstalled, options.validator_module.string() + " not found"};
    return;
  }
  const std::string command = ShellQuote(options.node.string()) + " -e " + ShellQuote(kValidatorScript) + " " +
                              ShellQuote(std::filesystem::absolute(options.validator_module, ec).string()) + " " +
                              ShellQuote(std::filesystem::absolute(path, ec).string()) + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    r->validator = {V::State::kFailed, "could not start " + options.node.string()};
    return;
  }
  std::string output;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) output.append(buf.data(), n);
  ::pclose(pipe);
  const nlohmann::json issues = nlohmann::json::parse(output, nullptr, /*allow_exceptions=*/false);
  if (!issues.is_object()) {
    r->validator = {V::State::kFailed, output.substr(0, output.find('\n'))};
    return;
  }
  if (issues.contains("refused")) {
    r->validator = {V::State::kRan, "refused"};
    r->validator.errors = 1;
    AddIssue(r, IssueSeverity::kError, "validator", "Khronos validator refused the file: " + issues["refused"].get<std::string>());
    return;
  }
  r->validator.state = V::State::kRan;
  r->validator.errors = issues.value("numErrors", 0);
  r->validator.warnings = issues.value("numWarnings", 0);
  r->validator.infos = issues.value("numInfos", 0);
  r->validator.hints = issues.value("numHints", 0);
  int listed = 0;
  for (const nlohmann::json& m : issues.value("messages", nlohmann::json::array())) {
    const int severity = m.value("severity", 3);
    if (severity > 1 || listed++ >= options.max_listed) continue;
    AddIssue(r, severity == 0 ? IssueSeverity::kError : IssueSeverity::kWarning, "validator",
             "Khronos validator " + m.value("code", std::string("?")) + " at " + m.value("pointer", std::string("(file)")) + ": " +
                 m.value("message", std::string()));
  }
  const int serious = r->validator.errors + r->validator.warnings;
  if (serious > listed) {
    AddIssue(r, r->validator.errors > 0 ? IssueSeverity::kError : IssueSeverity::kWarning, "validator",
             "Khronos validator: " + std::to_string(serious - std::min(listed, serious)) + " more error(s)/warning(s) not listed");
  }
}

}  // namespace geomocap::check

#include "common.h"

#include <string>

namespace geomocap::cli {

std::string CutMessage(std::string_view message, std::size_t max_bytes) {
  if (message.size() <= max_bytes) return std::string(message);
  std::size_t end = max_bytes;
  // Back to the start of a UTF-8 sequence: continuation bytes are 10xxxxxx.
  while (end > 0 && (static_cast<unsigned char>(message[end]) & 0xC0) == 0x80) --end;
  return std::string(message.substr(0, end)) + " ... (" + std::to_string(message.size() - end) + " more bytes)";
}

namespace {

int Report(std::string_view command, const Status& status, std::FILE* out, int code) {
  const std::string text = CutMessage(status.message());
  std::fprintf(out, "geomocap %.*s: error: %s\n", static_cast<int>(command.size()), command.data(), text.c_str());
  return code;
}

}  // namespace

int Fail(std::string_view command, const Status& status, std::FILE* out) { return Report(command, status, out, kExitFailure); }

int Usage(std::string_view command, const Status& status, std::FILE* out) { return Report(command, status, out, kExitUsage); }

void Warn(std::string_view command, std::string_view message, std::FILE* out) {
  const std::string text = CutMessage(message);
  std::fprintf(out, "%.*s: warning: %s\n", static_cast<int>(command.size()), command.data(), text.c_str());
}

Status CheckFrameSize(const std::string& what, cv::Size size) {
  if (size.width >= kMinFrameSide && size.height >= kMinFrameSide) return Status::Ok();
  return DataError(what + ": " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                   " pixels is too small to capture a person from (at least " + std::to_string(kMinFrameSide) + "x" +
                   std::to_string(kMinFrameSide) + ")");
}

}  // namespace geomocap::cli

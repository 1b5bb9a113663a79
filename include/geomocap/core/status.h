// Status and StatusOr: how data, I/O and configuration errors cross module boundaries.
//
// No exception crosses geomocap's public API. A failing call returns a Status whose message
// names the input (file, line, frame, field) and what is wrong, so that the CLI can print it
// as is. Shaped after Draco's status.h / status_or.h and absl::Status.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace geomocap {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller passed something malformed (options, sizes)
  kNotFound,         // a file, glob or named entity does not exist
  kDataError,        // an input file exists but its content is wrong
  kIoError,          // reading or writing failed at the OS level
  kUnsupported,      // valid input that this build cannot handle
  kCancelled,        // the user interrupted the run
  kInternal,         // a bug: an invariant of geomocap itself did not hold
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "<code name>: <message>", or "ok".
  std::string ToString() const;

  // Prefixes context ("frame 12: ") to the message, keeping the code. No-op on ok.
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgumentError(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFoundError(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status DataError(std::string m) { return {StatusCode::kDataError, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status UnsupportedError(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status CancelledError(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// Either a value or a non-ok Status.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const Status& status) : status_(status) {  // NOLINT: implicit by design
    if (status_.ok()) status_ = InternalError("StatusOr constructed from an ok Status without a value");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  // Precondition: ok().
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace geomocap

#define GEOMOCAP_STATUS_CONCAT_INNER(a, b) a##b
#define GEOMOCAP_STATUS_CONCAT(a, b) GEOMOCAP_STATUS_CONCAT_INNER(a, b)

// Returns from the enclosing function when `expr` (a Status) is not ok.
#define GEOMOCAP_RETURN_IF_ERROR(expr)                 \
  do {                                                 \
    ::geomocap::Status geomocap_status_ = (expr);      \
    if (!geomocap_status_.ok()) return geomocap_status_; \
  } while (false)

// `lhs = value of expr` (a StatusOr), or returns its Status from the enclosing function.
#define GEOMOCAP_ASSIGN_OR_RETURN(lhs, expr) \
  GEOMOCAP_ASSIGN_OR_RETURN_IMPL(GEOMOCAP_STATUS_CONCAT(geomocap_statusor_, __LINE__), lhs, expr)
#define GEOMOCAP_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                   \
  if (!tmp.ok()) return tmp.status();                  \
  lhs = std::move(tmp).value()

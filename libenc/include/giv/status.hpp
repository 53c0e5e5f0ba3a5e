// Encoder error model: Status / StatusOr, no exceptions across the libenc API.
#ifndef GIV_STATUS_HPP
#define GIV_STATUS_HPP

#include <string>
#include <utility>
#include <variant>

namespace giv {

enum class StatusCode {
  kOk,
  kInvalidArgument,
  kIoError,
  kBadMesh,
  kUnsupported,
  kCodecError,
  kInternal
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status ok() { return Status(); }
  bool is_ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

template <typename T>
class StatusOr {
 public:
  StatusOr(Status s) : v_(std::move(s)) {}     // NOLINT: implicit by design
  StatusOr(T value) : v_(std::move(value)) {}  // NOLINT
  bool is_ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return is_ok() ? kOk : std::get<Status>(v_);
  }
  T& value() { return std::get<T>(v_); }
  const T& value() const { return std::get<T>(v_); }

 private:
  std::variant<Status, T> v_;
};

#define GIV_RETURN_IF_ERROR(expr)                 \
  do {                                            \
    ::giv::Status giv_status_ = (expr);           \
    if (!giv_status_.is_ok()) return giv_status_; \
  } while (0)

}  // namespace giv

#endif  // GIV_STATUS_HPP

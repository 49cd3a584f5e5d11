#include "rtls/serve/error_log.hpp"

#include <fmt/format.h>

#include "rtls/serve/text.hpp"

namespace rtls::serve {

std::string ErrorLog::note(std::string_view kind, std::string_view message, double now) {
  std::string text = printable(message, kMaxMessage);
  std::lock_guard lock(mutex_);
  ErrorKind* k = nullptr;
  for (auto& e : kinds_)
    if (e.name == kind) k = &e;
  if (k == nullptr) {
    if (kinds_.size() >= kMaxKinds) return "";
    k = &kinds_.emplace_back();
    k->name = std::string(kind);
  }
  ++k->count;
  k->recent.push_back({now, text});
  if (k->recent.size() > kRecent) k->recent.pop_front();
  if (now - k->last_logged < interval_) {
    ++k->suppressed;
    return "";
  }
  std::string line = fmt::format("{}: {}", kind, text);
  if (k->suppressed > 0) line += fmt::format(" ({} more since the last line of this kind)", k->suppressed);
  k->suppressed = 0;
  k->last_logged = now;
  return line;
}

std::vector<ErrorKind> ErrorLog::snapshot() const {
  std::lock_guard lock(mutex_);
  return kinds_;
}

}  // namespace rtls::serve

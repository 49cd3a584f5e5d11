// libFuzzer target: JSON-lines ingest. Any input must decode without a crash, sanitizer report or
// exception; every non-blank line is either delivered or counted; every delivered message encodes
// back to JSON that decodes to exactly the same epoch.
#include <string>

#include "fuzz_common.hpp"

namespace {

struct Context {
  uint64_t seen = 0;
};

void sink(void* context, rtls::serve::WireMessage& m) {
  ++static_cast<Context*>(context)->seen;
  if (m.epoch.count() > rtls::serve::kMaxEpochMeasurements || m.epoch.tag.empty()) std::abort();
  rtls::serve::WireMessage again;
  std::string error;
  const std::string line = rtls::serve::encode_json(m.epoch, m.complete, rtls::fuzz::site());
  if (rtls::serve::decode_json_message(line, rtls::fuzz::site(), again, error) != rtls::serve::WireStatus::kOk)
    std::abort();
  if (again.complete != m.complete) std::abort();
  rtls::fuzz::require_same(m.epoch, again.epoch);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Context context;
  rtls::serve::DecodeCounts counts;
  rtls::serve::decode_json_lines(text, rtls::fuzz::site(), sink, &context, counts);
  uint64_t lines = 0;  // non-blank lines, counted independently of the decoder
  for (size_t start = 0; start <= text.size();) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") != std::string_view::npos) ++lines;
    start = end + 1;
  }
  if (counts.messages != context.seen || counts.messages + counts.rejected() != lines) std::abort();
  if (counts.rejected() > 0 && counts.first_error.empty()) std::abort();
  return 0;
}

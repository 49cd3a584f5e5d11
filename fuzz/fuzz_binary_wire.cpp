// libFuzzer target: binary ingest. Any datagram must decode without a crash or sanitizer report; a
// non-empty input is delivered or counted; every delivered record encodes back to a record that
// decodes to exactly the same epoch (binary values are float32 already, so the round trip is exact).
#include <vector>

#include "fuzz_common.hpp"

namespace {

struct Context {
  uint64_t seen = 0;
};

void check(void*, rtls::serve::WireMessage& m) {
  if (m.epoch.count() > rtls::serve::kMaxEpochMeasurements || m.epoch.tag.empty()) std::abort();
}

void sink(void* context, rtls::serve::WireMessage& m) {
  ++static_cast<Context*>(context)->seen;
  check(nullptr, m);
  std::vector<uint8_t> buffer;
  rtls::serve::begin_binary(buffer);
  if (!rtls::serve::append_binary(buffer, m.epoch, m.complete)) std::abort();
  rtls::serve::end_binary(buffer);
  struct Again {
    rtls::serve::WireMessage message;
    int n = 0;
  } again;
  rtls::serve::DecodeCounts counts;
  rtls::serve::decode_binary(
      buffer, rtls::fuzz::site(),
      [](void* c, rtls::serve::WireMessage& x) {
        auto* a = static_cast<Again*>(c);
        a->message = x;
        ++a->n;
      },
      &again, counts);
  if (again.n != 1 || counts.rejected() != 0 || again.message.complete != m.complete) std::abort();
  rtls::fuzz::require_same(m.epoch, again.message.epoch);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Context context;
  rtls::serve::DecodeCounts counts;
  rtls::serve::decode_binary({data, size}, rtls::fuzz::site(), sink, &context, counts);
  if (counts.messages != context.seen) std::abort();
  if (counts.messages + counts.rejected() == 0 && size > 0 && !(size == 8 && data[6] == 0 && data[7] == 0))
    std::abort();  // only an empty datagram (header with 0 records) may yield nothing
  if (counts.rejected() > 0 && counts.first_error.empty()) std::abort();
  return 0;
}

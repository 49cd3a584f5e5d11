// Writes the seed corpus of the wire fuzzers (scripts/fuzz.sh runs it): valid messages of every form
// made with the library's own encoders, so the seeds follow the format whenever it changes.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fuzz_common.hpp"

namespace {

void write(const std::filesystem::path& p, const void* data, size_t size) {
  std::ofstream(p, std::ios::binary)
      .write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds DIR (writes DIR/json_wire and DIR/binary_wire)\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir / "json_wire");
  std::filesystem::create_directories(dir / "binary_wire");
  using rtls::Epoch;
  Epoch full;
  full.t = 1765670400.25;
  full.tag = "FF1";
  full.ranges = {{0, 4.25, 0.0625, 1.0, 0.5}, {1, 7.5, 0.0}, {3, 3.0, 0.1}};
  full.tdoas = {{0, 2, -1.75, 0.03125}};
  full.aoas = {{4, -0.5, 1.25, 0.015625, 2.0}};
  rtls::LinkDiagnostics d0, d2;
  d0.anchor = 0;
  d0.fp_ampl1 = 9472;
  d0.fp_ampl2 = 11264;
  d0.fp_ampl3 = 8192;
  d0.cir_power = 3584;
  d0.rxpacc = 1016;
  d0.std_noise = 48;
  d2.anchor = 2;
  d2.snr = 42.5;
  d2.power_dif = -1.25;
  full.diagnostics = {d0, d2};
  Epoch range, tdoa, aoa;
  range.t = tdoa.t = aoa.t = 1.5;
  range.tag = tdoa.tag = aoa.tag = "T1";
  range.ranges = {{0, 4.2, 0.05}};
  range.diagnostics = {d0};
  tdoa.tdoas = {{0, 1, 0.3, 0.0}};
  aoa.aoas = {{4, 0.7, 1.4, 0.01}};
  const auto& site = rtls::fuzz::site();
  const std::string lines[] = {
      rtls::serve::encode_json(full, true, site),
      rtls::serve::encode_json(full, false, site),
      rtls::serve::encode_json(range, false, site),
      rtls::serve::encode_json(tdoa, false, site),
      rtls::serve::encode_json(aoa, false, site),
      rtls::serve::encode_json(range, false, site) + "\n" + rtls::serve::encode_json(tdoa, false, site) +
          "\r\n",
      R"({"t":1,"tag":7,"type":"range","anchor":7,"range":1e999})",
  };
  int n = 0;
  for (const auto& l : lines) write(dir / "json_wire" / ("seed" + std::to_string(n++)), l.data(), l.size());
  std::vector<uint8_t> b;
  n = 0;
  for (const auto* group : {&full, &range, &tdoa, &aoa}) {
    rtls::serve::begin_binary(b);
    rtls::serve::append_binary(b, *group, true);
    rtls::serve::append_binary(b, full, false);
    rtls::serve::end_binary(b);
    write(dir / "binary_wire" / ("seed" + std::to_string(n++)), b.data(), b.size());
  }
  std::cout << "seeds written to " << dir.string() << "\n";
  return 0;
}

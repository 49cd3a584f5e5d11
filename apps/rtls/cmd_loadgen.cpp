// rtls loadgen: a bounded load generator for rtls serve. It sends paced UDP datagrams of synthetic
// epochs (docs/formats.md §Ingest) to a loopback address only, for at most --duration seconds and
// --max-epochs epochs, and with --http reads GET /api/health before and after to report what the
// server made of them (docs/server.md).
#include <fmt/format.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/models/tdoa_model.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/wire.hpp"

namespace rtls::cli {
namespace {

namespace asio = boost::asio;
namespace http = boost::beast::http;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct LoadgenArgs {
  std::string target, http, anchors, format = "binary", measurement = "range";
  int tags = 10, batch = 1;
  double rate = 1000.0, duration = 10.0, sigma = 0.05, settle = 0.5;
  int64_t max_epochs = 100000;
  uint64_t seed = 1;
};

struct Endpoint {
  asio::ip::address address;
  uint16_t port = 0;
};

/// host:port (host numeric, "localhost", or [v6]) that must be a loopback address.
Endpoint loopback_endpoint(const std::string& text, const char* option) {
  serve::HostPort hp = serve::split_host_port(text, option, -1, 1);
  if (hp.host == "localhost") hp.host = "127.0.0.1";
  boost::system::error_code ec;
  Endpoint e;
  e.address = asio::ip::make_address(hp.host, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: '{}' is not a numeric address", option, hp.host));
  if (!e.address.is_loopback())
    throw std::runtime_error(fmt::format(
        "{}: {} is not a loopback address (rtls loadgen only sends to 127.0.0.0/8 or ::1)", option, hp.host));
  e.port = static_cast<uint16_t>(hp.port);
  return e;
}

/// Tags move on smooth bounded paths inside the anchors' box: per axis c + a·sin(ωt + φ) with a
/// random amplitude, phase and ω chosen for about 1 m/s (z moves slowly). No memory per time step, so
/// any number of tags and any duration cost the same.
class Movers {
 public:
  Movers(const AnchorSet& anchors, int tags, uint64_t seed) {
    Vec3 lo = anchors.position(0), hi = lo;
    for (int i = 1; i < anchors.size(); ++i) {
      lo = lo.cwiseMin(anchors.position(i));
      hi = hi.cwiseMax(anchors.position(i));
    }
    for (int k = 0; k < 3; ++k)
      if (hi(k) - lo(k) < 1.0) {
        lo(k) -= 0.5;
        hi(k) += 0.5;
      }
    centre_ = 0.5 * (lo + hi);
    half_ = 0.5 * (hi - lo);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < tags; ++i) {
      Path p;
      for (int k = 0; k < 3; ++k) {
        p.amplitude(k) = half_(k) * (0.3 + 0.6 * u(rng));
        p.omega(k) = (k == 2 ? 0.05 : 0.7) / std::max(p.amplitude(k), 0.1);
        p.phase(k) = 2.0 * kPi * u(rng);
      }
      paths_.push_back(p);
    }
  }
  Vec3 position(int tag, double t) const {
    const Path& p = paths_[static_cast<size_t>(tag)];
    Vec3 x;
    for (int k = 0; k < 3; ++k) x(k) = centre_(k) + p.amplitude(k) * std::sin(p.omega(k) * t + p.phase(k));
    return x;
  }

 private:
  struct Path {
    Vec3 amplitude, omega, phase;
  };
  Vec3 centre_, half_;
  std::vector<Path> paths_;
};

/// GET /api/health with a 3 s overall timeout; nullopt and `error` set on any failure.
std::optional<json> get_health(const Endpoint& server, std::string& error) {
  asio::io_context io;
  boost::beast::tcp_stream stream(io);
  http::request<http::empty_body> req{http::verb::get, "/api/health", 11};
  req.set(http::field::host, fmt::format("{}:{}", server.address.to_string(), server.port));
  req.set(http::field::user_agent, "rtls-loadgen");
  boost::beast::flat_buffer buffer;
  http::response<http::string_body> res;
  boost::system::error_code result = asio::error::would_block;
  stream.expires_after(std::chrono::seconds(3));
  stream.async_connect(
      asio::ip::tcp::endpoint(server.address, server.port), [&](boost::system::error_code ec) {
        if (ec) {
          result = ec;
          return;
        }
        http::async_write(stream, req, [&](boost::system::error_code wec, size_t) {
          if (wec) {
            result = wec;
            return;
          }
          http::async_read(stream, buffer, res, [&](boost::system::error_code rec, size_t) { result = rec; });
        });
      });
  io.run();
  if (result) {
    error = fmt::format("GET /api/health: {}", result.message());
    return std::nullopt;
  }
  if (res.result() != http::status::ok) {
    error = fmt::format("GET /api/health: HTTP {}", res.result_int());
    return std::nullopt;
  }
  json j = json::parse(res.body(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "GET /api/health: the answer is not a JSON object";
    return std::nullopt;
  }
  return j;
}

/// The server's count of fixes made, from /api/health "counters" (first of the names it may use).
std::optional<double> fixes_counter(const json& health) {
  const auto c = health.find("counters");
  if (c == health.end() || !c->is_object()) return std::nullopt;
  for (const char* key : {"fixes", "fixes_total", "fixes_published"}) {
    const auto it = c->find(key);
    if (it != c->end() && it->is_number()) return it->get<double>();
  }
  return std::nullopt;
}

void check_args(const LoadgenArgs& a) {
  if (a.format != "binary" && a.format != "json") throw std::runtime_error("--format must be binary or json");
  if (a.measurement != "range" && a.measurement != "tdoa")
    throw std::runtime_error("--measurement must be range or tdoa");
  if (a.tags < 1 || a.tags > 1000000) throw std::runtime_error("--tags must be 1 … 1000000");
  if (!(a.rate > 0.0 && a.rate <= 1e7)) throw std::runtime_error("--rate must be in (0, 1e7] epochs/s");
  if (!(a.duration > 0.0 && a.duration <= 3600.0))
    throw std::runtime_error("--duration must be in (0, 3600] s");
  if (a.max_epochs < 1 || a.max_epochs > 1000000000) throw std::runtime_error("--max-epochs must be 1 … 1e9");
  if (a.batch < 1 || a.batch > 10000) throw std::runtime_error("--batch must be 1 … 10000");
  if (!(a.sigma >= 0.0)) throw std::runtime_error("--sigma must be >= 0");
}

AnchorSet load_anchors(const LoadgenArgs& a) {
  io::Diagnostics diag = make_diagnostics(true);
  AnchorSet anchors = io::read_anchors(a.anchors, diag);
  const int min_anchors = a.measurement == "tdoa" ? 4 : 3;
  if (anchors.size() < min_anchors)
    throw std::runtime_error(fmt::format("{}: {} anchors, {} needs at least {}", a.anchors, anchors.size(),
                                         a.measurement, min_anchors));
  if (anchors.size() > kMaxMeasurements)
    throw std::runtime_error(fmt::format("{}: {} anchors is more than one epoch may hold ({})", a.anchors,
                                         anchors.size(), kMaxMeasurements));
  return anchors;
}

// Epoch k of the load: tag k mod tags, at its mover's position, with noisy ranges or one blink's TDOAs.
class EpochMaker {
 public:
  EpochMaker(const LoadgenArgs& a, const AnchorSet& anchors)
      : a_(a),
        anchors_(anchors),
        movers_(anchors, a.tags, a.seed),
        rng_(a.seed ^ 0x9e3779b97f4a7c15ull),
        noise_(0.0, a.sigma),
        tdoa_(a.measurement == "tdoa"),
        t0_(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()) {}

  const Epoch& make(int64_t k) {
    const int tag = static_cast<int>(k % a_.tags);
    const double ts = static_cast<double>(k) / a_.rate;
    const Vec3 p = movers_.position(tag, ts);
    epoch_.clear();
    epoch_.t = t0_ + ts;
    epoch_.tag = fmt::format("LG{}", tag);
    if (!tdoa_) {
      for (int i = 0; i < anchors_.size(); ++i)
        epoch_.ranges.push_back(
            {i, models::predict_range(p, anchors_.position(i)).value + noise_(rng_), a_.sigma});
    } else {  // one blink: arrival noise per anchor, differences against anchor 0 (correlated, σ√2)
      const double n0 = noise_(rng_);
      for (int i = 1; i < anchors_.size(); ++i)
        epoch_.tdoas.push_back(
            {0, i,
             models::predict_tdoa(p, anchors_.position(0), anchors_.position(i)).value + noise_(rng_) - n0,
             a_.sigma * std::sqrt(2.0)});
    }
    return epoch_;
  }

 private:
  const LoadgenArgs& a_;
  const AnchorSet& anchors_;
  const Movers movers_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  bool tdoa_;
  double t0_;
  Epoch epoch_;
};

struct SendStats {
  int64_t epochs = 0, measurements = 0, datagrams = 0, errors = 0, bytes = 0;
  double elapsed = 0;
};

// Sends a.batch epochs per datagram on the schedule of a.rate until the duration or max_epochs ends.
SendStats send_load(const LoadgenArgs& a, const Endpoint& target, const AnchorSet& anchors,
                    EpochMaker& maker) {
  const bool binary = a.format == "binary";
  asio::io_context io;
  asio::ip::udp::socket socket(io);
  socket.open(target.address.is_v4() ? asio::ip::udp::v4() : asio::ip::udp::v6());
  const asio::ip::udp::endpoint to(target.address, target.port);
  std::vector<uint8_t> datagram;
  std::string text;
  SendStats st;
  auto flush = [&] {
    boost::system::error_code ec;
    const size_t n = binary ? datagram.size() : text.size();
    socket.send_to(binary ? asio::buffer(datagram) : asio::buffer(text), to, 0, ec);
    ++st.datagrams;
    if (ec)
      ++st.errors;
    else
      st.bytes += static_cast<int64_t>(n);
  };
  const auto start = Clock::now();
  const auto stop_at =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.duration));
  const double interval = a.batch / a.rate;  // s between datagrams
  for (int64_t d = 0; st.epochs < a.max_epochs; ++d) {
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(static_cast<double>(d) * interval));
    if (due >= stop_at || Clock::now() >= stop_at) break;  // behind schedule still ends on time
    if (due > Clock::now()) std::this_thread::sleep_until(due);
    if (binary) serve::begin_binary(datagram);
    text.clear();
    int in_datagram = 0;
    for (int b = 0; b < a.batch && st.epochs < a.max_epochs; ++b) {
      const Epoch& epoch = maker.make(st.epochs);
      if (binary) {
        if (!serve::append_binary(datagram, epoch, true)) {  // full: send what we have, start another
          flush();
          serve::begin_binary(datagram);
          serve::append_binary(datagram, epoch, true);
        }
      } else {
        const std::string line = serve::encode_json(epoch, true, anchors);
        if (!text.empty() && text.size() + 1 + line.size() > serve::kMaxDatagram) {
          flush();
          text.clear();
        }
        if (!text.empty()) text += '\n';
        text += line;
      }
      ++in_datagram;
      ++st.epochs;
      st.measurements += epoch.count();
    }
    if (binary) serve::end_binary(datagram);
    if (in_datagram > 0) flush();
  }
  st.elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  return st;
}

// What the server reports after the load settled, against what it reported before.
json server_summary(const LoadgenArgs& a, const Endpoint& server, const std::optional<json>& before,
                    const std::string& error, double elapsed) {
  const auto t_before_done = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(a.settle));  // let the server drain its queues
  std::string after_error;
  const std::optional<json> after = get_health(server, after_error);
  json s = json::object();
  if (!error.empty()) s["error_before"] = error;
  if (!after_error.empty()) s["error_after"] = after_error;
  const double f0 = before ? fixes_counter(*before).value_or(kNaN) : kNaN;
  const double f1 = after ? fixes_counter(*after).value_or(kNaN) : kNaN;
  if (!std::isnan(f0) && !std::isnan(f1)) {
    const double span = elapsed + std::chrono::duration<double>(Clock::now() - t_before_done).count();
    s["fixes_before"] = f0;
    s["fixes_after"] = f1;
    s["fixes_delta"] = f1 - f0;
    s["fixes_per_s"] = (f1 - f0) / span;
  } else if (after) {
    s["note"] = "/api/health has no counters.fixes (or fixes_total)";
  }
  if (after) {
    if (const auto l = after->find("latency"); l != after->end() && l->is_object()) {
      s["latency"] = *l;
      for (const char* key : {"p50_ms", "p99_ms", "max_ms"})
        if (l->contains(key)) s[std::string("latency_") + key] = (*l)[key];
    }
    if (const auto c = after->find("counters"); c != after->end()) s["counters"] = *c;
  }
  return s;
}

int run(const LoadgenArgs& a) {
  const Endpoint target = loopback_endpoint(a.target, "--target");
  std::optional<Endpoint> server;
  if (!a.http.empty()) server = loopback_endpoint(a.http, "--http");
  check_args(a);
  const AnchorSet anchors = load_anchors(a);
  EpochMaker maker(a, anchors);
  std::string error;
  std::optional<json> before;
  if (server) before = get_health(*server, error);
  const SendStats st = send_load(a, target, anchors, maker);
  json summary = {
      {"target", a.target},
      {"format", a.format},
      {"measurement", a.measurement},
      {"tags", a.tags},
      {"sent_epochs", st.epochs},
      {"sent_measurements", st.measurements},
      {"datagrams", st.datagrams},
      {"bytes", st.bytes},
      {"send_errors", st.errors},
      {"elapsed_s", st.elapsed},
      {"target_rate", a.rate},
      {"send_rate", st.elapsed > 0 ? static_cast<double>(st.epochs) / st.elapsed : 0.0},
      {"measurements_per_s", st.elapsed > 0 ? static_cast<double>(st.measurements) / st.elapsed : 0.0}};
  if (server) summary["server"] = server_summary(a, *server, before, error, st.elapsed);
  std::cout << summary.dump(2) << "\n";
  return st.errors > 0 && st.errors == st.datagrams ? 1 : 0;
}

}  // namespace

void register_loadgen(CLI::App& app) {
  auto a = std::make_shared<LoadgenArgs>();
  auto* cmd = app.add_subcommand("loadgen",
                                 "send paced synthetic measurements to a local rtls serve (loopback only)");
  cmd->add_option("--target", a->target, "UDP ingest address HOST:PORT (loopback only)")->required();
  cmd->add_option("--http", a->http,
                  "the server's HTTP address HOST:PORT: read /api/health before and after");
  cmd->add_option("--anchors", a->anchors, "anchor file id,x,y,z (the server's site)")->required();
  cmd->add_option("--tags", a->tags, "number of simulated tags")->capture_default_str();
  cmd->add_option("--rate", a->rate, "epochs per second, all tags together")->capture_default_str();
  cmd->add_option("--duration", a->duration, "stop after this many seconds (≤ 3600)")->capture_default_str();
  cmd->add_option("--max-epochs", a->max_epochs, "stop after this many epochs")->capture_default_str();
  cmd->add_option("--format", a->format, "binary or json")->capture_default_str();
  cmd->add_option("--batch", a->batch, "epochs per datagram")->capture_default_str();
  cmd->add_option("--measurement", a->measurement, "range or tdoa")->capture_default_str();
  cmd->add_option("--sigma", a->sigma, "noise 1σ of ranges / arrivals, m")->capture_default_str();
  cmd->add_option("--seed", a->seed, "random seed (paths and noise)")->capture_default_str();
  cmd->add_option("--settle", a->settle, "s to wait after sending before the second /api/health")
      ->capture_default_str();
  cmd->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli

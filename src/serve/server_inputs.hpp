// The parts a Server owns (internal: server.cpp builds them, rest_api.cpp reads their counters).
#pragma once

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <mutex>
#include <thread>

#include "rtls/engine/live_engine.hpp"
#include "rtls/serve/georeference.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/http_server.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"
#include "rtls/serve/sources.hpp"
#include "rtls/serve/udp_ingest.hpp"
#include "rtls/serve/wire.hpp"
#include "rtls/serve/zone_event_store.hpp"

namespace rtls::serve {

namespace net = boost::asio;

struct Server::Inputs {
  net::io_context io{1};
  net::executor_work_guard<net::io_context::executor_type> work = net::make_work_guard(io);
  std::thread io_thread;
  net::steady_timer alert_timer{io};
  std::unique_ptr<History> history;
  std::unique_ptr<ZoneEventStore> zone_events;  // in the history's file, when there is one
  std::unique_ptr<engine::LiveEngine> engine;
  engine::LiveCounters final_engine;  // the engine's counters when stop() took it down
  std::unique_ptr<HttpServer> http;
  std::unique_ptr<Georeference> georeference;  // when the config places the site on the Earth
  std::unique_ptr<MqttClient> mqtt;
  std::unique_ptr<UdpIngest> udp;
  std::unique_ptr<SimSource> demo;
  std::unique_ptr<ReplaySource> replay;
  std::mutex decode_mutex;
  DecodeCounts decode[3];  ///< udp (unused: UdpIngest counts), mqtt, http
};

}  // namespace rtls::serve

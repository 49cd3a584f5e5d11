#include "cli/serve_security_support.hpp"

namespace rtls::test::security {

/// The lab site; `server_extra` goes into the server map (", token: x"), `rest` after everything.
std::string site_config(const std::string& server_extra, const std::string& rest) {
  std::string c = "site: {name: lab}\nanchors:\n";
  for (const auto& a : kAnchors) {
    char line[128];
    std::snprintf(line, sizeof line, "  - {id: %s, position: [%g, %g, %g]}\n", a.id, a.x, a.y, a.z);
    c += line;
  }
  c += "server: {listen: \"127.0.0.1:0\"" + server_extra + "}\n";
  c += "pipelines: [{solver: gn, filter: none}]\n";
  return c + rest;
}

std::string config_file(const std::string& name, const std::string& text) {
  return write_file("serve-security-" + name + ".yaml", text).string();
}

/// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

double range_to(const AnchorPos& a, double x, double y, double z) {
  return std::sqrt((x - a.x) * (x - a.x) + (y - a.y) * (y - a.y) + (z - a.z) * (z - a.z));
}

/// One complete epoch (exact ranges to all five anchors) as a JSON line; t as text ("1e308").
std::string epoch_line(const std::string& tag, const std::string& t, double x, double y, double z) {
  std::string s = "{\"t\": " + t + ", \"tag\": \"" + tag + "\", \"ranges\": [";
  for (size_t i = 0; i < kAnchors.size(); ++i) {
    if (i) s += ", ";
    s += std::string("{\"anchor\": \"") + kAnchors[i].id +
         "\", \"range\": " + num(range_to(kAnchors[i], x, y, z)) + "}";
  }
  return s + "]}";
}
std::string epoch_line(const std::string& tag, double t) { return epoch_line(tag, num(t)); }

/// The same epoch as single range measurements, one JSON line each (they go through epoch assembly);
/// the first `count` anchors.
std::string part_lines(const std::string& tag, const std::string& t, size_t count) {
  std::string s;
  for (size_t i = 0; i < count; ++i)
    s += "{\"t\": " + t + ", \"tag\": \"" + tag + "\", \"type\": \"range\", \"anchor\": \"" + kAnchors[i].id +
         "\", \"range\": " + num(range_to(kAnchors[i], 4.0, 3.0, 1.2)) + "}\n";
  return s;
}

/// One binary datagram (docs/formats.md §Ingest, Binary) of one complete epoch with exact ranges.
std::vector<uint8_t> binary_epoch(const std::string& tag, double t, double x, double y, double z) {
  std::vector<uint8_t> b = {'R', 'T', 'L', 'W', 1, 0, 1, 0};
  const auto put = [&](const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);  // the test hosts are little-endian, as the format
  };
  put(&t, 8);
  b.push_back(static_cast<uint8_t>(tag.size()));
  put(tag.data(), tag.size());
  b.push_back(1);  // complete
  b.push_back(static_cast<uint8_t>(kAnchors.size()));
  b.push_back(0);
  b.push_back(0);
  for (size_t i = 0; i < kAnchors.size(); ++i) {
    const auto index = static_cast<uint16_t>(i);
    const float range = static_cast<float>(range_to(kAnchors[i], x, y, z)), sigma = 0.05f;
    put(&index, 2);
    put(&range, 4);
    put(&sigma, 4);
  }
  return b;
}

/// The server under test; port() == 0 if it did not start.
std::unique_ptr<ServeProcess> start(const std::string& config, std::vector<std::string> extra,
                                    const ServeProcessOptions& options) {
  std::vector<std::string> args{"--config", config};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ServeProcess>(std::move(args), options, std::chrono::seconds(20));
}

/// The UDP port from the start-up line "..., UDP ingest on port N".
unsigned short udp_port(ServeProcess& server) {
  const std::string key = "UDP ingest on port ";
  if (!server.wait_output(key, 5000ms)) return 0;
  server.wait_output("\n", 1000ms);
  const size_t at = server.output().find(key);
  return static_cast<unsigned short>(std::atoi(server.output().c_str() + at + key.size()));
}

/// Parses one HTTP/1.1 response starting at `from`; `head`: a response to HEAD, which has no body.
RawResponse parse_response(const std::string& raw, size_t from, bool head) {
  RawResponse r;
  const size_t header_end = raw.find("\r\n\r\n", from);
  if (header_end == std::string::npos || raw.compare(from, 5, "HTTP/") != 0) return r;
  const size_t sp = raw.find(' ', from);
  if (sp == std::string::npos || sp > header_end) return r;
  r.status = std::atoi(raw.c_str() + sp + 1);
  size_t line = raw.find("\r\n", from) + 2;
  while (line < header_end) {
    const size_t eol = raw.find("\r\n", line);
    const size_t colon = raw.find(':', line);
    if (colon != std::string::npos && colon < eol) {
      std::string name = raw.substr(line, colon - line);
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      size_t v = colon + 1;
      while (v < eol && raw[v] == ' ') ++v;
      r.headers[name] = raw.substr(v, eol - v);
    }
    line = eol + 2;
  }
  const size_t body_at = header_end + 4;
  size_t length = 0;
  if (!head && r.headers.count("content-length")) length = std::stoul(r.headers["content-length"]);
  if (raw.size() - body_at < length) return r;
  r.body = raw.substr(body_at, length);
  r.end = body_at + length;
  r.complete = true;
  return r;
}

/// One request line sent byte for byte ("GET <target> HTTP/1.1"), the connection closed after it.
RawResponse raw_get(unsigned short port, const std::string& target, size_t* received,
                    std::chrono::milliseconds timeout) {
  RawConn c(port);
  if (!c.ok()) return {};
  c.send("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  c.read_until([](const std::string& d) { return parse_response(d).complete; }, timeout);
  if (received) *received = c.data().size();
  return parse_response(c.data());
}

/// One HTTP/1.1 request with a deadline, so that a server that hangs fails the test instead of
/// blocking it (tests/serve/http_test_client.hpp waits for ever). status 0 = no complete answer.
HttpResult http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body, const Headers& headers, std::chrono::milliseconds timeout) {
  HttpResult out;
  RawConn c(port);
  if (!c.ok()) return out;
  std::string req = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  for (const auto& [k, v] : headers) req += k + ": " + v + "\r\n";
  if (!body.empty() || method == "POST") req += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  if (!c.send(req)) return out;
  const bool head = method == "HEAD";
  c.read_until([&](const std::string& d) { return parse_response(d, 0, head).complete; }, timeout,
               256u << 20);
  RawResponse r = parse_response(c.data(), 0, head);
  if (!r.complete) return out;
  out.status = r.status;
  out.body = std::move(r.body);
  out.content_type = r.headers["content-type"];
  return out;
}
HttpResult get(unsigned short port, const std::string& target) { return http(port, "GET", target); }

std::optional<json> get_json(unsigned short port, const std::string& target, int* status) {
  const HttpResult r = get(port, target);
  if (status) *status = r.status;
  if (r.status != 200) return std::nullopt;
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

HttpResult post_lines(unsigned short port, const std::string& body, const Headers& headers) {
  return http(port, "POST", "/api/ingest", body, headers);
}

/// counters.<group>.<name> of /api/health; -1 if health did not answer 200 or the counter is missing.
int64_t counter(const json& health, const char* group, const char* name) {
  const auto c = health.find("counters");
  if (c == health.end() || !c->contains(group)) return -1;
  const json& g = (*c)[group];
  if (!g.contains(name) || !g[name].is_number()) return -1;
  return g[name].get<int64_t>();
}
int64_t counter(const std::optional<json>& health, const char* group, const char* name) {
  return health ? counter(*health, group, name) : -1;
}
std::string counter_text(const std::optional<json>& health, const char* group, const char* name) {
  if (!health || !health->contains("counters")) return "<no health>";
  const json& c = (*health)["counters"];
  if (!c.contains(group) || !c[group].contains(name) || !c[group][name].is_string()) return "<missing>";
  return c[group][name].get<std::string>();
}

/// A shell command's stdout.
std::string shell(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

/// Runs SQL through the sqlite3 CLI on `db`; its output.
std::string sqlite(const std::filesystem::path& db, const std::string& sql, const std::string& name) {
  const auto script = write_file("serve-security-" + name + ".sql", sql);
  return shell("sqlite3 " + db.string() + " < " + script.string() + " 2>&1");
}

/// user + system CPU time of a process, s (from /proc/PID/stat).
double cpu_seconds(pid_t pid) {
  const std::string stat = slurp("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return -1.0;
  std::vector<std::string> fields;
  size_t pos = paren + 2;
  while (pos < stat.size()) {
    const size_t sp = stat.find(' ', pos);
    fields.push_back(stat.substr(pos, sp == std::string::npos ? std::string::npos : sp - pos));
    if (sp == std::string::npos) break;
    pos = sp + 1;
  }
  if (fields.size() < 13) return -1.0;
  // fields[0] is the state (field 3 of proc(5)); utime and stime are fields 14 and 15
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  return (std::stod(fields[11]) + std::stod(fields[12])) / ticks;
}

}  // namespace rtls::test::security

// A real Mosquitto broker for tests: /usr/sbin/mosquitto started on a free loopback port with a
// generated configuration (anonymous, or with a password file made by mosquitto_passwd), waited for
// until the port accepts connections, and killed by the destructor. Tests skip when it is not
// installed:
//
//   RTLS_REQUIRE_MOSQUITTO();
//   rtls::test::MosquittoBroker broker("mqtt_roundtrip");
//   MqttOptions o; o.port = broker.port();
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace rtls::test {

class MosquittoBroker {
 public:
  struct Options {
    /// Users of the password file; empty = anonymous access.
    std::vector<std::pair<std::string, std::string>> users;
  };

  static constexpr const char* kBinary = "/usr/sbin/mosquitto";
  static bool available();

  /// Starts the broker (files under scratch_dir(name)); std::runtime_error with the broker's log if
  /// it does not come up within 5 s.
  explicit MosquittoBroker(const std::string& name, Options options = {});
  ~MosquittoBroker();
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  int port() const { return port_; }
  /// Kills the broker (SIGKILL: clients see the connection drop, as in a crash).
  void stop();
  /// Starts it again on the same port.
  void start();
  /// SIGSTOP / SIGCONT: a broker that hangs with its connections open (no reads, no PINGRESP).
  void pause();
  void resume();
  bool running() const { return pid_ > 0; }
  std::string log() const;

 private:
  std::filesystem::path dir_;
  int port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace rtls::test

#define RTLS_REQUIRE_MOSQUITTO()                                                                        \
  do {                                                                                                  \
    if (!::rtls::test::MosquittoBroker::available())                                                    \
      GTEST_SKIP() << ::rtls::test::MosquittoBroker::kBinary << " is not installed (scripts/setup.sh)"; \
  } while (0)

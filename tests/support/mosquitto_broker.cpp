#include "support/mosquitto_broker.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "support/test_support.hpp"

extern char** environ;

namespace rtls::test {
namespace {

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// A port the kernel just handed out for an ephemeral bind: free now, and unlikely to be reused at once.
int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) throw std::runtime_error("mosquitto fixture: socket() failed");
  sockaddr_in a = loopback(0);
  socklen_t len = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(s);
    throw std::runtime_error("mosquitto fixture: no free loopback port");
  }
  ::close(s);
  return ntohs(a.sin_port);
}

bool accepts(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return false;
  sockaddr_in a = loopback(port);
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return ok;
}

pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& out) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("mosquitto fixture: cannot start " + argv[0]);
  return pid;
}

}  // namespace

bool MosquittoBroker::available() { return ::access(kBinary, X_OK) == 0; }

MosquittoBroker::MosquittoBroker(const std::string& name, Options options)
    : dir_(scratch_dir("mosquitto-" + name)), port_(free_port()) {
  std::ofstream conf(dir_ / "mosquitto.conf");
  conf << "listener " << port_ << " 127.0.0.1\n"
       << "persistence false\n"
       << "log_dest stdout\n"
       << "log_type error\nlog_type warning\nlog_type notice\n";
  // As root, Mosquitto would switch to the "mosquitto" user, which cannot read the scratch directory.
  if (::geteuid() == 0) conf << "user root\n";
  if (options.users.empty()) {
    conf << "allow_anonymous true\n";
  } else {
    const auto pw = dir_ / "passwd";
    for (size_t i = 0; i < options.users.size(); ++i) {
      std::vector<std::string> argv{"/usr/bin/mosquitto_passwd", "-b"};
      if (i == 0) argv.push_back("-c");
      argv.insert(argv.end(), {pw.string(), options.users[i].first, options.users[i].second});
      const pid_t p = spawn(argv, dir_ / "passwd.log");
      int status = 0;
      ::waitpid(p, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error("mosquitto fixture: mosquitto_passwd failed (see " +
                                 (dir_ / "passwd.log").string() + ")");
    }
    ::chmod(pw.c_str(), 0600);
    conf << "allow_anonymous false\npassword_file " << pw.string() << "\n";
  }
  conf.close();
  start();
}

MosquittoBroker::~MosquittoBroker() { stop(); }

void MosquittoBroker::start() {
  if (pid_ > 0) return;
  pid_ = spawn({kBinary, "-c", (dir_ / "mosquitto.conf").string()}, dir_ / "mosquitto.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!accepts(port_)) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("mosquitto fixture: the broker exited at start:\n" + log());
    }
    if (std::chrono::steady_clock::now() > deadline) {
      stop();
      throw std::runtime_error("mosquitto fixture: the broker did not listen on port " +
                               std::to_string(port_) + " within 5 s:\n" + log());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void MosquittoBroker::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);  // also ends a paused broker
  ::waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

void MosquittoBroker::pause() {
  if (pid_ > 0) ::kill(pid_, SIGSTOP);
}

void MosquittoBroker::resume() {
  if (pid_ > 0) ::kill(pid_, SIGCONT);
}

std::string MosquittoBroker::log() const {
  std::ifstream in(dir_ / "mosquitto.log");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rtls::test

// `rtls serve` as a child process for the end-to-end tests: started with arguments, its HTTP port
// read from the "listening on" line it prints, stopped with SIGTERM or killed with SIGKILL.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "support/test_support.hpp"

extern char** environ;

namespace rtls::test {

struct ServeProcessOptions {
  /// A wrapper command run in front of `rtls serve` (looked up in PATH), e.g. {"prlimit", "--nofile=64:64"};
  /// it must exec the server in place so that pid() stays the server's.
  std::vector<std::string> prefix;
  /// "NAME=value" entries added to the environment (replacing a variable of the same name).
  std::vector<std::string> env;
  /// Also read stderr into output() (by default the child shares the test's stderr).
  bool capture_stderr = false;
};

class ServeProcess {
 public:
  explicit ServeProcess(std::vector<std::string> args,
                        std::chrono::seconds timeout = std::chrono::seconds(60))
      : ServeProcess(std::move(args), ServeProcessOptions{}, timeout) {}
  ServeProcess(std::vector<std::string> args, const ServeProcessOptions& options,
               std::chrono::seconds timeout = std::chrono::seconds(60)) {
    args.insert(args.begin(), {(binary_dir() / "bin" / "rtls").string(), "serve"});
    args.insert(args.begin(), options.prefix.begin(), options.prefix.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_text;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry(*e);
      bool replaced = false;
      for (const auto& add : options.env) {
        const size_t eq = add.find('=');
        replaced = replaced || (eq != std::string::npos && entry.compare(0, eq + 1, add, 0, eq + 1) == 0);
      }
      if (!replaced) env_text.push_back(entry);
    }
    env_text.insert(env_text.end(), options.env.begin(), options.env.end());
    std::vector<char*> envp;
    for (auto& e : env_text) envp.push_back(e.data());
    envp.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    if (options.capture_stderr) posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    const int rc = options.prefix.empty()
                       ? posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data())
                       : posix_spawnp(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data());
    if (rc != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    out_fd_ = fds[0];
    const auto until = std::chrono::steady_clock::now() + timeout;
    // "listening on http://HOST:PORT/" (or https://) with any HOST (127.0.0.1, 0.0.0.0, ...)
    std::string key = "listening on http://";
    while (pid_ > 0 && std::chrono::steady_clock::now() < until && port_ == 0) {
      if (!read_some(200)) break;
      size_t at = output_.find(key);
      if (at == std::string::npos) {
        key = "listening on https://";
        at = output_.find(key);
      }
      if (at == std::string::npos) {
        key = "listening on http://";
        continue;
      }
      const size_t slash = output_.find('/', at + key.size());
      const size_t colon = output_.rfind(':', slash);
      if (slash != std::string::npos && colon != std::string::npos && colon > at + key.size())
        port_ = static_cast<unsigned short>(std::stoi(output_.substr(colon + 1)));
    }
  }
  ~ServeProcess() { kill_now(); }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  unsigned short port() const { return port_; }
  const std::string& output() const { return output_; }
  /// The child's process id (-1 once it has been stopped or if it could not be started).
  pid_t pid() const { return pid_; }
  /// Whether the child is still running (has not exited or been killed).
  bool alive() {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == 0) return true;
    if (r == pid_) reaped_ = status;
    return false;
  }
  /// Reads more output until `needle` appears in output() or `timeout` passes.
  bool wait_output(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (output_.find(needle) == std::string::npos && std::chrono::steady_clock::now() < until)
      if (!read_some(50)) break;
    return output_.find(needle) != std::string::npos;
  }
  /// SIGKILL: no chance to flush anything (the crash case).
  void kill_now() { finish(SIGKILL); }
  /// SIGTERM and wait: the orderly shutdown. Returns the exit code (-1 if killed by a signal).
  int terminate() { return finish(SIGTERM); }

 private:
  // false at the end of the output (the child closed it) or on an error; true after a timeout too.
  bool read_some(int timeout_ms) {
    if (out_fd_ < 0) return false;
    pollfd p{out_fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return true;
    char buf[4096];
    const ssize_t n = read(out_fd_, buf, sizeof buf);
    if (n <= 0) return false;
    output_.append(buf, static_cast<size_t>(n));
    return true;
  }
  int finish(int sig) {
    int code = -1;
    if (pid_ > 0) {
      int status = 0;
      if (reaped_ >= 0) {
        status = reaped_;
      } else {
        ::kill(pid_, sig);
        waitpid(pid_, &status, 0);
      }
      if (WIFEXITED(status)) code = WEXITSTATUS(status);
      pid_ = -1;
    }
    if (out_fd_ >= 0) {
      close(out_fd_);
      out_fd_ = -1;
    }
    return code;
  }
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int reaped_ = -1;  ///< wait status once alive() has reaped the child
  unsigned short port_ = 0;
  std::string output_;
};

}  // namespace rtls::test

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

class ServeProcess {
 public:
  explicit ServeProcess(std::vector<std::string> args, std::chrono::seconds timeout = std::chrono::seconds(60)) {
    args.insert(args.begin(), {(binary_dir() / "bin" / "rtls").string(), "serve"});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    out_fd_ = fds[0];
    const auto until = std::chrono::steady_clock::now() + timeout;
    const std::string key = "listening on http://127.0.0.1:";
    while (pid_ > 0 && std::chrono::steady_clock::now() < until && port_ == 0) {
      pollfd p{out_fd_, POLLIN, 0};
      if (poll(&p, 1, 200) <= 0) continue;
      char buf[4096];
      const ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n <= 0) break;
      output_.append(buf, static_cast<size_t>(n));
      const size_t at = output_.find(key);
      if (at != std::string::npos && output_.find('/', at + key.size()) != std::string::npos)
        port_ = static_cast<unsigned short>(std::stoi(output_.substr(at + key.size())));
    }
  }
  ~ServeProcess() { kill_now(); }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  unsigned short port() const { return port_; }
  const std::string& output() const { return output_; }
  /// SIGKILL: no chance to flush anything (the crash case).
  void kill_now() { finish(SIGKILL); }
  /// SIGTERM and wait: the orderly shutdown. Returns the exit code (-1 if killed by a signal).
  int terminate() { return finish(SIGTERM); }

 private:
  int finish(int sig) {
    int code = -1;
    if (pid_ > 0) {
      ::kill(pid_, sig);
      int status = 0;
      waitpid(pid_, &status, 0);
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
  unsigned short port_ = 0;
  std::string output_;
};

}  // namespace rtls::test

// A private X server for tests: Xvfb on a display number it picks itself.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace rbcflow::test {

// An Xvfb server of our own: it picks a free display number and tells it through -displayfd, so
// parallel tests never collide. Stopped (SIGTERM to its pid) when destroyed. `error` says why
// there is none.
class Xvfb {
 public:
  // `screen` is Xvfb's -screen 0 argument: width x height x depth.
  explicit Xvfb(const std::string& screen = "1600x1024x24") {
    const std::filesystem::path log = std::filesystem::temp_directory_path() /
                                      ("rbcflow_xvfb_" + std::to_string(getpid()) + ".log");
    int fds[2];
    if (pipe(fds) != 0) {
      error_ = "pipe failed";
      return;
    }
    const std::string fd = std::to_string(fds[1]);
    pid_ = fork();
    if (pid_ == 0) {
      // The child: Xvfb's own messages go to the log.
      close(fds[0]);
      const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out >= 0) {
        dup2(out, 1);
        dup2(out, 2);
      }
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(), "-nolisten",
             "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    // The display number, a line on the pipe, within 20 s.
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    char c = 0;
    while (poll(&p, 1, 20000) == 1 && read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    close(fds[0]);
    if (number.empty()) {
      std::ifstream f(log);
      error_ = "Xvfb did not start (is the xvfb package installed? deps.sh installs it): " +
               std::string(std::istreambuf_iterator<char>(f), {});
      stop();
      return;
    }
    display_ = ":" + number;
  }
  ~Xvfb() { stop(); }
  const std::string& display() const { return display_; }
  const std::string& error() const { return error_; }

 private:
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  pid_t pid_ = -1;
  std::string display_, error_;
};

}  // namespace rbcflow::test

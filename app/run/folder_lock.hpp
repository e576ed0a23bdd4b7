// One writer per folder: an exclusive lock on DIR/.rbcflow.lock (flock, held for as long as the
// object lives; the kernel drops it when the process dies, also on SIGKILL). Taken by every run
// (RunDriver::open) and every sweep's coordinator (executeSweep) before anything in the folder is
// written. The file names its holder (host, pid, start time, command), so that the second writer
// is refused naming it; a lock file whose holder is gone is taken over, and said so.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace rbcflow::app {

class FolderLock {
 public:
  // Take the lock of `dir` (which must exist) for `what` ("run", "sweep"). Throws
  // FolderLock::Held naming the holder when another process holds it, std::runtime_error when
  // the lock file cannot be made (a link or a folder at its name, no permission).
  static std::unique_ptr<FolderLock> take(const std::filesystem::path& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  struct Held : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  // The holder this lock took over from ("" when the file named none): a process that ended
  // without releasing it, say killed.
  const std::string& tookOverFrom() const { return took_over_; }

 private:
  FolderLock(int fd, std::filesystem::path file) : fd_(fd), file_(std::move(file)) {}
  int fd_;
  std::filesystem::path file_;
  std::string took_over_;
};

}  // namespace rbcflow::app

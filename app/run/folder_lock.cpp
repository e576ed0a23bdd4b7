// FolderLock (app/run/folder_lock.hpp).
#include "app/run/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <string>

namespace rbcflow::app {

namespace {

// What the lock file says of its holder, one line.
std::string readHolder(int fd) {
  char buf[512] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, std::size_t(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string holderLine(const std::string& what) {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown");
  char when[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return what + " on " + host + ", pid " + std::to_string(::getpid()) + ", since " + when + "\n";
}

}  // namespace

std::unique_ptr<FolderLock> FolderLock::take(const std::filesystem::path& dir, const std::string& what) {
  const std::filesystem::path file = dir / ".rbcflow.lock";
  // O_NOFOLLOW: a link planted at the lock's name is not followed (ELOOP).
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(file.string() + ": cannot open the folder's lock (" +
                             std::strerror(errno) + ")");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = readHolder(fd);
    ::close(fd);
    if (err == EWOULDBLOCK)
      throw Held(dir.string() + " is being written by another rbcflow (" +
                 (holder.empty() ? std::string("holder unknown") : holder) +
                 "); wait for it, or use another --out");
    throw std::runtime_error(file.string() + ": cannot lock (" + std::strerror(err) + ")");
  }
  std::unique_ptr<FolderLock> lock(new FolderLock(fd, file));
  // A holder named in the file, while nobody holds the lock, has gone without releasing it.
  lock->took_over_ = readHolder(fd);
  const std::string line = holderLine(what);
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, line.data(), line.size(), 0) != ssize_t(line.size()))
    throw std::runtime_error(file.string() + ": cannot write the folder's lock (" +
                             std::strerror(errno) + ")");
  return lock;
}

FolderLock::~FolderLock() {
  // Released cleanly: the file names nobody, so the next writer has nothing to take over.
  if (::ftruncate(fd_, 0) != 0) {
    // Nothing to do: the lock itself is released below all the same.
  }
  ::flock(fd_, LOCK_UN);
  ::close(fd_);
}

}  // namespace rbcflow::app

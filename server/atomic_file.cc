#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hairsim {

namespace {

// A full disk or quota is ResourceExhausted (the caller may free room or
// wait); any other failure Internal.
Status Errno(const std::string& what) {
  const bool full = errno == ENOSPC || errno == EDQUOT;
  return {full ? StatusCode::kResourceExhausted : StatusCode::kInternal,
          what + ": " + std::strerror(errno)};
}

}  // namespace

Status WriteAtomically(const std::string& dir, const std::string& path, const std::string& bytes,
                       const std::string& what) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return Errno(what + ": cannot write " + tmp);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const Status s = Errno(what + ": writing " + tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const Status s = Errno(what + ": fsync " + tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return s;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const Status s = Errno(what + ": rename to " + path);
    ::unlink(tmp.c_str());
    return s;
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return Errno(what + ": open " + dir);
  const int r = ::fsync(dfd);
  ::close(dfd);
  return r == 0 ? Status::Ok() : Errno(what + ": fsync " + dir);
}

bool ReadWholeFile(const std::string& path, std::string* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  *out = ss.str();
  return !f.bad();
}

}  // namespace hairsim

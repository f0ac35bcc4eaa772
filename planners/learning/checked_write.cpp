#include "planners/learning/checked_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace quadplan::learning {
namespace fs = std::filesystem;

void write_file_checked(const fs::path& path, const std::string& bytes, const fs::path& temp) {
  bool created = false;
  int fd = -1;
  auto fail = [&] {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    if (created) ::unlink(temp.c_str());
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(error));
  };
  fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail();
  created = true;
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      fail();
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail();
  const int closing = fd;
  fd = -1;
  if (::close(closing) != 0) fail();
  if (::rename(temp.c_str(), path.c_str()) != 0) fail();
}

}  // namespace quadplan::learning

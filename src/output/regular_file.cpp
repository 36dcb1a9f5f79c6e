#include "output/regular_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace piezoflag::output {

namespace {

/// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

} // namespace

std::string read_regular_file(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  const Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0)
    throw std::runtime_error(
        fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0)
    throw std::runtime_error(
        fmt::format("cannot read {}: {}", path.string(), std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error(fmt::format(
        "{} is not a regular file (a {}): only files are read", path.string(),
        S_ISDIR(st.st_mode) ? "directory" : S_ISFIFO(st.st_mode) ? "FIFO" : "device or socket"));
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw std::runtime_error(fmt::format("{} is {} bytes, more than the {} this file may hold",
                                         path.string(), st.st_size, max_bytes));
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw std::runtime_error(
          fmt::format("cannot read {}: {}", path.string(), std::strerror(errno)));
    if (n == 0) break; // cut shorter while we read: what is there is the file
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

} // namespace piezoflag::output

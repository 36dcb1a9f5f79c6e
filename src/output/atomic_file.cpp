#include "output/atomic_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace piezoflag::output {

namespace {

/// A failed step: what was being done to which file, and errno's reason. Thrown inside
/// write_text_atomically only, which adds the target's name.
struct StepError {
  std::string what;
};

[[noreturn]] void fail(const char* step, const std::filesystem::path& file) {
  throw StepError{fmt::format("{} '{}': {}", step, file.string(), std::strerror(errno))};
}

/// write(2) until all of `text` is out: it may write less than asked, or be interrupted.
void write_all(int fd, std::string_view text, const std::filesystem::path& tmp) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot write", tmp);
    done += static_cast<std::size_t>(n);
  }
}

/// Creates `tmp` (mode 0666 less the umask, as std::ofstream does) holding `text`, on disk.
void write_synced_file(const std::filesystem::path& tmp, std::string_view text) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail("cannot create", tmp);
  try {
    write_all(fd, text, tmp);
    if (::fsync(fd) != 0) fail("cannot fsync", tmp);
  } catch (...) {
    ::close(fd);
    throw;
  }
  // close reports a deferred write error (e.g. on NFS): the data may not be there.
  if (::close(fd) != 0) fail("cannot close", tmp);
}

} // namespace

std::filesystem::path atomic_temp_path(const std::filesystem::path& path) {
  auto tmp = path;
  tmp += fmt::format(".tmp-{}", ::getpid());
  return tmp;
}

void write_text_atomically(const std::filesystem::path& path, std::string_view text) {
  const auto tmp = atomic_temp_path(path);
  try {
    write_synced_file(tmp, text);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename", tmp);
  } catch (const StepError& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path.string(), e.what));
  }
}

} // namespace piezoflag::output

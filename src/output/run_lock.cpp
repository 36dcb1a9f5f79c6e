#include "output/run_lock.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "output/atomic_file.hpp"
#include "output/summary_json.hpp"
#include "piezoflag/errors.hpp"

namespace piezoflag::output {

namespace fs = std::filesystem;

namespace {

std::optional<pid_t> read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(buf, &end, 10);
  if (end == buf || v <= 0) return std::nullopt;
  return static_cast<pid_t>(v);
}

std::string pid_text(std::optional<pid_t> pid) {
  return pid ? fmt::format("pid {}", *pid) : std::string("another process");
}

constexpr const char* kInProgress = "run in progress";

std::optional<nlohmann::json> read_summary(const fs::path& dir) {
  return read_json_object(dir / "summary.json");
}

bool says_in_progress(const nlohmann::json& s) {
  return s.value("status", "") == "partial" && s.contains("reason") && s["reason"].is_string() &&
         s["reason"].get<std::string>().rfind(kInProgress, 0) == 0;
}

void rewrite_interrupted(const fs::path& dir, nlohmann::json s, const std::string& why) {
  s["status"] = "partial";
  s["reason"] = "interrupted: " + why;
  try {
    write_json_atomically(dir / "summary.json", s);
  } catch (...) { // never throws: the caller is already on an error path or a reader
  }
}

} // namespace

namespace {
/// Blocks set aside while a run writes, so that a full disk still leaves room for the
/// summary that says the run stopped (a coupled summary.json is a few tens of kB).
constexpr off_t kReserveBytes = 256 * 1024;

void reserve_space(const fs::path& dir) {
  // O_NOFOLLOW: a .reserve that is a link (a directory received from elsewhere) would
  // otherwise truncate and fill whatever it points at.
  const int fd = ::open((dir / kSpaceReserveFile).c_str(),
                        O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) return; // no reserve: the run goes on, only without this protection
  if (::posix_fallocate(fd, 0, kReserveBytes) != 0) {
    ::close(fd);
    release_space_reserve(dir);
    return;
  }
  ::close(fd);
}
} // namespace

void release_space_reserve(const fs::path& dir) {
  std::error_code ec;
  // Only the reserve a lock holder made: a link or anything else of that name is not ours.
  if (fs::symlink_status(dir / kSpaceReserveFile, ec).type() == fs::file_type::regular)
    fs::remove(dir / kSpaceReserveFile, ec);
}

RunDirectoryLock::RunDirectoryLock(const fs::path& dir, const std::string& what) : dir_(dir) {
  const fs::path file = dir / kRunLockFile;
  // O_NOFOLLOW: the lock's pid is written into the file, and a .lock that is a link (a
  // directory received from elsewhere) would have it written wherever the link points.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0 && errno == ELOOP)
    throw InputError(fmt::format("{}: the lock file '{}' is a symbolic link: a lock is never "
                                 "followed; remove the link",
                                 what, file.string()));
  if (fd_ < 0)
    throw InputError(fmt::format("{}: cannot create the lock file '{}': {}", what, file.string(),
                                 std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(fmt::format("{}: the lock file '{}' is not a regular file; remove it",
                                 what, file.string()));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::optional<pid_t> pid = read_pid(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw InputError(fmt::format("{}: run directory '{}' is in use by {} (it holds {}); "
                                   "wait for it to finish or choose another directory",
                                   what, dir.string(), pid_text(pid), file.string()));
    throw InputError(fmt::format("{}: cannot lock '{}': {}", what, file.string(),
                                 std::strerror(err)));
  }
  const std::string text = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    // The lock holds without the pid; a refused process then names "another process".
  }
  reserve_space(dir);
}

RunDirectoryLock::RunDirectoryLock(RunDirectoryLock&& o) noexcept
    : dir_(std::move(o.dir_)), fd_(o.fd_) {
  o.fd_ = -1;
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ < 0) return;
  release_space_reserve(dir_);
  ::close(fd_); // closing the descriptor releases the flock
}

std::optional<pid_t> RunDirectoryLock::holder(const fs::path& dir) {
  const int fd = ::open((dir / kRunLockFile).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return std::nullopt;
  std::optional<pid_t> pid;
  if (::flock(fd, LOCK_SH | LOCK_NB) == 0)
    ::flock(fd, LOCK_UN);
  else if (errno == EWOULDBLOCK)
    pid = read_pid(fd).value_or(0);
  ::close(fd);
  return pid;
}

bool is_run_owned_file(const std::string& name) {
  std::string n = name;
  // The atomic writer's temporaries: "NAME.tmp-PID" beside NAME.
  if (const std::size_t k = n.rfind(".tmp-"); k != std::string::npos) n = n.substr(0, k);
  for (const char* f : {"config.toml", "summary.json", "timeseries.csv", "fields.h5", "fields.xmf",
                        "checkpoint.h5"})
    if (n == f) return true;
  auto ends_with = [&](const char* suffix) {
    const std::string s(suffix);
    return n.size() >= s.size() && n.compare(n.size() - s.size(), s.size(), s) == 0;
  };
  if (n.rfind("analysis", 0) == 0 && (ends_with(".json") || ends_with(".csv"))) return true;
  if (n.rfind("line_", 0) == 0 && ends_with(".csv")) return true;
  return false;
}

void clear_run_owned_files(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && is_run_owned_file(name)) {
      fs::remove(e.path(), ec);
      if (ec)
        throw InputError(fmt::format("cannot remove '{}' of the earlier run: {}",
                                     e.path().string(), ec.message()));
    }
  }
}

bool holds_run(const fs::path& dir) {
  return fs::exists(dir / "config.toml") || fs::exists(dir / "summary.json");
}

std::string in_progress_reason(pid_t pid) { return fmt::format("{} (pid {})", kInProgress, pid); }

bool resolve_interrupted(const fs::path& dir, bool self_holds) {
  try {
    const std::optional<nlohmann::json> s = read_summary(dir);
    if (!s || !says_in_progress(*s)) return false;
    if (!self_holds && RunDirectoryLock::holder(dir)) return false; // still running
    rewrite_interrupted(dir, *s,
                        fmt::format("the run stopped before it finished ({}; killed, or an "
                                    "internal error)",
                                    (*s)["reason"].get<std::string>()));
    return true;
  } catch (...) {
    return false;
  }
}

void mark_interrupted(const fs::path& dir, const std::string& why) {
  release_space_reserve(dir);
  try {
    const std::optional<nlohmann::json> s = read_summary(dir);
    if (s && says_in_progress(*s)) rewrite_interrupted(dir, *s, why);
  } catch (...) {
  }
}

} // namespace piezoflag::output

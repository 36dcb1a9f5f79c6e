#include "util/provenance.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <ctime>
#include <mutex>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "util/build_info.hpp"

namespace piezoflag {

namespace {
std::mutex case_mutex;
std::string& recorded_case() {
  static std::string text;
  return text;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

int openmp_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
} // namespace

std::string_view version() { return build_info::version; }

std::string version_line() {
  return fmt::format("piezoflag {} (git {})", version(), build_git_describe());
}

void set_provenance_case(std::string resolved_case) {
  const std::lock_guard<std::mutex> lock(case_mutex);
  recorded_case() = std::move(resolved_case);
}

std::string text_hash(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

nlohmann::json provenance(std::string_view resolved_case) {
  nlohmann::json j;
  j["version"] = std::string(version());
  j["git_describe"] = std::string(build_git_describe());
  j["git_hash"] = std::string(build_git_hash());
  j["build_type"] = std::string(build_info::build_type);
  j["cxx_flags"] = std::string(build_info::cxx_flags);
  j["compiler"] = std::string(build_info::compiler);
  j["openmp_threads"] = openmp_threads();
  j["host"] = host_name();
  j["date"] = utc_now();
  if (!resolved_case.empty()) {
    j["case_hash"] = text_hash(resolved_case);
    j["case"] = std::string(resolved_case);
  }
  return j;
}

nlohmann::json provenance() {
  std::string text;
  {
    const std::lock_guard<std::mutex> lock(case_mutex);
    text = recorded_case();
  }
  return provenance(text);
}

} // namespace piezoflag

#include "output/line_probe_csv.hpp"

#include <fmt/format.h>

#include <iterator>
#include <stdexcept>
#include <string>

#include "output/atomic_file.hpp"

namespace piezoflag::output {

namespace {

// The name becomes part of a file name: keep it to characters that need no quoting in
// any shell or file system, and no leading '.' (hidden files, "..").
bool is_plain_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  for (unsigned char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

void check_sample(const LineSample& s) {
  if (!is_plain_name(s.name))
    throw std::invalid_argument(
        fmt::format("line probe name '{}' is not allowed: use letters, digits, '_', '-', '.' "
                    "(not starting with '.')",
                    s.name));
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.u.size() != n || s.v.size() != n || s.p.size() != n)
    throw std::invalid_argument(
        fmt::format("line probe '{}': x, y, u, v, p have {}, {}, {}, {}, {} values; they must "
                    "have the same length",
                    s.name, n, s.y.size(), s.u.size(), s.v.size(), s.p.size()));
}

std::string csv_text(const LineSample& s) {
  fmt::memory_buffer buf;
  fmt::format_to(std::back_inserter(buf), "x,y,u,v,p\n");
  // fmt's "{}" is the shortest text that parses back to the same bits (see timeseries_csv).
  for (std::size_t i = 0; i < s.x.size(); ++i)
    fmt::format_to(std::back_inserter(buf), "{},{},{},{},{}\n", s.x[i], s.y[i], s.u[i], s.v[i],
                   s.p[i]);
  return fmt::to_string(buf);
}

} // namespace

std::filesystem::path line_probe_path(const std::filesystem::path& dir, const std::string& name) {
  return dir / ("line_" + name + ".csv");
}

void write_line_probe(const std::filesystem::path& dir, const LineSample& s) {
  check_sample(s);
  write_text_atomically(line_probe_path(dir, s.name), csv_text(s));
}

} // namespace piezoflag::output

#include "output/timeseries_csv.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <fmt/format.h>
#include <fmt/ranges.h> // fmt::join lives here from fmt 11 on

#include <stdexcept>

#include "output/atomic_file.hpp"

namespace piezoflag::output {

namespace {

void check_column_names(const std::vector<std::string>& columns) {
  if (columns.empty()) throw std::invalid_argument("TimeSeriesCsv: no columns given");
  for (const auto& name : columns) {
    if (name.empty() || name.find_first_of(",\"\r\n") != std::string::npos)
      throw std::invalid_argument(fmt::format(
          "TimeSeriesCsv: column name '{}' is empty or contains a comma, quote or line break",
          name));
  }
}

std::string join(const std::vector<std::string>& names) {
  return fmt::format("{}\n", fmt::join(names, ","));
}

std::string format_row(std::span<const double> row) {
  fmt::memory_buffer buf;
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i > 0) buf.push_back(',');
    // fmt's default for double is the shortest text that parses back to the same
    // bits: exact round-trip, and no 0.10000000000000001 noise. ("{:.12g}" would
    // lose up to 5e-12 relative.)
    fmt::format_to(std::back_inserter(buf), "{}", row[i]);
  }
  buf.push_back('\n');
  return fmt::to_string(buf);
}

} // namespace

TimeSeriesCsv::TimeSeriesCsv(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  check_column_names(columns_);
  file_.reset(std::fopen(path_.c_str(), "w"));
  if (!file_)
    throw std::runtime_error(
        fmt::format("cannot open time-series file '{}' for writing", path_.string()));
  write_text(join(columns_));
  flush(); // the header is on disk even if the first sample never comes
}

TimeSeriesCsv TimeSeriesCsv::resume(const std::filesystem::path& path,
                                    std::vector<std::string> columns, double t_keep) {
  return TimeSeriesCsv(path, std::move(columns), t_keep, Resume{});
}

TimeSeriesCsv::TimeSeriesCsv(const std::filesystem::path& path, std::vector<std::string> columns,
                             double t_keep, Resume)
    : path_(path), columns_(std::move(columns)) {
  check_column_names(columns_);
  std::ifstream in(path_);
  if (!in)
    throw std::runtime_error(fmt::format("cannot read time-series file '{}'", path_.string()));
  std::string header, line, kept;
  std::getline(in, header);
  if (header + "\n" != join(columns_))
    throw std::runtime_error(fmt::format("time-series file '{}' has other columns than this case",
                                         path_.string()));
  kept = header + "\n";
  const double slack = 1e-12 * std::max(1.0, std::abs(t_keep));
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (in.eof()) break; // no line end: the row a killed run was writing, torn
    const double t = std::strtod(line.c_str(), nullptr);
    if (!(t <= t_keep + slack)) break;
    kept += line + "\n";
  }
  in.close();
  // The kept rows replace the file whole (a restart killed here leaves the old file or
  // the new one, never a cut one); the run then appends to it.
  write_text_atomically(path_, kept);
  file_.reset(std::fopen(path_.c_str(), "a"));
  if (!file_)
    throw std::runtime_error(
        fmt::format("cannot open time-series file '{}' for writing", path_.string()));
  last_flush_ = Clock::now();
}

TimeSeriesCsv::~TimeSeriesCsv() {
  if (file_) std::fflush(file_.get()); // errors cannot be reported from here
}

void TimeSeriesCsv::append(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument(fmt::format("TimeSeriesCsv '{}': row has {} values, header has {}",
                                            path_.string(), row.size(), columns_.size()));
  write_text(format_row(row));
  flush_if_due();
}

void TimeSeriesCsv::flush() {
  if (std::fflush(file_.get()) != 0)
    throw std::runtime_error(
        fmt::format("cannot write time-series file '{}': {}", path_.string(), std::strerror(errno)));
  last_flush_ = Clock::now();
}

void TimeSeriesCsv::write_text(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_.get()) != text.size())
    throw std::runtime_error(
        fmt::format("cannot write time-series file '{}': {}", path_.string(), std::strerror(errno)));
}

// Flushing every row would cost a system call per sample; flushing by wall time
// bounds what a crash loses without tying the cost to the sampling rate.
void TimeSeriesCsv::flush_if_due() {
  if (Clock::now() - last_flush_ >= flush_interval) flush();
}

} // namespace piezoflag::output

#include "output/summary_json.hpp"

#include "output/atomic_file.hpp"
#include "output/regular_file.hpp"

#include <stdexcept>

namespace piezoflag::output {

void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& j) {
  // Serialize first: a dump failure then leaves no file at all.
  const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  write_text_atomically(path, text);
}

std::optional<nlohmann::json> read_json_object(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    nlohmann::json j =
        nlohmann::json::parse(read_regular_file(path, kMaxSmallFileBytes), nullptr, false);
    if (j.is_object()) return j;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

} // namespace piezoflag::output

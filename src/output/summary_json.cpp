#include "output/summary_json.hpp"

#include "output/atomic_file.hpp"

namespace piezoflag::output {

void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& j) {
  // Serialize first: a dump failure then leaves no file at all.
  const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  write_text_atomically(path, text);
}

} // namespace piezoflag::output

#include "coupling/checkpoint.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace piezoflag {

const std::vector<double>& Checkpoint::at(const std::string& name, long n) const {
  const auto it = arrays.find(name);
  if (it == arrays.end())
    throw std::runtime_error(fmt::format("checkpoint: no array '{}'", name));
  if (n >= 0 && static_cast<long>(it->second.size()) != n)
    throw std::runtime_error(fmt::format("checkpoint: '{}' has {} values, this case needs {}",
                                         name, it->second.size(), n));
  return it->second;
}

} // namespace piezoflag

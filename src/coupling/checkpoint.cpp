#include "coupling/checkpoint.hpp"

#include <fmt/format.h>

#include <cmath>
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

const std::vector<double>& Checkpoint::whole_numbers(const std::string& name, long n, double lo,
                                                 double hi) const {
  const std::vector<double>& v = at(name, n);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] >= lo && v[i] <= hi && v[i] == std::floor(v[i])))
      throw std::runtime_error(fmt::format(
          "checkpoint: '{}'[{}] = {} is not a whole number in [{:g}, {:g}]", name, i, v[i], lo, hi));
  return v;
}

} // namespace piezoflag

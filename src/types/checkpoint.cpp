#include "piezoflag/checkpoint.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace piezoflag {

// std::ostringstream, not fmt: the shared types link nothing but the standard library.
const std::vector<double>& Checkpoint::at(const std::string& name, long n) const {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw std::runtime_error("checkpoint: no array '" + name + "'");
  if (n >= 0 && static_cast<long>(it->second.size()) != n) {
    std::ostringstream s;
    s << "checkpoint: '" << name << "' has " << it->second.size() << " values, this case needs "
      << n;
    throw std::runtime_error(s.str());
  }
  return it->second;
}

const std::vector<double>& Checkpoint::whole_numbers(const std::string& name, long n, double lo,
                                                 double hi) const {
  const std::vector<double>& v = at(name, n);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] >= lo && v[i] <= hi && v[i] == std::floor(v[i]))) {
      std::ostringstream s;
      s << "checkpoint: '" << name << "'[" << i << "] = " << v[i]
        << " is not a whole number in [" << lo << ", " << hi << "]";
      throw std::runtime_error(s.str());
    }
  return v;
}

} // namespace piezoflag

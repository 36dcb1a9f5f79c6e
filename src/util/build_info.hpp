#pragma once
/// \file build_info.hpp
/// How this binary was configured; defined in the generated build_info.cpp (CMakeLists.txt).

namespace piezoflag::build_info {
extern const char* const version;
extern const char* const build_type;
extern const char* const cxx_flags;
extern const char* const compiler;
} // namespace piezoflag::build_info

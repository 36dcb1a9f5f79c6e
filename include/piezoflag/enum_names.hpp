#pragma once
/// \file enum_names.hpp
/// The case-file name of every value of the enums of params.hpp: one table per enum,
/// which the case parser, its messages, resolved_toml, the key reference and to_string
/// all read. Defined in src/types/enum_names.cpp, which needs nothing but params.hpp
/// (no TOML, no fmt): the fluid and structure libraries link it without the app.

#include <optional>
#include <span>
#include <string_view>

#include "piezoflag/params.hpp"

namespace piezoflag {

template <class E> struct EnumName {
  const char* name; ///< as written in a case file
  E value;
};

/// The names of enum E, in the order messages and the key reference list them.
template <class E> std::span<const EnumName<E>> enum_names();

template <> std::span<const EnumName<Ends>> enum_names<Ends>();
template <> std::span<const EnumName<HeaveStart>> enum_names<HeaveStart>();
template <> std::span<const EnumName<Orientation>> enum_names<Orientation>();
template <> std::span<const EnumName<ShapeKind>> enum_names<ShapeKind>();
template <> std::span<const EnumName<Method>> enum_names<Method>();
template <> std::span<const EnumName<BodyKind>> enum_names<BodyKind>();
template <> std::span<const EnumName<BoundaryKind>> enum_names<BoundaryKind>();
template <> std::span<const EnumName<FluidInit>> enum_names<FluidInit>();
template <> std::span<const EnumName<FluidSolverKind>> enum_names<FluidSolverKind>();
template <> std::span<const EnumName<FluidModelKind>> enum_names<FluidModelKind>();
template <> std::span<const EnumName<ElectrodeKind>> enum_names<ElectrodeKind>();
template <> std::span<const EnumName<ElectrodeLoad>> enum_names<ElectrodeLoad>();
template <> std::span<const EnumName<DiodeModel>> enum_names<DiodeModel>();
template <> std::span<const EnumName<RunUntil>> enum_names<RunUntil>();

/// The value named `name`, or none.
template <class E> std::optional<E> enum_from_name(std::string_view name) {
  for (const EnumName<E>& entry : enum_names<E>())
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

} // namespace piezoflag

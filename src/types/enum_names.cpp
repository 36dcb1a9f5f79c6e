/// \file enum_names.cpp
/// The enums' name tables and to_string (include/piezoflag/enum_names.hpp). Kept apart
/// from the case-file reader so that every library can link it (the fluid prints its
/// boundary kinds and linear solver by these names).

#include "piezoflag/enum_names.hpp"

#include <array>

namespace piezoflag {

namespace {

constexpr std::array kEnds{EnumName<Ends>{"clamped-free", Ends::ClampedFree},
                           EnumName<Ends>{"pinned-free", Ends::PinnedFree},
                           EnumName<Ends>{"pinned-pinned", Ends::PinnedPinned}};
constexpr std::array kHeaveStarts{EnumName<HeaveStart>{"rest", HeaveStart::Rest},
                                  EnumName<HeaveStart>{"harmonic", HeaveStart::Harmonic}};
constexpr std::array kOrientations{EnumName<Orientation>{"inverted", Orientation::Inverted},
                                   EnumName<Orientation>{"regular", Orientation::Regular}};
constexpr std::array kShapes{EnumName<ShapeKind>{"straight", ShapeKind::Straight},
                             EnumName<ShapeKind>{"sine", ShapeKind::Sine},
                             EnumName<ShapeKind>{"arc", ShapeKind::Arc},
                             EnumName<ShapeKind>{"loaded", ShapeKind::Loaded}};
constexpr std::array kMethods{EnumName<Method>{"ida", Method::Ida},
                              EnumName<Method>{"fixed_step", Method::FixedStep}};
constexpr std::array kBodyKinds{EnumName<BodyKind>{"cylinder", BodyKind::Cylinder}};
constexpr std::array kBoundaryKinds{
    EnumName<BoundaryKind>{"inflow", BoundaryKind::Inflow},
    EnumName<BoundaryKind>{"outflow", BoundaryKind::Outflow},
    EnumName<BoundaryKind>{"no_slip", BoundaryKind::NoSlip},
    EnumName<BoundaryKind>{"free_slip", BoundaryKind::FreeSlip},
    EnumName<BoundaryKind>{"periodic", BoundaryKind::Periodic}};
constexpr std::array kFluidInits{EnumName<FluidInit>{"uniform", FluidInit::Uniform},
                                 EnumName<FluidInit>{"rest", FluidInit::Rest},
                                 EnumName<FluidInit>{"taylor_green", FluidInit::TaylorGreen}};
constexpr std::array kFluidSolvers{
    EnumName<FluidSolverKind>{"fdm", FluidSolverKind::Fdm},
    EnumName<FluidSolverKind>{"cholmod", FluidSolverKind::Cholmod},
    EnumName<FluidSolverKind>{"factored", FluidSolverKind::Factored}};
constexpr std::array kFluidModels{
    EnumName<FluidModelKind>{"none", FluidModelKind::None},
    EnumName<FluidModelKind>{"navier_stokes", FluidModelKind::NavierStokes}};
constexpr std::array kElectrodeKinds{
    EnumName<ElectrodeKind>{"continuous", ElectrodeKind::Continuous},
    EnumName<ElectrodeKind>{"segment", ElectrodeKind::Segment}};
constexpr std::array kElectrodeLoads{
    EnumName<ElectrodeLoad>{"resistor", ElectrodeLoad::Resistor},
    EnumName<ElectrodeLoad>{"rectifier", ElectrodeLoad::Rectifier},
    EnumName<ElectrodeLoad>{"sshi", ElectrodeLoad::Sshi},
    EnumName<ElectrodeLoad>{"sece", ElectrodeLoad::Sece},
    EnumName<ElectrodeLoad>{"series_sshi", ElectrodeLoad::SeriesSshi},
    EnumName<ElectrodeLoad>{"sshi_ac", ElectrodeLoad::SshiAc}};
constexpr std::array kDiodeModels{EnumName<DiodeModel>{"ideal", DiodeModel::Ideal},
                                  EnumName<DiodeModel>{"shockley", DiodeModel::Shockley}};

constexpr std::array kRunUntils{EnumName<RunUntil>{"t_end", RunUntil::TEnd},
                                EnumName<RunUntil>{"settled", RunUntil::Settled}};

template <class E> const char* name_of(E value) {
  for (const EnumName<E>& entry : enum_names<E>())
    if (entry.value == value) return entry.name;
  return "?"; // only reachable through a cast of an out-of-range integer
}

} // namespace

template <> std::span<const EnumName<Ends>> enum_names<Ends>() { return kEnds; }
template <> std::span<const EnumName<HeaveStart>> enum_names<HeaveStart>() { return kHeaveStarts; }
template <> std::span<const EnumName<Orientation>> enum_names<Orientation>() {
  return kOrientations;
}
template <> std::span<const EnumName<ShapeKind>> enum_names<ShapeKind>() { return kShapes; }
template <> std::span<const EnumName<Method>> enum_names<Method>() { return kMethods; }
template <> std::span<const EnumName<BodyKind>> enum_names<BodyKind>() { return kBodyKinds; }
template <> std::span<const EnumName<BoundaryKind>> enum_names<BoundaryKind>() {
  return kBoundaryKinds;
}
template <> std::span<const EnumName<FluidInit>> enum_names<FluidInit>() { return kFluidInits; }
template <> std::span<const EnumName<FluidSolverKind>> enum_names<FluidSolverKind>() {
  return kFluidSolvers;
}
template <> std::span<const EnumName<FluidModelKind>> enum_names<FluidModelKind>() {
  return kFluidModels;
}

template <> std::span<const EnumName<ElectrodeKind>> enum_names<ElectrodeKind>() {
  return kElectrodeKinds;
}
template <> std::span<const EnumName<ElectrodeLoad>> enum_names<ElectrodeLoad>() {
  return kElectrodeLoads;
}

template <> std::span<const EnumName<DiodeModel>> enum_names<DiodeModel>() {
  return kDiodeModels;
}

template <> std::span<const EnumName<RunUntil>> enum_names<RunUntil>() { return kRunUntils; }

const char* to_string(Ends e) { return name_of(e); }
const char* to_string(HeaveStart s) { return name_of(s); }
const char* to_string(Orientation o) { return name_of(o); }
const char* to_string(ShapeKind s) { return name_of(s); }
const char* to_string(Method m) { return name_of(m); }
const char* to_string(BodyKind k) { return name_of(k); }
const char* to_string(BoundaryKind b) { return name_of(b); }
const char* to_string(FluidInit i) { return name_of(i); }
const char* to_string(FluidSolverKind k) { return name_of(k); }
const char* to_string(FluidModelKind m) { return name_of(m); }
const char* to_string(ElectrodeKind k) { return name_of(k); }
const char* to_string(ElectrodeLoad l) { return name_of(l); }
const char* to_string(DiodeModel d) { return name_of(d); }
const char* to_string(RunUntil u) { return name_of(u); }

} // namespace piezoflag

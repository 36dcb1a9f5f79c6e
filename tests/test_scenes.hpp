#pragma once
// Scenes several test sources run, each in one place.

namespace piezoflag::testing {

/// A coupled case small enough for a unit test (30 fluid steps, well under a second): a
/// flag on an 80 x 50 grid, samples every 0.01, checkpoints every 0.1, to t = 0.4.
inline constexpr const char* kTinyFlagCase = R"(
[run]
t_end = 0.4
sample_dt = 0.01
[flag]
n_segments = 16
stiffness = 0.25
[flag.initial]
shape = "loaded"
amplitude = 0.1
[circuit]
alpha = 0.9
beta = 0.3
[fluid]
model = "navier_stokes"
re = 100
[fluid.x]
range = [-1.5, 3]
cells = 80
uniform = [-0.5, 1.8]
spacing = 0.05
[fluid.y]
range = [-1.5, 1.5]
cells = 50
uniform = [-0.8, 0.8]
spacing = 0.05
[coupling]
checkpoint_dt = 0.1
)";

} // namespace piezoflag::testing

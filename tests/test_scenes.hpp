#pragma once
// Scenes several test sources run, each in one place.

#include <string>

#include "test_helpers.hpp"

namespace piezoflag::testing {

/// A coupled case small enough for a unit test (30 fluid steps, well under a second): a
/// flag on an 80 x 50 grid, samples every 0.01, checkpoints every 0.1, to t = 0.4. One
/// file, tests/scenes/tiny_flag.toml, which the command-line tests run too.
inline const std::string kTinyFlagCase = read_text(PIEZOFLAG_TEST_SCENES_DIR "/tiny_flag.toml");

/// The section 4 flag (K* = 0.25, N = 80) released from a loaded shape, to t = 1, without
/// its circuit: kFlagH002 below adds the paper's RC circuit, a test its own electrodes.
inline constexpr const char* kFlagH002Run = R"(
[run]
t_end = 1.0
sample_dt = 0.01
[flag]
n_segments = 80
stiffness = 0.25
[flag.initial]
shape = "loaded"
amplitude = 0.1
)";

/// The flow around it: Re 200 on the coarse flag grid, h = 0.02 in the uniform block
/// [-0.5, 2.5] x [-1.2, 1.2] (210 x 180 cells on [-3, 6] x [-3, 3]).
inline constexpr const char* kFlowH002 = R"(
[fluid]
model = "navier_stokes"
re = 200
[fluid.x]
range = [-3, 6]
cells = 210
uniform = [-0.5, 2.5]
spacing = 0.02
[fluid.y]
range = [-3, 3]
cells = 180
uniform = [-1.2, 1.2]
spacing = 0.02
)";

/// The section 4 flag with the paper's RC circuit (alpha = 0.9, beta = 0.3) in that flow.
inline const std::string kFlagH002 =
    std::string(kFlagH002Run) + "[circuit]\nalpha = 0.9\nbeta = 0.3\n" + kFlowH002;

} // namespace piezoflag::testing

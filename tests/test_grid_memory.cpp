// The memory budget's bytes per grid cell (kGridBytesPerCell) is the measured one: the
// slope of the peak resident size against the cells in docs/data/grid_memory.csv
// (scripts/measure_grid_memory.sh), within 15% (the fixed part of the program and the
// allocator's rounding move the two points by a few MB).
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "config/run_budget.hpp"
#include "output/run_reader.hpp"
#include "test_helpers.hpp"

using namespace piezoflag;
namespace fs = std::filesystem;

TEST_SUITE("grid_memory" * piezoflag::testing::unit) {
  TEST_CASE("kGridBytesPerCell is the slope of the committed measurement") {
    const fs::path data = fs::path(PIEZOFLAG_EXAMPLES_DIR).parent_path() / "docs" / "data" /
                          "grid_memory.csv";
    const output::TimeSeriesTable t = output::TimeSeriesTable::read(data);
    const std::vector<double>& cells = t.column("cells");
    const std::vector<double>& kb = t.column("max_rss_kb");
    REQUIRE(cells.size() == 2);
    const double slope = (kb[1] - kb[0]) * 1024 / (cells[1] - cells[0]);
    CAPTURE(slope);
    CHECK(std::abs(slope / kGridBytesPerCell - 1) < 0.15);
  }
}

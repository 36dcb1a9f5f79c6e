#include "output/fields_h5.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "output/atomic_file.hpp"
#include "output/hdf5_errors.hpp"
#include "util/provenance.hpp"

namespace piezoflag::output {

namespace {

/// Rethrows an HDF5 exception as std::runtime_error naming the file and the object.
[[noreturn]] void rethrow(const H5::Exception& e, const std::filesystem::path& path,
                          const std::string& object) {
  throw std::runtime_error(fmt::format("HDF5 file '{}', {}: {}", path.string(), object,
                                       hdf5_failure(e.getFuncName() + " failed: " +
                                                    e.getDetailMsg())));
}

/// Variable-length UTF-8 strings: h5py reads them as str, not bytes.
H5::StrType string_type() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

/// Opens attribute `name` if it exists with the wanted type class, else (re)creates it.
/// Replacing an attribute of another type keeps set_attribute() free of type clashes.
H5::Attribute open_or_create_attribute(H5::H5Object& obj, const std::string& name,
                                       const H5::DataType& type) {
  if (obj.attrExists(name)) {
    H5::Attribute a = obj.openAttribute(name);
    if (a.getTypeClass() == type.getClass()) return a;
    a.close();
    obj.removeAttr(name);
  }
  return obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
}

void write_string_attribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  const H5::StrType type = string_type();
  open_or_create_attribute(obj, name, type).write(type, value);
}

void write_double_attribute(H5::H5Object& obj, const std::string& name, double value) {
  const H5::DataType& type = H5::PredType::NATIVE_DOUBLE;
  open_or_create_attribute(obj, name, type).write(type, &value);
}

/// The provenance (util/provenance.hpp) as root attributes: one string attribute per
/// field, "provenance_<key>", and the whole object as JSON in "provenance".
void write_provenance_attributes(H5::H5Object& obj) {
  const nlohmann::json pv = provenance();
  for (const auto& [key, value] : pv.items())
    write_string_attribute(obj, "provenance_" + key,
                           value.is_string() ? value.get<std::string>() : value.dump());
  write_string_attribute(obj, "provenance", pv.dump());
}

void describe(H5::DataSet& ds, const char* units, const char* description) {
  write_string_attribute(ds, "units", units);
  write_string_attribute(ds, "description", description);
}

/// Rows per chunk: about 64 KiB per chunk, so that appending one row at a time does
/// not rewrite large chunks, and reading a time range is not one I/O per row.
hsize_t chunk_rows(std::size_t width) {
  const std::size_t rows = (64 * 1024) / (sizeof(double) * std::max<std::size_t>(width, 1));
  return static_cast<hsize_t>(std::clamp<std::size_t>(rows, 1, 1024));
}

void check_length(const char* name, std::size_t got, std::size_t want) {
  if (got != want)
    throw std::invalid_argument(
        fmt::format("FieldsH5::append: '{}' has {} entries, expected {}", name, got, want));
}

void check_grid_length(const char* name, std::size_t got, std::size_t want) {
  if (got != want)
    throw std::invalid_argument(
        fmt::format("FieldsH5::append_grid: '{}' has {} entries, expected {}", name, got, want));
}

void check_axis(const char* name, std::span<const double> values) {
  if (values.size() < 2)
    throw std::invalid_argument(fmt::format(
        "FieldsH5::add_grid: '{}' has {} values, need at least 2", name, values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]) || (i > 0 && !(values[i] > values[i - 1])))
      throw std::invalid_argument(fmt::format(
          "FieldsH5::add_grid: '{}' must be finite and strictly increasing; entry {} is {}", name,
          i, values[i]));
  }
}

std::size_t checked_node_count(const std::filesystem::path& path, std::span<const double> s_nodes,
                               std::span<const double> s_mid) {
  if (s_nodes.size() < 2 || s_mid.size() + 1 != s_nodes.size())
    throw std::invalid_argument(
        fmt::format("FieldsH5 '{}': need N+1 >= 2 nodes and N midpoints, got {} and {}",
                    path.string(), s_nodes.size(), s_mid.size()));
  return s_nodes.size();
}

H5::H5File create_file(const std::filesystem::path& path) {
  H5::Exception::dontPrint(); // errors are reported by our exceptions, not on stderr
  try {
    return H5::H5File(path.string(), H5F_ACC_TRUNC);
  } catch (const H5::Exception& e) {
    rethrow(e, path, "creating the file");
  }
}

/// "/fluid/u" for `name` u in group /fluid, "/s" for s in the root group (for messages).
std::string object_path(const H5::Group& where, const std::string& name) {
  std::string group;
  try {
    group = where.getObjName();
  } catch (const H5::Exception&) {
  }
  if (group == "/") group.clear();
  return group + "/" + name;
}

/// fields.h5 -> fields.xmf, in the same directory.
std::filesystem::path xmf_path_for(const std::filesystem::path& h5) {
  std::filesystem::path p = h5;
  return p.replace_extension(".xmf");
}

/// A .xmf left by an earlier run would describe datasets the truncated .h5 no longer has.
void remove_stale_xmf(const std::filesystem::path& h5) {
  const auto xmf = xmf_path_for(h5);
  std::error_code ec;
  std::filesystem::remove(xmf, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot remove the stale XDMF file '{}': {}", xmf.string(), ec.message()));
}

// ---- XDMF (fields.xmf) -------------------------------------------------------------
// Written by hand: the format is a few fixed XML elements, and the Xdmf library is not a
// dependency. A Temporal collection of Uniform grids (XDMF Model and Format, xdmf.org),
// one per snapshot, each a 2DRectMesh (Dimensions "ny nx", slowest first) with VXVY
// geometry.
//
// Snapshot k of an (n, ny, nx) dataset is selected in the HDF DataItem itself, with the
// Xdmf3 heavy-data syntax "file.h5:/path|start:stride:count:dims" (one number per axis in
// each part; see XdmfCoreItemFactory::generateHeavyDataControllers). The Xdmf2-style
// ItemType="HyperSlab" (and "Function") DataItems are not used: ParaView 5.11's
// Xdmf3ReaderT skips attributes built from them ("Skipping unrecognized array type
// [None]"; checked with Debian 12's paraview 5.11 package).

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    case '\'': out += "&apos;"; break;
    default: out += c;
    }
  }
  return out;
}

/// What the .xmf describes: the grid's shape and snapshot times, each flag's node count and
/// dataset paths, each body's outline size, and the flag snapshot times.
struct XmfLayout {
  /// File name only: the .xmf sits beside the .h5. Xdmf splits the content at ':' and
  /// '|', so the name must have neither (fields.h5 has not).
  std::string h5_name;
  std::size_t nx = 0, ny = 0;
  std::vector<double> grid_times; ///< empty: no grid
  struct Flag {
    std::size_t n_nodes;
    std::string data;  ///< where x, v, curvature, tension live: "" (root) or "/flags/m"
    std::string group; ///< "/flags/m": segments, xyz
  };
  std::vector<Flag> flags;
  std::vector<double> flag_times;
  std::vector<std::size_t> body_points;
};

std::string hdf_item(const XmfLayout& g, const std::string& dims, const std::string& content,
                     const char* number = "Float\" Precision=\"8") {
  return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" "
                     "Format=\"HDF\">{}:{}</DataItem>",
                     dims, number, xml_escape(g.h5_name), content);
}

std::string join_dims(const std::vector<std::size_t>& d) {
  return fmt::format("{}", fmt::join(d, " "));
}

/// Row k of `dataset`, of shape (n, row...): the Xdmf3 hyperslab "start:stride:count:dims".
std::string row_item(const XmfLayout& g, const std::string& dataset, std::size_t k, std::size_t n,
                     const std::vector<std::size_t>& row) {
  std::vector<std::size_t> start{k}, stride{1}, count{1}, dims{n};
  for (std::size_t d : row)
    start.push_back(0), stride.push_back(1), count.push_back(d), dims.push_back(d);
  return hdf_item(g, join_dims(row),
                  fmt::format("{}|{}:{}:{}:{}", dataset, join_dims(start), join_dims(stride),
                              join_dims(count), join_dims(dims)));
}

std::string attribute(const std::string& name, const char* type, const char* center,
                      const std::string& item) {
  return fmt::format("          <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n"
                     "            {}\n"
                     "          </Attribute>\n",
                     name, type, center, item);
}

std::string fluid_grid(const XmfLayout& g, std::size_t k) {
  const std::size_t n = g.grid_times.size();
  std::string out =
      fmt::format("        <Grid Name=\"fluid\" GridType=\"Uniform\">\n"
                  "          <Topology TopologyType=\"2DRectMesh\" Dimensions=\"{1} {2}\"/>\n"
                  "          <Geometry GeometryType=\"VXVY\">\n"
                  "            {3}\n"
                  "            {4}\n"
                  "          </Geometry>\n",
                  g.grid_times[k], g.ny, g.nx, hdf_item(g, fmt::format("{}", g.nx), "/fluid/xc"),
                  hdf_item(g, fmt::format("{}", g.ny), "/fluid/yc"));
  for (const char* name : {"u", "v", "p", "vorticity"})
    out += attribute(name, "Scalar", "Node",
                     row_item(g, fmt::format("/fluid/{}", name), k, n, {g.ny, g.nx}));
  out += attribute("velocity", "Vector", "Node",
                   row_item(g, "/fluid/velocity", k, n, {g.ny, g.nx, 3}));
  out += "        </Grid>\n";
  return out;
}

/// A polyline of `segments` two-node segments (connectivity in `segments_path`).
std::string polyline_topology(const XmfLayout& g, std::size_t segments,
                              const std::string& segments_path) {
  return fmt::format(
      "          <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" "
      "NumberOfElements=\"{}\">\n"
      "            {}\n"
      "          </Topology>\n",
      segments, hdf_item(g, fmt::format("{} 2", segments), segments_path, "Int\" Precision=\"4"));
}

std::string flag_grid(const XmfLayout& g, std::size_t m, std::size_t r) {
  const XmfLayout::Flag& f = g.flags[m];
  const std::size_t n = g.flag_times.size(), N = f.n_nodes - 1;
  std::string out = fmt::format("        <Grid Name=\"flag_{}\" GridType=\"Uniform\">\n", m);
  out += polyline_topology(g, N, f.group + "/segments");
  out += fmt::format("          <Geometry GeometryType=\"XYZ\">\n"
                     "            {}\n"
                     "          </Geometry>\n",
                     row_item(g, f.group + "/xyz", r, n, {f.n_nodes, 3}));
  // "voltage", not "v": ParaView merges the arrays of a multiblock by name, and the
  // fluid has a v (y velocity).
  out += attribute("voltage", "Scalar", "Node", row_item(g, f.data + "/v", r, n, {f.n_nodes}));
  out += attribute("curvature", "Scalar", "Node",
                   row_item(g, f.data + "/curvature", r, n, {f.n_nodes}));
  out += attribute("tension", "Scalar", "Cell", row_item(g, f.data + "/tension", r, n, {N}));
  out += "        </Grid>\n";
  return out;
}

std::string body_grid(const XmfLayout& g, std::size_t k) {
  const std::size_t M = g.body_points[k];
  std::string out = fmt::format("        <Grid Name=\"body_{}\" GridType=\"Uniform\">\n", k);
  out += polyline_topology(g, M, fmt::format("/bodies/{}/segments", k));
  out += fmt::format("          <Geometry GeometryType=\"XYZ\">\n"
                     "            {}\n"
                     "          </Geometry>\n"
                     "        </Grid>\n",
                     hdf_item(g, fmt::format("{} 3", M), fmt::format("/bodies/{}/xyz", k)));
  return out;
}

/// The flag row written at time t (the driver writes the flags with every grid snapshot),
/// or none.
std::optional<std::size_t> flag_row_at(const XmfLayout& g, double t) {
  const auto it = std::lower_bound(g.flag_times.begin(), g.flag_times.end(), t);
  if (it == g.flag_times.end() || *it != t) return std::nullopt;
  return static_cast<std::size_t>(it - g.flag_times.begin());
}

std::string step(const XmfLayout& g, std::size_t k, double t, std::optional<std::size_t> grid,
                 std::optional<std::size_t> flag_row) {
  // fmt's "{}" for t is the shortest text that reads back to the same double.
  std::string out = fmt::format("      <Grid Name=\"step_{}\" GridType=\"Collection\" "
                                "CollectionType=\"Spatial\">\n"
                                "        <Time Value=\"{}\"/>\n",
                                k, t);
  if (grid) out += fluid_grid(g, *grid);
  if (flag_row)
    for (std::size_t m = 0; m < g.flags.size(); ++m)
      out += flag_grid(g, m, *flag_row);
  for (std::size_t b = 0; b < g.body_points.size(); ++b)
    out += body_grid(g, b);
  out += "      </Grid>\n";
  return out;
}

std::string xmf_document(const XmfLayout& g) {
  std::string out = "<?xml version=\"1.0\" ?>\n"
                    "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                    "<Xdmf Version=\"3.0\">\n"
                    "  <Domain>\n"
                    "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  if (!g.grid_times.empty()) {
    for (std::size_t k = 0; k < g.grid_times.size(); ++k)
      out += step(g, k, g.grid_times[k], k, flag_row_at(g, g.grid_times[k]));
  } else {
    for (std::size_t r = 0; r < g.flag_times.size(); ++r)
      out += step(g, r, g.flag_times[r], std::nullopt, r);
  }
  out += "    </Grid>\n"
         "  </Domain>\n"
         "</Xdmf>\n";
  return out;
}

void check_compression(int level) {
  if (level < 0 || level > 9)
    throw std::invalid_argument(
        fmt::format("FieldsH5: compression {} outside 0..9 (deflate levels)", level));
}

/// The filters of every dataset with data: optionally shuffle + deflate (series only:
/// the static arrays are a few KiB), then Fletcher32 last, so the checksum covers the
/// bytes as stored and a corrupted chunk is caught before it is inflated.
void add_filters(H5::DSetCreatPropList& props, int compression) {
  if (compression > 0) {
    props.setShuffle();
    props.setDeflate(compression);
  }
  props.setFletcher32();
}

} // namespace

FieldsH5::FieldsH5(const std::filesystem::path& path, std::span<const double> s_nodes,
                   std::span<const double> s_mid, int compression)
    : path_(path), file_(create_file((checked_node_count(path, s_nodes, s_mid), path))),
      compression_(compression) {
  check_compression(compression);
  remove_stale_xmf(path_);
  write_status_partial();
  write_provenance_attributes(file_);
  const std::size_t n_nodes = s_nodes.size(), n_seg = n_nodes - 1;
  create_static(file_, "s", s_nodes, "1", "arc length at the nodes, by L");
  create_static(file_, "s_mid", s_mid, "1", "arc length at the segment midpoints, by L");
  time_ = create_series(file_, "time", {}, "1", "time of the snapshot, by L/U");
  FlagSets f;
  f.n_nodes = n_nodes;
  f.x = create_series(file_, "x", {n_nodes}, "1", "node x position, lengths by L");
  f.y = create_series(file_, "y", {n_nodes}, "1", "node y position, lengths by L");
  f.v = create_series(file_, "v", {n_nodes}, "1",
                      "voltage at the nodes, normalized (docs/theory.md 'Non-dimensional form')");
  f.curvature = create_series(file_, "curvature", {n_nodes}, "1",
                              "signed curvature Lambda = X_ss . n at the nodes, by 1/L");
  f.tension = create_series(file_, "tension", {n_seg}, "1",
                            "tension sigma per segment, non-dimensional "
                            "(docs/theory.md 'Non-dimensional form')");
  flags_.push_back(f);
  create_flag_group(0, s_nodes, s_mid);
  flush("creating the datasets");
}

FieldsH5::FieldsH5(const std::filesystem::path& path, int compression, NoBeam)
    : path_(path), file_(create_file(path)), compression_(compression) {
  remove_stale_xmf(path_);
  write_status_partial();
  write_provenance_attributes(file_);
  flush("creating the file");
}

namespace {
void equal_segments(int N, std::vector<double>& s_nodes, std::vector<double>& s_mid) {
  s_nodes.resize(static_cast<std::size_t>(N) + 1);
  s_mid.resize(static_cast<std::size_t>(N));
  for (int k = 0; k <= N; ++k)
    s_nodes[k] = double(k) / N;
  for (int k = 0; k < N; ++k)
    s_mid[k] = (k + 0.5) / N;
}

} // namespace

FieldsH5 FieldsH5::for_beam(const std::filesystem::path& path, int n_segments, int compression) {
  check_compression(compression);
  std::vector<double> s_nodes, s_mid;
  equal_segments(n_segments, s_nodes, s_mid);
  return FieldsH5(path, s_nodes, s_mid, compression);
}

FieldsH5 FieldsH5::without_beam(const std::filesystem::path& path, int compression) {
  check_compression(compression);
  return FieldsH5(path, compression, NoBeam{});
}

FieldsH5 FieldsH5::reopen(const std::filesystem::path& path, double t_keep) {
  return FieldsH5(path, t_keep, Reopen{});
}

namespace {
std::vector<double> read_vector(const H5::DataSet& ds) {
  H5::DataSpace space = ds.getSpace();
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  std::vector<double> v(n);
  if (n > 0) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}

/// Rows of a time column at or before t_keep.
std::size_t rows_until(const std::vector<double>& times, double t_keep) {
  std::size_t n = 0;
  while (n < times.size() && times[n] <= t_keep + 1e-12 * std::max(1.0, std::abs(t_keep)))
    ++n;
  return n;
}

void shrink_rows(H5::DataSet& ds, std::size_t rows) {
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  dims[0] = rows;
  ds.extend(dims.data()); // H5Dset_extent: shrinking drops the rows beyond
}

hsize_t extent(const H5::DataSet& ds, int axis) {
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  return dims.at(static_cast<std::size_t>(axis));
}

std::string flag_group_path(std::size_t m) { return fmt::format("/flags/{}", m); }

/// std::runtime_error naming the file and the dataset unless `ds` has rank `rank` (a
/// file edited or written by another program: a wrong rank would index past its shape).
void require_rank(const H5::DataSet& ds, int rank, const std::filesystem::path& file,
                  const std::string& name) {
  const int got = ds.getSpace().getSimpleExtentNdims();
  if (got != rank)
    throw std::runtime_error(fmt::format("fields file '{}': dataset /{} has rank {}, not {}",
                                         file.string(), name, got, rank));
}
} // namespace

FieldsH5::Layout FieldsH5::check_reopen(const std::filesystem::path& path, double t_keep) {
  const FieldsH5 f(path, t_keep, Reopen{}, true);
  Layout out;
  for (const FlagSets& s : f.flags_)
    out.flag_nodes.push_back(s.n_nodes);
  return out;
}

FieldsH5::FieldsH5(const std::filesystem::path& path, double t_keep, Reopen, bool dry)
    : path_(path), dry_(dry) {
  try {
    if (!std::filesystem::is_regular_file(path))
      throw std::runtime_error(fmt::format("fields file '{}' is missing (or not a file): a "
                                           "restart continues it",
                                           path.string()));
    file_ = H5::H5File(path.string(), dry ? H5F_ACC_RDONLY : H5F_ACC_RDWR);
    if (file_.nameExists("time")) {
      time_ = file_.openDataSet("time");
      require_rank(time_, 1, path_, "time");
      flag_times_ = read_vector(time_);
      rows_ = rows_until(flag_times_, t_keep);
      flag_times_.resize(rows_);
      if (!dry) shrink_rows(time_, rows_);
      reopen_flags();
    }
    if (file_.nameExists("bodies")) {
      const H5::Group b = file_.openGroup("bodies");
      n_bodies_ = b.getNumObjs();
      for (std::size_t k = 0; k < n_bodies_; ++k)
        body_points_.push_back(extent(file_.openDataSet(fmt::format("/bodies/{}/xyz", k)), 0));
    }
    if (file_.nameExists("fluid")) {
      fluid_ = file_.openGroup("fluid");
      xc_ = read_vector(fluid_.openDataSet("xc"));
      yc_ = read_vector(fluid_.openDataSet("yc"));
      grid_time_ = fluid_.openDataSet("time");
      u_ = fluid_.openDataSet("u"), gv_ = fluid_.openDataSet("v");
      p_ = fluid_.openDataSet("p"), vorticity_ = fluid_.openDataSet("vorticity");
      require_rank(grid_time_, 1, path_, "fluid/time");
      for (const auto& [ds, name] : {std::pair{&u_, "u"}, {&gv_, "v"}, {&p_, "p"},
                                     {&vorticity_, "vorticity"}})
        require_rank(*ds, 3, path_, fmt::format("fluid/{}", name));
      grid_times_ = read_vector(grid_time_);
      grid_rows_ = rows_until(grid_times_, t_keep);
      grid_times_.resize(grid_rows_);
      if (!dry)
        for (H5::DataSet* ds : {&grid_time_, &u_, &gv_, &p_, &vorticity_})
          shrink_rows(*ds, grid_rows_);
    }
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "reopening for a restart");
  }
  if (dry) return;
  write_status_partial();
  flush("truncating to the checkpoint");
  write_xmf();
}

// Flag 0 is the root datasets; flags 1.. their /flags/m groups (a file written before
// the /flags groups existed has the root ones only).
void FieldsH5::reopen_flags() {
  for (std::size_t m = 0;; ++m) {
    const std::string prefix = m == 0 ? "" : flag_group_path(m);
    if (m > 0 && (!file_.nameExists("flags") || !file_.nameExists(prefix.substr(1)))) break;
    FlagSets f;
    f.x = file_.openDataSet(prefix + "/x"), f.y = file_.openDataSet(prefix + "/y");
    f.v = file_.openDataSet(prefix + "/v");
    f.curvature = file_.openDataSet(prefix + "/curvature");
    f.tension = file_.openDataSet(prefix + "/tension");
    for (const auto& [ds, name] : {std::pair{&f.x, "x"}, {&f.y, "y"}, {&f.v, "v"},
                                   {&f.curvature, "curvature"}, {&f.tension, "tension"}})
      require_rank(*ds, 2, path_, (prefix + "/" + name).substr(1));
    f.n_nodes = extent(f.x, 1);
    f.rows = std::min<std::size_t>(rows_, extent(f.x, 0));
    if (!dry_)
      for (H5::DataSet* ds : {&f.x, &f.y, &f.v, &f.curvature, &f.tension})
        shrink_rows(*ds, f.rows);
    flags_.push_back(f);
  }
}

void FieldsH5::write_status_partial() {
  try {
    write_string_attribute(file_, "status", "partial");
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute status");
  }
}

std::vector<std::string> FieldsH5::dataset_names() {
  return {"s", "s_mid", "time", "x", "y", "v", "curvature", "tension"};
}

std::vector<std::string> FieldsH5::grid_dataset_names() {
  return {"/fluid/xc", "/fluid/yc", "/fluid/time",      "/fluid/u",
          "/fluid/v",  "/fluid/p",  "/fluid/vorticity", "/fluid/velocity"};
}

std::filesystem::path FieldsH5::xmf_path() const { return xmf_path_for(path_); }

// Static arrays are one chunk each: HDF5 filters (the checksum) need a chunked layout.
void FieldsH5::create_static(H5::Group& where, const std::string& name,
                             std::span<const double> values, const char* units,
                             const char* description) {
  try {
    const hsize_t dims[1] = {values.size()};
    H5::DSetCreatPropList props;
    props.setChunk(1, dims);
    add_filters(props, 0);
    H5::DataSet ds =
        where.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims), props);
    ds.write(values.data(), H5::PredType::NATIVE_DOUBLE);
    describe(ds, units, description);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset " + object_path(where, name));
  }
}

// The (n_points, 2) node pairs of a polyline: k, k+1 (and, closed, the last back to 0).
void FieldsH5::create_segments(H5::Group& where, std::size_t n_points, bool closed) {
  const std::size_t n_seg = closed ? n_points : n_points - 1;
  std::vector<std::int32_t> pairs;
  for (std::size_t k = 0; k < n_seg; ++k) {
    pairs.push_back(static_cast<std::int32_t>(k));
    pairs.push_back(static_cast<std::int32_t>((k + 1) % n_points));
  }
  try {
    const hsize_t dims[2] = {n_seg, 2};
    H5::DSetCreatPropList props;
    props.setChunk(2, dims);
    add_filters(props, 0);
    H5::DataSet ds =
        where.createDataSet("segments", H5::PredType::NATIVE_INT32, H5::DataSpace(2, dims), props);
    ds.write(pairs.data(), H5::PredType::NATIVE_INT32);
    describe(ds, "1", "node pairs (0-based) of the polyline's segments, for the .xmf");
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset " + object_path(where, "segments"));
  }
}

// /flags/m: for m = 0 soft links to the root datasets (readers of the older layout keep
// working, new ones see every flag alike), for m >= 1 datasets of their own; with the
// segments and the (x, y, 0) view for ParaView.
void FieldsH5::create_flag_group(std::size_t m, std::span<const double> s_nodes,
                                 std::span<const double> s_mid) {
  const std::string gpath = flag_group_path(m);
  try {
    if (!file_.nameExists("flags")) file_.createGroup("flags");
    H5::Group g = file_.createGroup(gpath);
    if (m == 0) {
      for (const char* name : {"s", "s_mid", "x", "y", "v", "curvature", "tension"})
        if (H5Lcreate_soft((std::string("/") + name).c_str(), g.getId(), name, H5P_DEFAULT,
                           H5P_DEFAULT) < 0)
          throw std::runtime_error(
              fmt::format("HDF5 file '{}': cannot link {}/{}", path_.string(), gpath, name));
    } else {
      const std::size_t n_nodes = s_nodes.size();
      create_static(g, "s", s_nodes, "1", "arc length at the nodes, by L");
      create_static(g, "s_mid", s_mid, "1", "arc length at the segment midpoints, by L");
      FlagSets f;
      f.n_nodes = n_nodes;
      f.x = create_series(g, "x", {n_nodes}, "1", "node x position, lengths by L");
      f.y = create_series(g, "y", {n_nodes}, "1", "node y position, lengths by L");
      f.v = create_series(g, "v", {n_nodes}, "1", "voltage at the nodes, normalized");
      f.curvature = create_series(g, "curvature", {n_nodes}, "1",
                                  "signed curvature Lambda = X_ss . n at the nodes, by 1/L");
      f.tension = create_series(g, "tension", {n_nodes - 1}, "1",
                                "tension sigma per segment, non-dimensional");
      flags_.push_back(f);
    }
    const std::string data = m == 0 ? "" : gpath;
    create_segments(g, s_nodes.size(), false);
    create_view(g, "xyz", data + "/x", data + "/y", {s_nodes.size()}, "1",
                "node positions (x, y, 0), lengths by L; a virtual view of x and y");
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "group " + gpath);
  }
}

std::size_t FieldsH5::add_flag(int n_segments) {
  if (flags_.empty())
    throw std::logic_error(fmt::format(
        "FieldsH5 '{}': add_flag() on a file made without beam datasets", path_.string()));
  if (rows_ > 0)
    throw std::logic_error(
        fmt::format("FieldsH5 '{}': add_flag() after the first snapshot", path_.string()));
  if (n_segments < 1)
    throw std::invalid_argument(
        fmt::format("FieldsH5 '{}': add_flag({}): need >= 1 segment", path_.string(), n_segments));
  std::vector<double> s_nodes, s_mid;
  equal_segments(n_segments, s_nodes, s_mid);
  const std::size_t m = flags_.size();
  create_flag_group(m, s_nodes, s_mid);
  flush("creating " + flag_group_path(m));
  return m;
}

void FieldsH5::add_body(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 3)
    throw std::invalid_argument(
        fmt::format("FieldsH5 '{}': add_body: need >= 3 points with x and y alike, got {} and {}",
                    path_.string(), x.size(), y.size()));
  const std::string gpath = fmt::format("/bodies/{}", n_bodies_);
  try {
    if (!file_.nameExists("bodies")) file_.createGroup("bodies");
    H5::Group g = file_.createGroup(gpath);
    std::vector<double> xyz;
    for (std::size_t i = 0; i < x.size(); ++i)
      xyz.insert(xyz.end(), {x[i], y[i], 0.0});
    const hsize_t dims[2] = {x.size(), 3};
    H5::DSetCreatPropList props;
    props.setChunk(2, dims);
    add_filters(props, 0);
    H5::DataSet ds =
        g.createDataSet("xyz", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, dims), props);
    ds.write(xyz.data(), H5::PredType::NATIVE_DOUBLE);
    describe(ds, "1", "outline points (x, y, 0) of a fixed body, lengths by L");
    create_segments(g, x.size(), true);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "group " + gpath);
  }
  ++n_bodies_;
  body_points_.push_back(x.size());
  flush("creating " + gpath);
}

// A series of snapshots, each of shape row_shape: dataset (n, row_shape...), n unlimited.
// 1-d rows are chunked by many rows (chunk_rows); a grid snapshot is already large, so
// it is one chunk: appending writes it whole, and reading snapshot k reads one chunk
// (and verifies one checksum).
H5::DataSet FieldsH5::create_series(H5::Group& where, const std::string& name,
                                    const std::vector<hsize_t>& row_shape, const char* units,
                                    const char* description) {
  try {
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk;
    dims.insert(dims.end(), row_shape.begin(), row_shape.end());
    maxdims.insert(maxdims.end(), row_shape.begin(), row_shape.end());
    if (row_shape.size() <= 1)
      chunk.push_back(chunk_rows(row_shape.empty() ? 0 : row_shape[0]));
    else
      chunk.push_back(1);
    chunk.insert(chunk.end(), row_shape.begin(), row_shape.end());
    const int rank = static_cast<int>(dims.size());
    H5::DSetCreatPropList props;
    props.setChunk(rank, chunk.data());
    add_filters(props, compression_);
    H5::DataSet ds = where.createDataSet(name, H5::PredType::NATIVE_DOUBLE,
                                         H5::DataSpace(rank, dims.data(), maxdims.data()), props);
    describe(ds, units, description);
    return ds;
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset " + object_path(where, name));
  }
}

void FieldsH5::check_sizes(const FieldSnapshot& snap, std::size_t n_nodes) const {
  check_length("x", snap.x.size(), n_nodes);
  check_length("y", snap.y.size(), n_nodes);
  check_length("v", snap.v.size(), n_nodes);
  check_length("curvature", snap.curvature.size(), n_nodes);
  check_length("tension", snap.tension.size(), n_nodes - 1);
}

void FieldsH5::append_flag_row(FlagSets& f, std::size_t row, const FieldSnapshot& snap,
                               const std::string& prefix) {
  append_slab(f.x, prefix + "/x", row, snap.x);
  append_slab(f.y, prefix + "/y", row, snap.y);
  append_slab(f.v, prefix + "/v", row, snap.v);
  append_slab(f.curvature, prefix + "/curvature", row, snap.curvature);
  append_slab(f.tension, prefix + "/tension", row, snap.tension);
  f.rows = row + 1;
}

void FieldsH5::append(const FieldSnapshot& snap) {
  if (flags_.empty())
    throw std::logic_error(fmt::format(
        "FieldsH5 '{}': append() of a beam snapshot to a file made without beam datasets",
        path_.string()));
  check_sizes(snap, flags_[0].n_nodes); // before any write: a bad snapshot leaves the file
  append_slab(time_, "/time", rows_, std::span<const double>(&snap.t, 1));
  append_flag_row(flags_[0], rows_, snap, "");
  ++rows_;
  flag_times_.push_back(snap.t);
  flush(fmt::format("flushing snapshot {}", rows_));
  // Without a grid the flags make the .xmf's steps; rewritten at rows 1, 2, 4, ... so that
  // the text written over a run stays within about twice the last file.
  if (xc_.empty() && (rows_ & (rows_ - 1)) == 0) write_xmf();
}

void FieldsH5::append_flag(std::size_t m, const FieldSnapshot& snap) {
  if (m == 0 || m >= flags_.size())
    throw std::invalid_argument(fmt::format("FieldsH5 '{}': append_flag({}): flags are 1..{}",
                                            path_.string(), m, flags_.size() - 1));
  FlagSets& f = flags_[m];
  check_sizes(snap, f.n_nodes);
  if (rows_ == 0 || f.rows != rows_ - 1 || snap.t != flag_times_.back())
    throw std::invalid_argument(fmt::format(
        "FieldsH5 '{}': append_flag({}) at t = {} does not belong to the last row (t = {}, "
        "flag rows {} of {})",
        path_.string(), m, snap.t, rows_ ? flag_times_.back() : 0.0, f.rows, rows_));
  append_flag_row(f, rows_ - 1, snap, flag_group_path(m));
  flush(fmt::format("flushing snapshot {} of flag {}", rows_, m));
}

void FieldsH5::add_grid(std::span<const double> xc, std::span<const double> yc) {
  if (!xc_.empty())
    throw std::logic_error(fmt::format("FieldsH5 '{}': add_grid() called twice", path_.string()));
  check_axis("xc", xc);
  check_axis("yc", yc);
  const hsize_t nx = xc.size(), ny = yc.size();
  try {
    fluid_ = file_.createGroup("fluid");
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "group /fluid");
  }
  create_static(fluid_, "xc", xc, "1", "cell-centre x coordinates, by L");
  create_static(fluid_, "yc", yc, "1", "cell-centre y coordinates, by L");
  grid_time_ = create_series(fluid_, "time", {}, "1", "time of the grid snapshot, by L/U");
  u_ = create_series(fluid_, "u", {ny, nx}, "1",
                     "x velocity at the cell centres, by U; [k, j, i] at (xc[i], yc[j])");
  gv_ = create_series(fluid_, "v", {ny, nx}, "1",
                      "y velocity at the cell centres, by U; [k, j, i] at (xc[i], yc[j])");
  p_ = create_series(fluid_, "p", {ny, nx}, "1",
                     "pressure at the cell centres, by rho U^2; [k, j, i] at (xc[i], yc[j])");
  vorticity_ = create_series(fluid_, "vorticity", {ny, nx}, "1",
                             "vorticity dv/dx - du/dy at the cell centres, by U/L; "
                             "[k, j, i] at (xc[i], yc[j])");
  create_view(fluid_, "velocity", "/fluid/u", "/fluid/v", {ny, nx}, "1",
              "velocity (u, v, 0) at the cell centres, by U; [k, j, i, c] at (xc[i], yc[j]); "
              "a virtual view of /fluid/u and /fluid/v");
  xc_.assign(xc.begin(), xc.end());
  yc_.assign(yc.begin(), yc.end());
  flush("creating the /fluid datasets");
}

// ParaView's vector filters (glyphs, stream tracers) want one 3-component array, its
// polylines one XYZ geometry, and its Xdmf3 reader cannot build either from two arrays (it
// skips Function DataItems). A virtual dataset gives readers (n, row..., 3) = (a, b, 0)
// without storing a and b twice: components 0 and 1 map to `x_path` and `y_path` ("." =
// this file), both with an unlimited first axis so the view grows with them; component 2
// is unmapped and reads as the fill value 0.
void FieldsH5::create_view(H5::Group& where, const std::string& name, const std::string& x_path,
                           const std::string& y_path, const std::vector<hsize_t>& row_shape,
                           const char* units, const char* description) {
  try {
    std::vector<hsize_t> sdims{0}, smax{H5S_UNLIMITED};
    sdims.insert(sdims.end(), row_shape.begin(), row_shape.end());
    smax.insert(smax.end(), row_shape.begin(), row_shape.end());
    std::vector<hsize_t> vdims = sdims, vmax = smax;
    vdims.push_back(3), vmax.push_back(3);
    const int vr = static_cast<int>(vdims.size()), sr = static_cast<int>(sdims.size());
    H5::DSetCreatPropList props;
    const double zero = 0.0;
    props.setFillValue(H5::PredType::NATIVE_DOUBLE, &zero);
    const std::string sources[2] = {x_path, y_path};
    for (hsize_t c = 0; c < 2; ++c) {
      H5::DataSpace vspace(vr, vdims.data(), vmax.data());
      std::vector<hsize_t> vstart(vdims.size(), 0), vstride(vdims.size(), 1),
          vcount(vdims.size(), 1), vblock = vdims;
      vstart.back() = c, vcount[0] = H5S_UNLIMITED, vblock[0] = 1, vblock.back() = 1;
      vspace.selectHyperslab(H5S_SELECT_SET, vcount.data(), vstart.data(), vstride.data(),
                             vblock.data());
      H5::DataSpace sspace(sr, sdims.data(), smax.data());
      std::vector<hsize_t> sstart(sdims.size(), 0), sstride(sdims.size(), 1),
          scount(sdims.size(), 1), sblock = sdims;
      scount[0] = H5S_UNLIMITED, sblock[0] = 1;
      sspace.selectHyperslab(H5S_SELECT_SET, scount.data(), sstart.data(), sstride.data(),
                             sblock.data());
      props.setVirtual(vspace, ".", sources[c].c_str(), sspace);
    }
    H5::DataSet ds = where.createDataSet(name, H5::PredType::NATIVE_DOUBLE,
                                         H5::DataSpace(vr, vdims.data(), vmax.data()), props);
    describe(ds, units, description);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset " + object_path(where, name));
  }
}

void FieldsH5::check_grid_sizes(const GridSnapshot& snap) const {
  check_grid_length("xc", snap.xc.size(), xc_.size());
  check_grid_length("yc", snap.yc.size(), yc_.size());
  if (snap.xc != xc_ || snap.yc != yc_)
    throw std::invalid_argument(fmt::format(
        "FieldsH5::append_grid '{}': the snapshot's xc/yc differ from the grid given to "
        "add_grid() (fields.h5 stores one static grid)",
        path_.string()));
  const std::size_t n = xc_.size() * yc_.size();
  check_grid_length("u", snap.u.size(), n);
  check_grid_length("v", snap.v.size(), n);
  check_grid_length("p", snap.p.size(), n);
  check_grid_length("vorticity", snap.vorticity.size(), n);
}

void FieldsH5::append_grid(const GridSnapshot& snap) {
  if (xc_.empty())
    throw std::logic_error(
        fmt::format("FieldsH5 '{}': append_grid() before add_grid()", path_.string()));
  check_grid_sizes(snap); // before any write, so a bad snapshot leaves both files as they were
  append_slab(grid_time_, "/fluid/time", grid_rows_, std::span<const double>(&snap.t, 1));
  append_slab(u_, "/fluid/u", grid_rows_, snap.u);
  append_slab(gv_, "/fluid/v", grid_rows_, snap.v);
  append_slab(p_, "/fluid/p", grid_rows_, snap.p);
  append_slab(vorticity_, "/fluid/vorticity", grid_rows_, snap.vorticity);
  ++grid_rows_;
  grid_times_.push_back(snap.t);
  // The .h5 is flushed before the .xmf names the new snapshot, so the .xmf never refers
  // to data that is not on disk.
  flush(fmt::format("flushing grid snapshot {}", grid_rows_));
  write_xmf();
}

void FieldsH5::write_xmf() const {
  if (xc_.empty() && rows_ == 0) return; // no snapshot yet: nothing for ParaView
  XmfLayout g;
  g.h5_name = path_.filename().string();
  g.nx = xc_.size(), g.ny = yc_.size();
  g.grid_times = grid_times_;
  g.flag_times = flag_times_;
  // Only rows every flag has (a run stopped between two flags' appends has a short one).
  std::size_t complete_rows = rows_;
  for (const FlagSets& f : flags_)
    complete_rows = std::min(complete_rows, f.rows);
  g.flag_times.resize(complete_rows);
  for (std::size_t m = 0; m < flags_.size(); ++m)
    g.flags.push_back({flags_[m].n_nodes, m == 0 ? "" : flag_group_path(m), flag_group_path(m)});
  // A file written before /flags existed has no segments or xyz: its flags stay out.
  try {
    if (!flags_.empty() && !file_.nameExists("flags")) g.flags.clear();
  } catch (const H5::Exception&) {
    g.flags.clear();
  }
  g.body_points = body_points_;
  write_text_atomically(xmf_path(), xmf_document(g));
}

// Grows `ds` to index + 1 snapshots and writes `values` (one snapshot, row-major) at
// `index`, the first axis.
void FieldsH5::append_slab(H5::DataSet& ds, const std::string& name, std::size_t index,
                           std::span<const double> values) {
  try {
    H5::DataSpace space = ds.getSpace();
    const int rank = space.getSimpleExtentNdims();
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    space.getSimpleExtentDims(dims.data());
    dims[0] = index + 1;
    ds.extend(dims.data());
    space = ds.getSpace();
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = index;
    count[0] = 1;
    space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
    const hsize_t mem_dims[1] = {values.size()};
    ds.write(values.data(), H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, mem_dims), space);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "dataset " + name);
  }
}

void FieldsH5::mark_complete() {
  set_attribute("status", std::string("complete"));
  write_xmf();
}

void FieldsH5::set_attribute(const std::string& name, double value) {
  try {
    write_double_attribute(file_, name, value);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute " + name);
  }
  flush("root attribute " + name);
}

void FieldsH5::set_attribute(const std::string& name, const std::string& value) {
  try {
    write_string_attribute(file_, name, value);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, "root attribute " + name);
  }
  flush("root attribute " + name);
}

// H5Fflush after every change: without it a crash can leave the superblock and
// B-trees stale, and the file unreadable.
FieldsH5::~FieldsH5() {
  if (std::uncaught_exceptions() > 0) quiet_.mute();
}

void FieldsH5::flush(const std::string& what) {
  try {
    file_.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    rethrow(e, path_, what);
  }
}

} // namespace piezoflag::output

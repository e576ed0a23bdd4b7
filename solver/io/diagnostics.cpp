// The per-cell diagnostics table and the SI reader of diagnostics.h5 (solver/io/diagnostics.hpp).
#include "solver/io/diagnostics.hpp"

#include <H5Cpp.h>

#include <map>
#include <stdexcept>

#include "solver/io/h5_text.hpp"
#include "solver/model/cell_roles.hpp"

namespace rbcflow {

namespace fs = std::filesystem;

const std::vector<CellSeriesInfo>& cellSeries() {
  static const std::vector<CellSeriesInfo> table = {
      {"centroid_x", "m", "mean node x, wrapped into the box", [](auto& c) { return c.centroid.x(); }},
      {"centroid_y", "m", "mean node y", [](auto& c) { return c.centroid.y(); }},
      {"velocity_x", "m/s", "mean node x-velocity", [](auto& c) { return c.velocity.x(); }},
      {"velocity_y", "m/s", "mean node y-velocity", [](auto& c) { return c.velocity.y(); }},
      {"di", "-", "deformation index x-extent / y-extent (paper Eq. 9)", [](auto& c) { return c.di; }},
      {"inclination", "deg", "principal axis angle to +x", [](auto& c) { return c.inclination; }},
      {"area_drift", "-", "(area - area0) / area0", [](auto& c) { return c.area_drift; }},
      {"perimeter_drift", "-", "(perimeter - perimeter0) / perimeter0",
       [](auto& c) { return c.perimeter_drift; }},
      {"energy_stretch", "J/m", "E_l (paper Eq. 1)", [](auto& c) { return c.energy.stretch; }},
      {"energy_bend", "J/m", "E_b (paper Eq. 2)", [](auto& c) { return c.energy.bend; }},
      {"energy_area", "J/m", "E_s (paper Eq. 3)", [](auto& c) { return c.energy.area; }},
      {"dp", "Pa", "mean plasma pressure in 1 um windows upstream minus downstream",
       [](auto& c) { return c.dp; }},
      {"next_distance", "m", "centre distance to the next cell downstream (0: none)",
       [](auto& c) { return c.next_distance; }},
  };
  return table;
}

std::size_t cellSeriesIndex(std::string_view name) {
  const auto& table = cellSeries();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (table[k].name == name) return k;
  throw std::invalid_argument("no cell diagnostic named '" + std::string(name) + "'");
}

const std::vector<double>& RunSeries::Cell::operator[](std::string_view name) const {
  const std::size_t k = cellSeriesIndex(name);
  if (k >= present.size() || !present[k])
    throw std::runtime_error(file.string() + ": /cells/cell_" + std::to_string(index) + "/" +
                             std::string(name) + ": missing");
  return values[k];
}

namespace {

// A series of doubles whose "unit" attribute must read `unit`.
std::vector<double> readSeries(H5::H5File& f, const std::string& path, std::string_view unit) {
  H5::DataSet ds = f.openDataSet(path);
  std::string stored;
  H5::Attribute a = ds.openAttribute("unit");
  a.read(a.getStrType(), stored);
  if (stored != unit)
    throw std::runtime_error(f.getFileName() + ": " + path + ": unit '" + stored + "', expected '" +
                             std::string(unit) + "'");
  std::vector<double> v(ds.getSpace().getSimpleExtentNpoints());
  if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}

}  // namespace

RunSeries readRunSeries(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw std::runtime_error(file.string() + ": file missing");
  RunSeries r;
  r.file = file;
  try {
    H5::Exception::dontPrint();
    H5::H5File f(file.string(), H5F_ACC_RDONLY);
    r.status = textAttr(f, "status").value_or("");
    r.scene = textAttr(f, "scene").value_or("");
    H5::DataSet step = f.openDataSet("/global/step");
    r.step.resize(step.getSpace().getSimpleExtentNpoints());
    if (!r.step.empty()) step.read(r.step.data(), H5::PredType::NATIVE_UINT64);
    r.t = readSeries(f, "/global/t", "s");
    H5::Group global = f.openGroup("/global");
    for (hsize_t i = 0; i < global.getNumObjs(); ++i) {
      const std::string name = global.getObjnameByIdx(i);
      if (name == "t" || name == "step") continue;
      H5::DataSet ds = global.openDataSet(name);
      std::vector<double> v(ds.getSpace().getSimpleExtentNpoints());
      if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);  // converted by HDF5
      r.global[name] = std::move(v);
    }
    // The cells in index order: /cells/cell_0, cell_1, ...
    if (!f.nameExists("/cells")) return r;
    H5::Group cells = f.openGroup("/cells");
    std::map<int, std::string> names;
    for (hsize_t i = 0; i < cells.getNumObjs(); ++i) {
      const std::string n = cells.getObjnameByIdx(i);
      if (n.rfind("cell_", 0) == 0) names[std::stoi(n.substr(5))] = "/cells/" + n + "/";
    }
    for (const auto& [k, group] : names) {
      RunSeries::Cell c;
      c.file = file;
      c.index = std::size_t(k);
      for (const CellSeriesInfo& s : cellSeries()) {
        const std::string path = group + std::string(s.name);
        c.present.push_back(f.nameExists(path));
        c.values.push_back(c.present.back() ? readSeries(f, path, s.unit) : std::vector<double>{});
      }
      r.cells.push_back(std::move(c));
    }
    std::vector<double> x0;
    for (const auto& c : r.cells) {
      const std::vector<double>& x = c.values[cellSeriesIndex("centroid_x")];
      x0.push_back(x.empty() ? 0.0 : x.front());
    }
    const std::vector<std::string> roles = cellRoles(x0);
    for (std::size_t k = 0; k < r.cells.size(); ++k) r.cells[k].role = roles[k];
  } catch (const H5::Exception& e) {
    throw std::runtime_error(file.string() + ": cannot read diagnostics (" + e.getDetailMsg() + ")");
  } catch (const std::logic_error&) {  // std::stoi: not a number, or out of range
    throw std::runtime_error(file.string() + ": /cells holds a group not named cell_<k>");
  }
  return r;
}

}  // namespace rbcflow

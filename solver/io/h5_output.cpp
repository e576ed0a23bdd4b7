#include "solver/io/h5_output.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "solver/base/file_io.hpp"
#include "solver/io/diagnostics.hpp"
#include "solver/io/h5_text.hpp"

namespace rbcflow {

namespace {

// One extendible 1D series with a unit attribute.
struct Series {
  H5::DataSet ds;
  H5::PredType type = H5::PredType::NATIVE_DOUBLE;
};

Series makeSeries(H5::Group& g, const std::string& name, const H5::PredType& type,
                  const std::string& unit, const std::string& doc) {
  hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {256};
  H5::DataSpace space(1, dims, maxdims);
  H5::DSetCreatPropList plist;
  plist.setChunk(1, chunk);
  Series s{g.createDataSet(name, type, space, plist), type};
  setTextAttr(s.ds, "unit", unit);
  setTextAttr(s.ds, "description", doc);
  return s;
}

template <class T>
void appendValue(Series& s, hsize_t n, T value) {
  hsize_t size[1] = {n + 1};
  s.ds.extend(size);
  H5::DataSpace file = s.ds.getSpace();
  hsize_t start[1] = {n}, count[1] = {1};
  file.selectHyperslab(H5S_SELECT_SET, count, start);
  H5::DataSpace mem(1, count);
  s.ds.write(&value, s.type, mem, file);
}

}  // namespace

struct DiagnosticsFile::Impl {
  std::string path, part;
  H5::H5File file;
  H5::Group global;
  Series step, t, dt, binding, ke, rho_dev, flow, vmax, leaks;
  // Per cell, in the order of cellSeries().
  std::vector<std::vector<Series>> cells;
  hsize_t rows = 0;
  bool failed = false;  // a write failed: the file keeps its temporary name
};

// A new file with empty series.
void createDiagnostics(DiagnosticsFile::Impl& m, const std::string& resolved_scene) {
  try {
    H5::Exception::dontPrint();
    m.file = H5::H5File(m.part, H5F_ACC_TRUNC);
    setTextAttr(m.file, "scene", resolved_scene);
    setTextAttr(m.file, "status", "running");
    m.global = m.file.createGroup("/global");
    const auto D = H5::PredType::NATIVE_DOUBLE;
    m.step = makeSeries(m.global, "step", H5::PredType::NATIVE_UINT64, "-", "step number");
    m.t = makeSeries(m.global, "t", D, "s", "simulated time");
    m.dt = makeSeries(m.global, "dt", D, "s", "last time step");
    m.binding = makeSeries(m.global, "binding_limit", H5::PredType::NATIVE_INT, "-",
                           "limit that set dt: 0 fixed, 1 acoustic, 2 viscous, 3 body_force, 4 membrane");
    m.ke = makeSeries(m.global, "kinetic_energy", D, "J/m", "fluid kinetic energy per unit depth");
    m.rho_dev = makeSeries(m.global, "max_density_deviation", D, "-", "max |rho/rho0 - 1|");
    m.flow = makeSeries(m.global, "flow_rate", D, "m^2/s",
                        "mean x-flux per unit depth, sum V_i u_i / L");
    m.vmax = makeSeries(m.global, "max_speed", D, "m/s", "largest fluid speed");
    m.leaks = makeSeries(m.global, "leaks", H5::PredType::NATIVE_UINT64, "-",
                         "fluid particles on the wrong side of a membrane");
  } catch (const H5::Exception& e) {
    throw std::runtime_error(m.part + ": cannot create HDF5 file (" + e.getDetailMsg() + ")");
  }
}

namespace {

// The step of a diagnostics file's last row; -1 when it cannot be read.
double lastStep(const std::string& file) {
  try {
    H5::Exception::dontPrint();
    H5::H5File f(file, H5F_ACC_RDONLY);
    H5::DataSet ds = f.openDataSet("/global/step");
    const hsize_t n = ds.getSpace().getSimpleExtentNpoints();
    if (n == 0) return 0;
    std::vector<std::uint64_t> steps(n);
    ds.read(steps.data(), H5::PredType::NATIVE_UINT64);
    return double(steps.back());
  } catch (const H5::Exception&) {
    return -1;
  }
}

}  // namespace

std::string diagnosticsResumeSource(const std::string& path) {
  const std::string journal = path + ".ckpt";
  std::error_code ec;
  const bool has_journal = std::filesystem::exists(journal, ec);
  if (!has_journal) return path;
  if (!std::filesystem::exists(path, ec)) return journal;
  // Both: a run killed between renaming its closed file and removing its journal; the newer wins.
  return lastStep(journal) > lastStep(path) ? journal : path;
}

DiagnosticsFile::DiagnosticsFile(const std::string& path, const std::string& resolved_scene)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->part = path + ".part";
  createDiagnostics(*impl_, resolved_scene);
}

DiagnosticsFile::DiagnosticsFile(const std::string& path, const std::string& resolved_scene,
                                 std::uint64_t first_new_step)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.path = path;
  m.part = path + ".part";
  const std::string source = diagnosticsResumeSource(path);
  if (!std::filesystem::exists(source)) {
    createDiagnostics(m, resolved_scene);
    return;
  }
  // Start again from a copy of the old file without the rows from first_new_step on.
  H5::Exception::dontPrint();
  std::error_code ec;
  std::filesystem::copy_file(source, m.part, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error(m.part + ": cannot copy " + source + " (" + ec.message() + ")");
  try {
    m.file = H5::H5File(m.part, H5F_ACC_RDWR);
    setTextAttr(m.file, "scene", resolved_scene);
    setTextAttr(m.file, "status", "running");
    m.global = m.file.openGroup("/global");
    auto open = [&](H5::Group& g, const char* name, const H5::PredType& type) {
      return Series{g.openDataSet(name), type};
    };
    const auto D = H5::PredType::NATIVE_DOUBLE;
    m.step = open(m.global, "step", H5::PredType::NATIVE_UINT64);
    m.t = open(m.global, "t", D);
    m.dt = open(m.global, "dt", D);
    m.binding = open(m.global, "binding_limit", H5::PredType::NATIVE_INT);
    m.ke = open(m.global, "kinetic_energy", D);
    m.rho_dev = open(m.global, "max_density_deviation", D);
    m.flow = open(m.global, "flow_rate", D);
    m.vmax = open(m.global, "max_speed", D);
    m.leaks = open(m.global, "leaks", H5::PredType::NATIVE_UINT64);
    // Rows to keep: those before first_new_step.
    const hsize_t rows = m.step.ds.getSpace().getSimpleExtentNpoints();
    std::vector<std::uint64_t> steps(rows);
    if (rows > 0) m.step.ds.read(steps.data(), H5::PredType::NATIVE_UINT64);
    hsize_t keep = 0;
    while (keep < rows && steps[keep] < first_new_step) ++keep;
    hsize_t size[1] = {keep};
    for (Series* s : {&m.step, &m.t, &m.dt, &m.binding, &m.ke, &m.rho_dev, &m.flow, &m.vmax, &m.leaks})
      s->ds.extend(size);
    if (m.file.nameExists("/cells")) {
      H5::Group root = m.file.openGroup("/cells");
      for (hsize_t c = 0; c < root.getNumObjs(); ++c) {
        H5::Group grp = root.openGroup("cell_" + std::to_string(c));
        std::vector<Series> series;
        for (const CellSeriesInfo& cs : cellSeries()) {
          series.push_back(open(grp, std::string(cs.name).c_str(), D));
          series.back().ds.extend(size);
        }
        m.cells.push_back(std::move(series));
      }
    }
    m.rows = keep;
    m.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw std::runtime_error(source + ": cannot continue this diagnostics file (" +
                             e.getDetailMsg() + ")");
  }
}

DiagnosticsFile::~DiagnosticsFile() {
  if (impl_ && impl_->file.getId() >= 0) {
    try {
      close("incomplete");
    } catch (...) {
    }
  }
}

void DiagnosticsFile::append(const GlobalDiagnostics& g, const std::vector<CellDiagnostics>& cells) {
  auto& m = *impl_;
  H5::Exception::dontPrint();  // per thread: appends may come from a writer thread
  try {
    // The cell groups are created with the first row of a new file (a resumed file that kept no
    // row has them already).
    if (m.rows == 0 && m.cells.empty() && !cells.empty()) {
      H5::Group root = m.file.createGroup("/cells");
      for (std::size_t c = 0; c < cells.size(); ++c) {
        H5::Group grp = root.createGroup("cell_" + std::to_string(c));
        std::vector<Series> series;
        for (const CellSeriesInfo& cs : cellSeries())
          series.push_back(makeSeries(grp, std::string(cs.name), H5::PredType::NATIVE_DOUBLE,
                                      std::string(cs.unit), std::string(cs.doc)));
        m.cells.push_back(std::move(series));
      }
    }
    if (cells.size() != m.cells.size())
      throw std::runtime_error(m.part + ": the number of cells changed during the run");
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (std::size_t k = 0; k < cellSeries().size(); ++k)
        appendValue(m.cells[c][k], m.rows, cellSeries()[k].value(cells[c]));
    appendValue(m.step, m.rows, static_cast<std::uint64_t>(g.step));
    appendValue(m.t, m.rows, g.t);
    appendValue(m.dt, m.rows, g.dt);
    appendValue(m.binding, m.rows, static_cast<int>(g.binding));
    appendValue(m.ke, m.rows, g.kinetic_energy);
    appendValue(m.rho_dev, m.rows, g.max_density_deviation);
    appendValue(m.flow, m.rows, g.flow_rate);
    appendValue(m.vmax, m.rows, g.max_speed);
    appendValue(m.leaks, m.rows, static_cast<std::uint64_t>(g.leaks));
    ++m.rows;
    m.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    m.failed = true;
    throw std::runtime_error(m.part + ": cannot write diagnostics (" + e.getDetailMsg() + ")");
  }
}

void DiagnosticsFile::setRunId(const std::string& id) {
  try {
    H5::Exception::dontPrint();
    setTextAttr(impl_->file, "run_id", id);
  } catch (const H5::Exception& e) {
    throw std::runtime_error(impl_->part + ": cannot write the run id (" + e.getDetailMsg() + ")");
  }
}

void DiagnosticsFile::journal() {
  auto& m = *impl_;
  if (m.file.getId() < 0 || m.failed) return;
  const std::string journal = m.path + ".ckpt";
  try {
    H5::Exception::dontPrint();
    m.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw std::runtime_error(m.part + ": cannot flush (" + e.getDetailMsg() + ")");
  }
  copyFileDurably(m.part, journal);
}

void DiagnosticsFile::close(const std::string& status) {
  auto& m = *impl_;
  if (m.file.getId() < 0) return;
  closeOrKeepPart(m.file, m.global, m.failed, m.part, m.path, status);
  // The journal of the rows is no longer needed once the file has its final name.
  std::error_code ec;
  std::filesystem::remove(m.path + ".ckpt", ec);
}

}  // namespace rbcflow

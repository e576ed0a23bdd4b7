#include "app/studies/ensemble.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solver/base/file_io.hpp"
#include "solver/io/h5_text.hpp"
#include "solver/scene/scene_parse.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;
using render::RunDiagnostics;

double replicaPeriod(const fs::path& run_dir) {
  const ParseResult p = parseSceneFile((run_dir / "scene.resolved.toml").string());
  if (!p.spec) throw std::runtime_error((run_dir / "scene.resolved.toml").string() +
                                        ": cannot read the replica's scene");
  return periodOf(*p.spec);
}

double periodOf(const SceneSpec& s) {
  return s.left.type == SideType::Periodic ? s.length * 1e6 : 0.0;  // [um], as centroid_x
}

double seriesAt(const std::vector<double>& ts, const std::vector<double>& v, double t) {
  const std::size_t n = std::min(ts.size(), v.size());
  if (n == 0 || t > ts[n - 1] + 1e-9 || t < ts.front() - 1e-9) return NAN;
  const auto it = std::lower_bound(ts.begin(), ts.begin() + std::ptrdiff_t(n), t - 1e-12);
  const std::size_t k = std::size_t(it - ts.begin());
  if (k == 0) return v[0];
  if (k >= n) return v[n - 1];
  const double w = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
  return v[k - 1] + w * (v[k] - v[k - 1]);
}

fs::path replicaDir(const fs::path& out, int r) { return out / ("replica_" + std::to_string(r)); }

std::string replicaOverride(int base_seed, int r) {
  // In 64 bits: past the key's range (2^31 - 1) the scene check refuses it by name.
  return "domain.lattice_seed=" + std::to_string(std::int64_t{base_seed} + r);
}

namespace {

// The quantities summarised: the member of a cell's diagnostics and of its summary, the name in
// ensemble.h5, and the SI unit with the factor from the plotting unit of RunDiagnostics.
struct Quantity {
  const char* name;
  std::vector<double> RunDiagnostics::Cell::*series;
  Ensemble::Stat Ensemble::Cell::*stat;
  const char* unit;
  double to_si;
};
constexpr Quantity kQuantities[] = {
    {"di", &RunDiagnostics::Cell::di, &Ensemble::Cell::di, "-", 1},
    {"velocity_x", &RunDiagnostics::Cell::velocity_x, &Ensemble::Cell::velocity_x, "m/s", 1e-3},
    {"next_distance", &RunDiagnostics::Cell::next_distance, &Ensemble::Cell::next_distance, "m", 1e-6},
    {"dp", &RunDiagnostics::Cell::dp, &Ensemble::Cell::dp, "Pa", 1},
    {"centroid_x", &RunDiagnostics::Cell::centroid_x, &Ensemble::Cell::centroid_x, "m", 1e-6},
    {"inclination", &RunDiagnostics::Cell::inclination, &Ensemble::Cell::inclination, "deg", 1},
};

}  // namespace

Ensemble summariseReplicas(std::vector<RunDiagnostics> runs, double period) {
  if (runs.empty()) throw std::runtime_error("an ensemble needs at least one replica");
  // Centres are stored wrapped into a periodic domain: a replica whose cell has crossed the
  // edge where replica 0's has not is moved by a period, so that the mean and the range are of
  // one position, not of two ends of the box.
  if (period > 0)
    for (std::size_t r = 1; r < runs.size(); ++r)
      for (std::size_t c = 0; c < runs[r].cells.size() && c < runs[0].cells.size(); ++c) {
        std::vector<double>& x = runs[r].cells[c].centroid_x;
        const std::vector<double>& x0 = runs[0].cells[c].centroid_x;
        for (std::size_t k = 0; k < x.size() && k < x0.size(); ++k)
          x[k] += period * std::round((x0[k] - x[k]) / period);
      }
  Ensemble e;
  const RunDiagnostics& first = runs.front();
  // The rows every replica has: replicas share the scene, so their output times agree; a
  // replica cut short (interrupted) limits the summary to its rows.
  std::size_t rows = first.t.size();
  for (const RunDiagnostics& r : runs) {
    e.members.push_back(r.name);
    if (r.cells.size() != first.cells.size())
      throw std::runtime_error(r.name + ": " + std::to_string(r.cells.size()) + " cells, " +
                               first.name + " has " + std::to_string(first.cells.size()) +
                               ": not replicas of one scene");
    rows = std::min(rows, r.t.size());
    for (const RunDiagnostics::Cell& c : r.cells)
      for (const Quantity& q : kQuantities) rows = std::min(rows, (c.*q.series).size());
  }
  for (const RunDiagnostics& r : runs)
    for (std::size_t k = 0; k < rows; ++k)
      // Output times are k * interval in every replica; 1e-9 ms is far below any interval.
      if (std::abs(r.t[k] - first.t[k]) > 1e-9)
        throw std::runtime_error(r.name + ": row " + std::to_string(k) + " is at t = " +
                                 std::to_string(r.t[k]) + " ms, " + first.name + "'s at " +
                                 std::to_string(first.t[k]) + " ms: not replicas of one scene");
  e.t.assign(first.t.begin(), first.t.begin() + std::ptrdiff_t(rows));
  const double n = double(runs.size());
  for (std::size_t c = 0; c < first.cells.size(); ++c) {
    Ensemble::Cell cell;
    cell.role = first.cells[c].role;
    for (const Quantity& q : kQuantities) {
      Ensemble::Stat& s = cell.*q.stat;
      for (std::size_t k = 0; k < rows; ++k) {
        double sum = 0, lo = INFINITY, hi = -INFINITY;
        for (const RunDiagnostics& r : runs) {
          const double v = (r.cells[c].*q.series)[k];
          sum += v;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        const double mean = sum / n;
        double ss = 0;
        for (const RunDiagnostics& r : runs) ss += std::pow((r.cells[c].*q.series)[k] - mean, 2);
        s.mean.push_back(mean);
        s.min.push_back(lo);
        s.max.push_back(hi);
        s.std.push_back(runs.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0);
      }
    }
    e.cells.push_back(std::move(cell));
  }
  return e;
}

namespace {

RunDiagnostics asRun(const Ensemble& e, const std::string& name, bool spread) {
  RunDiagnostics d;
  d.name = name;
  d.t = e.t;
  for (const Ensemble::Cell& c : e.cells) {
    RunDiagnostics::Cell out;
    out.role = c.role;
    for (const Quantity& q : kQuantities) {
      const Ensemble::Stat& s = c.*q.stat;
      std::vector<double>& v = out.*q.series;
      if (!spread) v = s.mean;
      else
        for (std::size_t k = 0; k < s.max.size(); ++k) v.push_back(s.max[k] - s.min[k]);
    }
    d.cells.push_back(std::move(out));
  }
  return d;
}

void writeVector(H5::Group& g, const std::string& name, const std::vector<double>& v,
                 double scale, const std::string& unit, const std::string& doc) {
  std::vector<double> si(v);
  for (double& x : si) x *= scale;
  hsize_t dims[1] = {si.size()};
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  if (!si.empty()) ds.write(si.data(), H5::PredType::NATIVE_DOUBLE);
  setTextAttr(ds, "unit", unit);
  setTextAttr(ds, "description", doc);
}

}  // namespace

RunDiagnostics ensembleMean(const Ensemble& e, const std::string& name) {
  RunDiagnostics d = asRun(e, name, false);
  // The band: the smallest and the largest replica's values.
  for (const Ensemble::Cell& c : e.cells) {
    RunDiagnostics::Cell lo, hi;
    lo.role = hi.role = c.role;
    for (const Quantity& q : kQuantities) {
      lo.*q.series = (c.*q.stat).min;
      hi.*q.series = (c.*q.stat).max;
    }
    d.lower.push_back(std::move(lo));
    d.upper.push_back(std::move(hi));
  }
  return d;
}

RunDiagnostics ensembleSpread(const Ensemble& e, const std::string& name) {
  return asRun(e, name, true);
}

void writeEnsembleH5(const fs::path& file, const Ensemble& e) {
  const fs::path part = file.string() + ".part";
  H5::Exception::dontPrint();
  try {
    H5::H5File f(part.string(), H5F_ACC_TRUNC);
    std::string members;
    for (const std::string& m : e.members) members += (members.empty() ? "" : ",") + m;
    setTextAttr(f, "members", members);
    const int k = int(e.replicas());
    f.createAttribute("replicas", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT, &k);
    H5::Group root = f.openGroup("/");
    writeVector(root, "t", e.t, 1e-3, "s", "output time");
    H5::Group cells = f.createGroup("/cells");
    for (std::size_t c = 0; c < e.cells.size(); ++c) {
      H5::Group g = cells.createGroup("cell_" + std::to_string(c));
      setTextAttr(g, "role", e.cells[c].role);
      for (const Quantity& q : kQuantities) {
        H5::Group qg = g.createGroup(q.name);
        const Ensemble::Stat& s = e.cells[c].*q.stat;
        writeVector(qg, "mean", s.mean, q.to_si, q.unit, "mean over the replicas");
        writeVector(qg, "min", s.min, q.to_si, q.unit, "smallest value of a replica");
        writeVector(qg, "max", s.max, q.to_si, q.unit, "largest value of a replica");
        writeVector(qg, "std", s.std, q.to_si, q.unit,
                    "sample standard deviation over the replicas (1/(K-1)); 0 for one replica");
      }
    }
  } catch (const H5::Exception& ex) {
    throw std::runtime_error(part.string() + ": cannot write the ensemble (" + ex.getDetailMsg() + ")");
  }
  renameIntoPlace(part, file);
}

Ensemble writeEnsembleOf(const fs::path& dir, const std::vector<fs::path>& replica_dirs) {
  std::vector<RunDiagnostics> runs;
  for (const fs::path& r : replica_dirs) runs.push_back(render::readRunDiagnostics(r));
  Ensemble e = summariseReplicas(std::move(runs), replicaPeriod(replica_dirs.front()));
  writeEnsembleH5(dir / "ensemble.h5", e);
  return e;
}

}  // namespace rbcflow::app

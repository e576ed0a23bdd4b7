// Checkpoint files (see checkpoint.hpp). Layout: root attributes format, version, scene,
// scene_fingerprint, status, then the state's numbers step, t, last_dt, last_limit, vmax, and
// run_id; datasets: the state's arrays position, velocity, acceleration, v_eval, x_at_build
// (n x 2), density, pressure, kappa (n) and cell_energy (cells x 3: stretch, bend, area), then
// kind (n, uint8). The state's names and order are those of forEachField (simulation.hpp).
#include "solver/io/checkpoint.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

#include "solver/base/file_io.hpp"
#include "solver/io/h5_text.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/scene/scene_check.hpp"

namespace rbcflow {

namespace {

constexpr const char* kFormat = "rbcflow checkpoint";
// Version 2: the file starts with a user block that holds a checksum of the rest, checked before
// HDF5 reads any of it (HDF5 itself is not safe against damaged files: a fuzzed one made it read
// freed memory).
constexpr int kVersion = 2;
constexpr std::size_t kUserBlock = 512;
constexpr const char* kMagic = "rbcflow checkpoint v2\n";

// FNV-1a over bytes.
std::uint64_t fnv1a(const unsigned char* b, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

template <class T>
void writeAttr(H5::H5Object& obj, const char* name, const H5::PredType& type, const T& value) {
  obj.createAttribute(name, type, H5::DataSpace()).write(type, &value);
}

// FNV-1a over an array's bytes: each dataset carries it, so that a flipped byte is found on load.
std::uint64_t checksum(const double* data, std::size_t count) {
  return fnv1a(reinterpret_cast<const unsigned char*>(data), count * sizeof(double));
}

void writeArray(H5::H5File& f, const char* name, const double* data, hsize_t rows, hsize_t cols,
                const char* unit) {
  hsize_t dims[2] = {rows, cols};
  H5::DataSet d = f.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(cols > 1 ? 2 : 1, dims));
  if (rows > 0) d.write(data, H5::PredType::NATIVE_DOUBLE);
  setTextAttr(d, "unit", unit);
  writeAttr(d, "checksum", H5::PredType::NATIVE_UINT64, checksum(data, rows * cols));
}

// How the rows of a state array lie in a dataset: doubles per row, and a row to and from them.
template <class T> struct Row;
template <> struct Row<double> {
  static constexpr hsize_t cols = 1;
  static void put(double v, double* out) { out[0] = v; }
  static double get(const double* in) { return in[0]; }
};
template <> struct Row<Vec2> {
  static constexpr hsize_t cols = 2;
  static void put(const Vec2& v, double* out) { out[0] = v.x(), out[1] = v.y(); }
  static Vec2 get(const double* in) { return Vec2(in[0], in[1]); }
};
template <> struct Row<MembraneEnergy> {  // stretch, bend, area
  static constexpr hsize_t cols = 3;
  static void put(const MembraneEnergy& e, double* out) {
    out[0] = e.stretch, out[1] = e.bend, out[2] = e.area;
  }
  static MembraneEnergy get(const double* in) { return {in[0], in[1], in[2]}; }
};

// A number of the state as a root attribute of its type (the time-step limit as its int); an
// array as a dataset of its rows with its unit.
void writeField(H5::H5File& f, const StateField& field, std::uint64_t v) {
  writeAttr(f, field.name, H5::PredType::NATIVE_UINT64, v);
}
void writeField(H5::H5File& f, const StateField& field, double v) {
  writeAttr(f, field.name, H5::PredType::NATIVE_DOUBLE, v);
}
void writeField(H5::H5File& f, const StateField& field, DtLimit v) {
  writeAttr(f, field.name, H5::PredType::NATIVE_INT, static_cast<int>(v));
}
template <class T>
void writeField(H5::H5File& f, const StateField& field, const std::vector<T>& rows) {
  std::vector<double> flat(rows.size() * Row<T>::cols);
  for (std::size_t i = 0; i < rows.size(); ++i) Row<T>::put(rows[i], flat.data() + i * Row<T>::cols);
  writeArray(f, field.name, flat.data(), rows.size(), Row<T>::cols, field.unit);
}

// Readers that name what is wrong.
struct Reader {
  const std::string& path;
  H5::H5File& f;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ": " + what);
  }
  bool hasAttr(const char* name) const { return f.attrExists(name); }
  template <class T>
  T attr(const char* name, const H5::PredType& type) const {
    if (!f.attrExists(name)) fail(std::string("damaged checkpoint: attribute '") + name + "' missing");
    T v{};
    f.openAttribute(name).read(type, &v);
    return v;
  }
  std::string text(const char* name) const {
    if (!f.attrExists(name)) fail(std::string("damaged checkpoint: attribute '") + name + "' missing");
    H5::Attribute a = f.openAttribute(name);
    std::string s;
    a.read(a.getStrType(), s);
    return s;
  }
  std::vector<double> doubles(const char* name, hsize_t rows, hsize_t cols) const {
    if (!f.nameExists(name)) fail(std::string("damaged checkpoint: dataset '") + name + "' missing");
    H5::DataSet d = f.openDataSet(name);
    H5::DataSpace s = d.getSpace();
    hsize_t dims[2] = {0, 1};
    const int rank = s.getSimpleExtentNdims();
    if (rank != (cols > 1 ? 2 : 1)) fail(std::string("damaged checkpoint: dataset '") + name + "' has the wrong shape");
    s.getSimpleExtentDims(dims);
    if (dims[0] != rows || (rank == 2 && dims[1] != cols))
      fail(std::string("damaged checkpoint: dataset '") + name + "' has " + std::to_string(dims[0]) +
           " rows, expected " + std::to_string(rows));
    std::vector<double> v(rows * cols);
    if (rows > 0) d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    // Checkpoints written before checksums existed have none; every newer one does.
    if (d.attrExists("checksum")) {
      std::uint64_t stored = 0;
      d.openAttribute("checksum").read(H5::PredType::NATIVE_UINT64, &stored);
      if (stored != checksum(v.data(), v.size()))
        fail(std::string("damaged checkpoint: dataset '") + name + "' does not match its checksum");
    }
    // Every value finite: a NaN or an infinity cannot be continued.
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        fail(std::string("dataset '") + name + "': value " + std::to_string(i / cols) +
             (cols > 1 ? "," + std::to_string(i % cols) : "") + " is not finite");
    return v;
  }
  // The rows of a dataset (the per-cell arrays have as many as the file says).
  hsize_t rowsOf(const char* name) const {
    if (!f.nameExists(name)) fail(std::string("damaged checkpoint: dataset '") + name + "' missing");
    hsize_t dims[H5S_MAX_RANK] = {};
    f.openDataSet(name).getSpace().getSimpleExtentDims(dims);
    return dims[0];
  }
  // A number of the state from its root attribute (the time-step limit checked to be one); an
  // array from its dataset of `rows` rows.
  void number(const StateField& field, std::uint64_t& v) const {
    v = attr<std::uint64_t>(field.name, H5::PredType::NATIVE_UINT64);
  }
  void number(const StateField& field, double& v) const {
    v = attr<double>(field.name, H5::PredType::NATIVE_DOUBLE);
  }
  void number(const StateField& field, DtLimit& v) const {
    const int limit = attr<int>(field.name, H5::PredType::NATIVE_INT);
    if (limit < 0 || limit > static_cast<int>(DtLimit::Membrane))
      fail(std::string("damaged checkpoint: bad ") + field.name);
    v = static_cast<DtLimit>(limit);
  }
  template <class T>
  void array(const StateField& field, hsize_t rows, std::vector<T>& v) const {
    const std::vector<double> flat = doubles(field.name, rows, Row<T>::cols);
    v.resize(rows);
    for (hsize_t i = 0; i < rows; ++i) v[i] = Row<T>::get(flat.data() + i * Row<T>::cols);
  }
};

}  // namespace

Checkpoint makeCheckpoint(const Simulation& sim, const std::string& scene, const std::string& status) {
  return {scene, status, sim.dynamicState(), sim.particles().kind};
}

void writeCheckpoint(const std::string& path, const Checkpoint& c) {
  const DynamicState& s = c.state;
  const std::string& scene = c.scene;
  const std::string& status = c.status;
  const hsize_t n = s.x.size();
  const std::string part = path + ".part";
  // The file is built in memory (HDF5's core driver) and written out by plain I/O: a full disk
  // is then an ordinary write error here, not a failure inside HDF5's own close.
  std::vector<char> image;
  try {
    H5::Exception::dontPrint();  // per thread: checkpoints are written on the writer thread
    H5::FileAccPropList fapl;
    fapl.setCore(1 << 20, false);
    H5::H5File f(part, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
    setTextAttr(f, "format", kFormat);
    writeAttr(f, "version", H5::PredType::NATIVE_INT, kVersion);
    setTextAttr(f, "scene", scene);
    writeAttr(f, "scene_fingerprint", H5::PredType::NATIVE_UINT64, sceneFingerprint(scene));
    setTextAttr(f, "status", status);
    // The state: its numbers as root attributes, run_id, then its arrays as datasets.
    forEachField(s, [&](const StateField& field, const auto& value) {
      if constexpr (!kStateArray<std::decay_t<decltype(value)>>) writeField(f, field, value);
    });
    if (!c.run_id.empty()) setTextAttr(f, "run_id", c.run_id);
    forEachField(s, [&](const StateField& field, const auto& value) {
      if constexpr (kStateArray<std::decay_t<decltype(value)>>) writeField(f, field, value);
    });
    std::vector<std::uint8_t> kind(n);
    for (hsize_t i = 0; i < n; ++i) kind[i] = static_cast<std::uint8_t>(c.kind[i]);
    hsize_t dims[1] = {n};
    H5::DataSet kd = f.createDataSet("kind", H5::PredType::NATIVE_UINT8, H5::DataSpace(1, dims));
    kd.write(kind.data(), H5::PredType::NATIVE_UINT8);
    setTextAttr(kd, "description", "0 plasma, 1 cytoplasm, 2 membrane, 3 wall");
    f.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(f.getId(), nullptr, 0);
    if (size <= 0) throw H5::FileIException("H5Fget_file_image", "no file image");
    // A user block in front of the HDF5 image (as h5jam makes one; HDF5 finds its superblock at
    // 512): the magic line and the checksum of the image.
    image.resize(kUserBlock + std::size_t(size));
    H5Fget_file_image(f.getId(), image.data() + kUserBlock, std::size_t(size));
    f.close();
    const auto* rest = reinterpret_cast<const unsigned char*>(image.data()) + kUserBlock;
    char header[kUserBlock] = {};
    std::snprintf(header, sizeof header, "%sfnv1a64 %016llx bytes %zu\n", kMagic,
                  static_cast<unsigned long long>(fnv1a(rest, std::size_t(size))), std::size_t(size));
    std::copy(header, header + kUserBlock, image.begin());
  } catch (const H5::Exception& e) {
    throw std::runtime_error(part + ": cannot build checkpoint (" + e.getDetailMsg() + ")");
  }
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    out.write(image.data(), std::streamsize(image.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(part, ec);
      throw std::runtime_error(part + ": cannot write checkpoint (disk full or not writable)");
    }
  }
  renameIntoPlace(part, path);
}

// The file's user block says it is a checkpoint of this version, and its checksum matches the
// rest of the file; only then does HDF5 read it.
void checkFileChecksum(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  const double memory = physicalMemoryBytes();
  if (ec || (memory > 0 && double(size) > memory))
    throw std::runtime_error(path + ": larger than this machine's memory");
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() <= kUserBlock || bytes.compare(0, std::strlen(kMagic), kMagic) != 0) {
    if (bytes.compare(0, 8, "\x89HDF\r\n\x1a\n") == 0)
      throw std::runtime_error(path + ": not an rbcflow checkpoint of format version " +
                               std::to_string(kVersion) + " (an HDF5 file without its checksum "
                               "header; checkpoints of version 1 are not read)");
    throw std::runtime_error(path + ": not an HDF5 file, or damaged (no rbcflow checkpoint header)");
  }
  unsigned long long stored = 0;
  std::size_t length = 0;
  if (std::sscanf(bytes.c_str() + std::strlen(kMagic), "fnv1a64 %llx bytes %zu", &stored, &length) != 2 ||
      length != bytes.size() - kUserBlock ||
      stored != fnv1a(reinterpret_cast<const unsigned char*>(bytes.data()) + kUserBlock, length))
    throw std::runtime_error(path + ": damaged checkpoint: the file does not match its checksum "
                             "(truncated, or bytes changed)");
}

Checkpoint readCheckpoint(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such checkpoint file");
  checkFileChecksum(path);
  H5::Exception::dontPrint();
  H5::H5File f;
  try {
    f = H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    throw std::runtime_error(path + ": not an HDF5 file, or damaged (cannot open it)");
  }
  try {
    Reader r{path, f};
    if (!r.hasAttr("format") || r.text("format") != kFormat)
      r.fail("not an rbcflow checkpoint (no 'format' attribute saying \"rbcflow checkpoint\")");
    const int version = r.attr<int>("version", H5::PredType::NATIVE_INT);
    if (version != kVersion)
      r.fail("checkpoint format version " + std::to_string(version) + ", this rbcflow reads " +
             std::to_string(kVersion));
    Checkpoint c;
    c.scene = r.text("scene");
    if (sceneFingerprint(c.scene) != r.attr<std::uint64_t>("scene_fingerprint", H5::PredType::NATIVE_UINT64))
      r.fail("damaged checkpoint: the scene text does not match its fingerprint");
    c.status = r.text("status");
    if (r.hasAttr("run_id")) c.run_id = r.text("run_id");
    // The state's numbers, the particle kinds, then the state's arrays (each particle's or,
    // as many as the file holds, each cell's).
    DynamicState& s = c.state;
    forEachField(s, [&](const StateField& field, auto& value) {
      if constexpr (!kStateArray<std::decay_t<decltype(value)>>) r.number(field, value);
    });
    if (!f.nameExists("kind")) r.fail("damaged checkpoint: dataset 'kind' missing");
    H5::DataSet kd = f.openDataSet("kind");
    const hsize_t n = kd.getSpace().getSimpleExtentNpoints();
    std::vector<std::uint8_t> kind(n);
    if (n > 0) kd.read(kind.data(), H5::PredType::NATIVE_UINT8);
    for (std::uint8_t k : kind) {
      if (k > static_cast<std::uint8_t>(Kind::Wall)) r.fail("damaged checkpoint: bad particle kind");
      c.kind.push_back(static_cast<Kind>(k));
    }
    forEachField(s, [&](const StateField& field, auto& value) {
      if constexpr (kStateArray<std::decay_t<decltype(value)>>)
        r.array(field, field.per_cell ? r.rowsOf(field.name) : n, value);
    });
    // A state that can be continued: a time that is a time, positive densities.
    if (!std::isfinite(s.t) || s.t < 0) r.fail("attribute 't' = " + std::to_string(s.t) + " is not a time >= 0");
    if ((s.t > 0) != (s.step > 0))
      r.fail("attributes 'step' = " + std::to_string(s.step) + " and 't' = " + std::to_string(s.t) +
             " do not agree (one is zero, the other not)");
    if (!std::isfinite(s.last_dt) || s.last_dt < 0) r.fail("attribute 'last_dt' is not a step >= 0");
    if (!std::isfinite(s.vmax) || s.vmax < 0) r.fail("attribute 'vmax' is not a speed >= 0");
    for (std::size_t i = 0; i < s.rho.size(); ++i)
      if (!(s.rho[i] > 0))
        r.fail("dataset 'density': particle " + std::to_string(i) + " has density " +
               std::to_string(s.rho[i]) + " (must be > 0)");
    return c;
  } catch (const H5::Exception& e) {
    throw std::runtime_error(path + ": damaged checkpoint (" + e.getDetailMsg() + ")");
  }
}

void restoreCheckpoint(Simulation& sim, const Checkpoint& c, const std::string& path) {
  // Positions inside the domain and its wall layers (walls lie up to wall_layers dx outside it).
  const SceneSpec& spec = sim.spec();
  const double margin = (sim.derived().wall_layers + 2) * spec.dx;
  // So do the positions of the last neighbour-list build, from which restore() rebuilds the lists.
  for (const auto& [name, positions] : {std::pair{"position", &c.state.x}, std::pair{"x_at_build", &c.state.x_at_build}})
    for (std::size_t i = 0; i < positions->size(); ++i) {
      const Vec2& x = (*positions)[i];
      if (!(x.x() >= -margin && x.x() <= spec.length + margin && x.y() >= -margin &&
            x.y() <= spec.height + margin))
        throw std::runtime_error(path + ": dataset '" + name + "': particle " + std::to_string(i) +
                                 " at (" + std::to_string(x.x()) + ", " + std::to_string(x.y()) +
                                 ") m lies outside the domain");
    }
  if (c.kind != sim.particles().kind)
    throw std::runtime_error(path + ": the state does not fit the scene (" +
                             std::to_string(c.kind.size()) + " particles of other kinds than the " +
                             std::to_string(sim.particles().size()) + " the scene seeds)");
  try {
    sim.restore(c.state);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": the state does not fit the scene (" + e.what() + ")");
  }
}

}  // namespace rbcflow

// fields.h5 (see h5_fields.hpp).
#include "solver/io/h5_fields.hpp"

#include <H5Cpp.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "solver/base/file_io.hpp"
#include "solver/io/h5_text.hpp"

namespace rbcflow {

namespace {

std::string frameName(std::uint64_t step) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%09llu", static_cast<unsigned long long>(step));
  return name;
}

}  // namespace

struct FieldsFile::Impl {
  std::string path, part;
  std::vector<std::string> fields;
  H5::H5File file;
  H5::Group frames;
  bool failed = false;  // a write failed: the file keeps its temporary name
};

FieldsFile::FieldsFile(const std::string& path, const std::string& resolved_scene,
                       std::vector<std::string> fields, std::optional<std::uint64_t> first_new_step)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.path = path;
  m.part = path + ".part";
  m.fields = std::move(fields);
  for (const std::string& f : m.fields)
    if (!findParticleField(f)) throw std::invalid_argument("unknown particle field '" + f + "'");
  H5::Exception::dontPrint();
  try {
    if (first_new_step && std::filesystem::exists(path)) {
      // Continue: a copy of the old file without the frames from first_new_step on.
      std::filesystem::copy_file(path, m.part, std::filesystem::copy_options::overwrite_existing);
      m.file = H5::H5File(m.part, H5F_ACC_RDWR);
      m.frames = m.file.openGroup("/frames");
      std::vector<std::string> drop;
      for (hsize_t k = 0; k < m.frames.getNumObjs(); ++k) {
        const std::string name = m.frames.getObjnameByIdx(k);
        if (std::stoull(name.substr(6)) >= *first_new_step) drop.push_back(name);
      }
      for (const std::string& name : drop) m.frames.unlink(name);
    } else {
      m.file = H5::H5File(m.part, H5F_ACC_TRUNC);
      m.frames = m.file.createGroup("/frames");
    }
    setTextAttr(m.file, "scene", resolved_scene);
    setTextAttr(m.file, "status", "running");
  } catch (const H5::Exception& e) {
    throw std::runtime_error(m.part + ": cannot create HDF5 file (" + e.getDetailMsg() + ")");
  } catch (const std::exception& e) {
    throw std::runtime_error(m.part + ": cannot continue " + path + " (" + e.what() + ")");
  }
}

FieldsFile::~FieldsFile() {
  if (impl_ && impl_->file.getId() >= 0) {
    try {
      close("incomplete");
    } catch (...) {
    }
  }
}

void FieldsFile::append(const FrameSnapshot& s) {
  auto& m = *impl_;
  const hsize_t n = s.size();
  H5::Exception::dontPrint();  // per thread: appends come from the writer thread
  try {
    H5::Group g = m.frames.createGroup(frameName(s.step));
    g.createAttribute("t", H5::PredType::NATIVE_DOUBLE, H5::DataSpace())
        .write(H5::PredType::NATIVE_DOUBLE, &s.t);
    g.createAttribute("step", H5::PredType::NATIVE_UINT64, H5::DataSpace())
        .write(H5::PredType::NATIVE_UINT64, &s.step);
    // Each array compressed, with its unit.
    auto put = [&](const std::string& name, const std::vector<double>& v, int comps,
                   const std::string& unit) {
      hsize_t dims[2] = {n, hsize_t(comps)};
      H5::DSetCreatPropList plist;
      hsize_t chunk[2] = {std::max<hsize_t>(1, std::min<hsize_t>(n, 16384)), hsize_t(comps)};
      plist.setChunk(comps > 1 ? 2 : 1, chunk);
      plist.setDeflate(4);
      H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE,
                                      H5::DataSpace(comps > 1 ? 2 : 1, dims), plist);
      if (n > 0) d.write(v.data(), H5::PredType::NATIVE_DOUBLE);
      setTextAttr(d, "unit", unit);
    };
    std::vector<double> pos;
    pos.reserve(2 * n);
    for (const Vec2& x : s.x) pos.insert(pos.end(), {x.x(), x.y()});
    put("position", pos, 2, "m");
    put("kind", fieldValues(s, "kind"), 1, "-");
    put("cell", fieldValues(s, "cell"), 1, "-");
    for (const std::string& f : m.fields) {
      if (f == "kind" || f == "cell") continue;
      const FieldInfo& info = *findParticleField(f);
      put(f, fieldValues(s, f), info.components, std::string(info.unit));
    }
    m.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    m.failed = true;
    throw std::runtime_error(m.part + ": cannot write frame at step " + std::to_string(s.step) +
                             " (" + e.getDetailMsg() + ")");
  }
}

void FieldsFile::close(const std::string& status) {
  auto& m = *impl_;
  if (m.file.getId() < 0) return;
  closeOrKeepPart(m.file, m.frames, m.failed, m.part, m.path, status);
}

}  // namespace rbcflow

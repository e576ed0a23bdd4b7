// What the HDF5 writers (diagnostics, fields, checkpoints) share: text attributes, and how a
// file written under a temporary name is closed.
#pragma once

#include <H5Cpp.h>

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

#include "solver/base/file_io.hpp"

namespace rbcflow {

// Set (or replace) the scalar string attribute `name`; an empty value is stored as one blank,
// because HDF5 has no zero-length fixed strings.
inline void setTextAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(value.size(), 1));
  obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value.empty() ? " " : value);
}

// The scalar string attribute `name` of `obj`, or nullopt when it has none.
inline std::optional<std::string> textAttr(H5::H5Object& obj, const std::string& name) {
  if (!obj.attrExists(name)) return std::nullopt;
  H5::Attribute a = obj.openAttribute(name);
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}

// The root attribute `name` of the HDF5 file `path` (a run's diagnostics, its journal or .part,
// a checkpoint), nullopt when it has none; throws H5::Exception when the file does not open.
inline std::optional<std::string> fileTextAttr(const std::string& path, const std::string& name) {
  H5::Exception::dontPrint();
  H5::H5File f(path, H5F_ACC_RDONLY);
  return textAttr(f, name);
}

// Close `file`, written as `part`, and give it its final name `path` with the root attribute
// "status" set; `group` is its open group. After a failed write (`failed`) the file may be
// damaged: it is closed but keeps its temporary name, and this throws saying so.
inline void closeOrKeepPart(H5::H5File& file, H5::Group& group, bool failed, const std::string& part,
                            const std::string& path, const std::string& status) {
  H5::Exception::dontPrint();
  if (failed) {
    try {
      group.close();
      file.close();
    } catch (const H5::Exception&) {
    }
    throw std::runtime_error(part + ": left under its temporary name after a write error");
  }
  try {
    setTextAttr(file, "status", status);
    group.close();
    file.close();
  } catch (const H5::Exception& e) {
    throw std::runtime_error(part + ": cannot close (" + e.getDetailMsg() + ")");
  }
  renameIntoPlace(part, path);
}

}  // namespace rbcflow

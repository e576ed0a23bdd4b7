// A text attribute on an HDF5 object, shared by the HDF5 writers (diagnostics, fields,
// checkpoints).
#pragma once

#include <H5Cpp.h>

#include <algorithm>
#include <string>

namespace rbcflow {

// Set (or replace) the scalar string attribute `name`; an empty value is stored as one blank,
// because HDF5 has no zero-length fixed strings.
inline void setTextAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(value.size(), 1));
  obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value.empty() ? " " : value);
}

}  // namespace rbcflow

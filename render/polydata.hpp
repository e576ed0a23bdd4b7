// FrameSnapshot -> vtkPolyData, and back for the parts a renderer needs.
//
// One polydata per frame holds everything, so ParaView opens one series:
//   points [0, n)            the particles (fluid and wall), one vertex cell each, with point
//                            arrays "kind", "cell" and the chosen fields (particleFields());
//   points after them        each membrane ring's nodes (unwrapped, so a ring is contiguous even
//                            across the periodic seam), one closed polyline cell per membrane,
//                            then each wall surface as one polyline cell.
// Point arrays are defined on every point: ring nodes carry their cell's values (kind 2,
// velocity from the node) and wall-line points kind 3; fields a ring or wall point lacks are 0.
// The cell array "part" tells the cells apart: 0 particle, 1 membrane, 2 wall; "cell" on
// membrane polylines is the cell index, -1 elsewhere.
// Field data: "TimeValue" (s), "step", "domain" (length, height, dx in m), "scene_name",
// "scene_fingerprint" (as a string: VTK has no 64-bit unsigned array in every reader).
#pragma once

#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "solver/io/snapshot.hpp"

class vtkPolyData;

namespace rbcflow::render {

// Convert `s` to polydata with the point arrays "kind", "cell" and every name in `fields`
// (names from particleFields(); unknown names throw std::invalid_argument).
vtkSmartPointer<vtkPolyData> toPolyData(const FrameSnapshot& s,
                                        const std::vector<std::string>& fields);

// What a renderer needs from a frame's polydata, whether it came from toPolyData() or a .vtp file.
struct FrameView {
  double t = 0;
  std::uint64_t step = 0;
  double length = 0, height = 0, dx = 0;
  std::string scene_name;
  std::string scene_fingerprint;
};
// Read the field data written by toPolyData(); false (and `error` set) if it is missing.
bool readFrameView(vtkPolyData* pd, FrameView& view, std::string& error);

}  // namespace rbcflow::render

// One frame (a vtkPolyData in the layout of polydata.hpp) to a picture, with one fixed look.
//
// The look: white background; plasma and cytoplasm particles as small discs (pale blue-grey,
// pale rose) or coloured by a particle field (viridis, 1st-99th percentile range in round steps,
// with a colour bar titled "name (unit)"); each membrane a thick line in its cell's colour from a
// fixed palette (kCellPalette, by cell index; rings crossing the periodic seam are drawn on both
// sides); walls as thick grey lines; wall particles and membrane-node vertices hidden. Below the
// channel a strip holds the time label, the scene name and step, and a scale bar in µm. Output is
// deterministic: the same frame and style give the same PNG bytes on the same machine.
#pragma once

#include <vtkSmartPointer.h>

#include <array>
#include <filesystem>
#include <string>

#include "render/offscreen.hpp"

class vtkImageData;
class vtkPolyData;
class vtkRenderer;

namespace rbcflow::render {

// Membrane colours by cell index (wrapping around): cell 0 red, cell 1 blue, then green, ...
// In the two-cell scenes cell 0 is the trailing cell and cell 1 the leading one (paper Fig. 11).
constexpr std::array<std::array<double, 3>, 6> kCellPalette = {{
    {0.80, 0.12, 0.15},  // red
    {0.10, 0.32, 0.72},  // blue
    {0.12, 0.55, 0.20},  // green
    {0.85, 0.45, 0.05},  // orange
    {0.50, 0.22, 0.62},  // purple
    {0.45, 0.30, 0.18},  // brown
}};

struct FrameStyle {
  int width = 1280;      // [px]
  int height = 0;        // [px]; 0: the framed region's aspect plus the label strip, even
  std::string color_by;  // "": phase colours; else a field of particleFields() (vector: norm)
  double x_min = 0, x_max = 0;  // framed x-range [m]; x_min >= x_max: the whole domain
};

// "" if `name` can colour a frame (a field of particleFields() other than kind and cell), else
// the reason, listing the names that can.
std::string checkColorBy(const std::string& name);

class FrameRenderer {
 public:
  // Renders through `context`'s window; use it on the thread that owns the context.
  explicit FrameRenderer(OffscreenContext& context);
  ~FrameRenderer();

  // The frame as an RGB image. Throws std::invalid_argument when `frame` is not an rbcflow frame,
  // the style is bad (size, color_by) or the frame lacks the point array `color_by`.
  vtkSmartPointer<vtkImageData> render(vtkPolyData* frame, const FrameStyle& style);

  // render() written as a PNG under a temporary name, then renamed to `png`. Throws
  // std::runtime_error naming the file when it cannot be written.
  void writePng(vtkPolyData* frame, const FrameStyle& style, const std::filesystem::path& png);

 private:
  OffscreenContext& context_;
  vtkSmartPointer<vtkRenderer> scene_, strip_;
};

// Write an RGB image as a PNG via `png`.part and a rename; throws std::runtime_error naming it.
void writePngAtomically(vtkImageData* image, const std::filesystem::path& png);

}  // namespace rbcflow::render

// The fixed look of a frame (see frame_renderer.hpp).
#include "render/frame_renderer.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "render/polydata.hpp"
#include "solver/base/file_io.hpp"
#include "solver/io/snapshot.hpp"

namespace rbcflow::render {

namespace fs = std::filesystem;

namespace {

// Colours of the look (RGB in [0, 1]).
constexpr double kBackground[3] = {1.0, 1.0, 1.0};
constexpr double kPlasma[3] = {0.70, 0.77, 0.86};     // pale blue-grey
constexpr double kCytoplasm[3] = {0.95, 0.71, 0.74};  // pale rose
constexpr double kWall[3] = {0.45, 0.45, 0.45};
constexpr double kText[3] = {0.10, 0.10, 0.10};
constexpr double kTextMuted[3] = {0.45, 0.45, 0.45};

// Matplotlib's viridis at 0, 0.1, ..., 1 (perceptually uniform, legible in grey).
constexpr double kViridis[11][3] = {
    {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
    {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
    {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};

// Layout in pixels at the reference width of 1280 px; everything scales with the width.
constexpr double kRefWidth = 1280;
constexpr double kPad = 12;              // around the framed region
constexpr double kStrip = 40;            // label strip below the channel, phase colours
constexpr double kStripBar = 64;         // label strip with a colour bar
constexpr double kFont = 17;             // label font size
constexpr double kLineWidth = 3.5;       // membranes and walls
constexpr double kPointFraction = 0.85;  // particle disc diameter / particle spacing

unsigned char byte(double c) {
  return static_cast<unsigned char>(std::lround(255 * c));
}

vtkSmartPointer<vtkUnsignedCharArray> rgbArray() {
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetNumberOfComponents(3);
  a->SetName("rgb");
  return a;
}

void insertColor(vtkUnsignedCharArray* a, const double* c) {
  a->InsertNextTypedTuple(std::array<unsigned char, 3>{byte(c[0]), byte(c[1]), byte(c[2])}.data());
}

// An unlit actor for `pd`: coloured by its scalars, or in `color` when one is given.
vtkSmartPointer<vtkActor> flatActor(vtkPolyData* pd, const double* color) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(pd);
  mapper->SetScalarVisibility(color == nullptr);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();
  if (color) actor->GetProperty()->SetColor(color[0], color[1], color[2]);
  return actor;
}

// A disc of radius `r` in the xy-plane: the glyph of one particle. Real geometry, so a particle
// is round and its size exact at any resolution, unlike point sprites. Two sides per pixel of
// diameter (8 to 32) look round and keep the triangle count, which sets llvmpipe's time, low.
vtkSmartPointer<vtkPolyData> disc(double r, double m_per_px) {
  const int sides = std::clamp(int(std::lround(4 * r / m_per_px)), 8, 32);
  auto pts = vtkSmartPointer<vtkPoints>::New();
  std::vector<vtkIdType> ids;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    ids.push_back(pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), 0));
  }
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->InsertNextCell(sides, ids.data());
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  return pd;
}

// A text label at display position (x, y) of its renderer.
vtkSmartPointer<vtkTextActor> label(const std::string& text, double x, double y, double size,
                                    const double* color) {
  auto t = vtkSmartPointer<vtkTextActor>::New();
  t->SetInput(text.c_str());
  t->SetDisplayPosition(int(std::lround(x)), int(std::lround(y)));
  vtkTextProperty* p = t->GetTextProperty();
  p->SetFontFamilyToArial();
  p->SetFontSize(int(std::lround(size)));
  p->SetColor(color[0], color[1], color[2]);
  p->SetVerticalJustificationToCentered();
  return t;
}

// The longest of 1, 2, 5, 10, 20, 50 µm that is at most `max_um`.
double scaleBarMicrons(double max_um) {
  double best = 1;
  for (double v : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0})
    if (v <= max_um) best = v;
  return best;
}

// Values of point array `a` on the points `ids` (vectors as their norm).
std::vector<double> pointValues(vtkDataArray* a, const std::vector<vtkIdType>& ids) {
  std::vector<double> v;
  v.reserve(ids.size());
  for (vtkIdType id : ids) {
    double norm2 = 0;
    for (int c = 0; c < a->GetNumberOfComponents(); ++c) {
      const double x = a->GetComponent(id, c);
      norm2 += x * x;
    }
    v.push_back(a->GetNumberOfComponents() == 1 ? a->GetComponent(id, 0) : std::sqrt(norm2));
  }
  return v;
}

// The colour range: the 1st to 99th percentile of the values, so that a few extreme particles do
// not wash out the map, widened to whole steps of 1, 2, 2.5 or 5 times a power of ten (at most
// kMaxBarIntervals of them), so the colour bar's labels read -50, 0, 50, ... not 0.684, 198, ...
constexpr int kMaxBarIntervals = 6;
struct ColourRange {
  double lo, hi;
  int labels;  // lo, hi and the steps between
};
ColourRange robustRange(std::vector<double> v) {
  if (v.empty()) return {0, 1, 2};
  std::sort(v.begin(), v.end());
  const double lo = v[std::size_t(0.01 * double(v.size() - 1))];
  double hi = v[std::size_t(0.99 * double(v.size() - 1))];
  if (!(hi > lo)) hi = lo + std::max(std::abs(lo), 1e-30) * 1e-3;  // a constant field
  const double unit = std::pow(10.0, std::floor(std::log10((hi - lo) / kMaxBarIntervals)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0, 20.0, 25.0, 50.0}) {
    const double step = m * unit, a = std::floor(lo / step), b = std::ceil(hi / step);
    if (b - a <= kMaxBarIntervals) return {a * step, b * step, int(b - a) + 1};
  }
  return {lo, hi, 2};
}

// Viridis over [lo, hi]: 256 entries interpolated linearly between the samples of kViridis.
vtkSmartPointer<vtkLookupTable> viridis(double lo, double hi) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetRange(lo, hi);
  for (int i = 0; i < 256; ++i) {
    const double s = 10.0 * i / 255.0;
    const int k = std::min(int(s), 9);
    const double f = s - k;
    lut->SetTableValue(i, kViridis[k][0] + f * (kViridis[k + 1][0] - kViridis[k][0]),
                       kViridis[k][1] + f * (kViridis[k + 1][1] - kViridis[k][1]),
                       kViridis[k][2] + f * (kViridis[k + 1][2] - kViridis[k][2]), 1.0);
  }
  return lut;
}

// "t = 0.120 ms": milliseconds to the µs.
std::string timeLabel(double t) {
  char s[64];
  std::snprintf(s, sizeof s, "t = %.3f ms", t * 1e3);
  return s;
}

// The frame's cells sorted into what is drawn: fluid particles (point ids), membrane rings (cell
// index, point ids) and wall polylines (point ids). Wall particles and membrane-node vertices are
// left out.
struct Layers {
  std::vector<vtkIdType> fluid;
  std::vector<std::pair<int, std::vector<vtkIdType>>> rings;
  std::vector<std::vector<vtkIdType>> walls;
};
Layers sortLayers(vtkPolyData* frame, vtkDataArray* kind, vtkDataArray* part,
                  vtkDataArray* ring_cell) {
  Layers l;
  vtkIdType cell_id = 0;
  for (vtkCellArray* cells : {frame->GetVerts(), frame->GetLines()}) {
    vtkIdType npts;
    const vtkIdType* pts;
    for (cells->InitTraversal(); cells->GetNextCell(npts, pts); ++cell_id) {
      const int p = int(part->GetComponent(cell_id, 0));
      if (p == 0 && npts == 1) {
        const int kd = int(kind->GetComponent(pts[0], 0));
        if (kd == int(Kind::Plasma) || kd == int(Kind::Cytoplasm)) l.fluid.push_back(pts[0]);
      } else if (p == 1) {
        l.rings.push_back({int(ring_cell->GetComponent(cell_id, 0)), {pts, pts + npts}});
      } else if (p == 2) {
        l.walls.push_back({pts, pts + npts});
      }
    }
  }
  return l;
}

// The fluid particles `ids` of `frame` as copies of `glyph`: phase colours, or with `lut` the
// field `values` (one per particle) through it.
vtkSmartPointer<vtkActor> fluidActor(vtkPolyData* frame, const std::vector<vtkIdType>& ids,
                                     vtkDataArray* kind, const std::vector<double>& values,
                                     vtkLookupTable* lut, vtkSmartPointer<vtkPolyData> glyph) {
  auto fluid = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  for (vtkIdType id : ids) {
    double x[3];
    frame->GetPoint(id, x);
    pts->InsertNextPoint(x[0], x[1], 0.0);
  }
  fluid->SetPoints(pts);
  auto mapper = vtkSmartPointer<vtkGlyph3DMapper>::New();
  mapper->SetInputData(fluid);
  mapper->SetSourceData(glyph);
  mapper->ScalingOff();
  mapper->OrientOff();
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUsePointData();
  if (lut) {
    auto scalars = vtkSmartPointer<vtkDoubleArray>::New();
    for (double v : values) scalars->InsertNextValue(v);
    fluid->GetPointData()->SetScalars(scalars);
    mapper->SetLookupTable(lut);
    mapper->UseLookupTableScalarRangeOn();
    mapper->SetColorModeToMapScalars();
  } else {
    auto rgb = rgbArray();
    for (vtkIdType id : ids)
      insertColor(rgb,
                  int(kind->GetComponent(id, 0)) == int(Kind::Cytoplasm) ? kCytoplasm : kPlasma);
    fluid->GetPointData()->SetScalars(rgb);
    mapper->SetColorModeToDirectScalars();
  }
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();
  return actor;
}

// Append the points `ids` of `frame`, shifted by `shift` in x and placed at depth `z`, as one
// polyline of `pts` and `lines`.
void appendPolyline(vtkPolyData* frame, const std::vector<vtkIdType>& ids, double shift, double z,
                    vtkPoints* pts, vtkCellArray* lines) {
  std::vector<vtkIdType> line;
  for (vtkIdType id : ids) {
    const double* x = frame->GetPoint(id);
    line.push_back(pts->InsertNextPoint(x[0] + shift, x[1], z));
  }
  lines->InsertNextCell(vtkIdType(line.size()), line.data());
}

// Membranes: closed rings in their cell's colour at depth `z`; a ring across the periodic seam
// (x outside [0, length]) is drawn again one period over, so both halves show.
vtkSmartPointer<vtkActor> membraneActor(
    vtkPolyData* frame, const std::vector<std::pair<int, std::vector<vtkIdType>>>& rings,
    double length, double z) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto rgb = rgbArray();
  for (const auto& [c, ids] : rings) {
    double lo = 1e300, hi = -1e300;
    for (vtkIdType id : ids) {
      lo = std::min(lo, frame->GetPoint(id)[0]);
      hi = std::max(hi, frame->GetPoint(id)[0]);
    }
    std::vector<double> shifts = {0.0};
    if (lo < 0) shifts.push_back(length);
    if (hi > length) shifts.push_back(-length);
    for (double shift : shifts) {
      appendPolyline(frame, ids, shift, z, pts, lines);
      insertColor(rgb, kCellPalette[std::size_t(std::max(c, 0)) % kCellPalette.size()].data());
    }
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetLines(lines);
  pd->GetCellData()->SetScalars(rgb);
  auto actor = flatActor(pd, nullptr);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  return actor;
}

// Walls: grey polylines at depth `z`.
vtkSmartPointer<vtkActor> wallActor(vtkPolyData* frame,
                                    const std::vector<std::vector<vtkIdType>>& walls, double z) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& ids : walls) appendPolyline(frame, ids, 0, z, pts, lines);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetLines(lines);
  return flatActor(pd, kWall);
}

// A scale bar of `um` µm (`px` pixels) ending at x = `right`, y = `y` of `strip`, with end ticks
// and its label centred above.
void addScaleBar(vtkRenderer* strip, double um, double px, double right, double y, double font,
                 double k) {
  const double left = right - px, tick = 0.3 * font;
  auto pts = vtkSmartPointer<vtkPoints>::New();
  for (const auto& [px_x, px_y] : std::initializer_list<std::pair<double, double>>{
           {left, y + tick}, {left, y}, {right, y}, {right, y + tick}})
    pts->InsertNextPoint(px_x, px_y, 0);
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType ids[4] = {0, 1, 2, 3};
  lines->InsertNextCell(4, ids);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetLines(lines);
  auto mapper = vtkSmartPointer<vtkPolyDataMapper2D>::New();
  mapper->SetInputData(pd);
  auto bar = vtkSmartPointer<vtkActor2D>::New();
  bar->SetMapper(mapper);
  bar->GetProperty()->SetColor(kText[0], kText[1], kText[2]);
  bar->GetProperty()->SetLineWidth(float(2 * k));
  strip->AddActor2D(bar);
  char text[32];
  std::snprintf(text, sizeof text, "%g \xC2\xB5m", um);
  auto t = label(text, 0.5 * (left + right), y + 0.85 * font, 0.9 * font, kText);
  t->GetTextProperty()->SetJustificationToCentered();
  strip->AddActor2D(t);
}

// A horizontal colour bar for `lut` titled `title`, in the middle of the strip.
vtkSmartPointer<vtkScalarBarActor> colourBar(vtkLookupTable* lut, int labels,
                                             const std::string& title, double font) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetOrientationToHorizontal();
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(labels);
  bar->SetLabelFormat("%.4g");
  bar->UnconstrainedFontSizeOn();
  bar->SetTextPositionToPrecedeScalarBar();
  for (vtkTextProperty* p : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    p->SetFontFamilyToArial();
    p->SetColor(kText[0], kText[1], kText[2]);
    p->BoldOff();
    p->ItalicOff();
    p->ShadowOff();
    p->SetFontSize(int(std::lround(font)));
  }
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.42, 0.02);
  bar->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPosition2Coordinate()->SetValue(0.3, 0.96);
  return bar;
}

}  // namespace

std::string checkColorBy(const std::string& name) {
  const FieldInfo* f = findParticleField(name);
  if (f && name != "kind" && name != "cell") return "";
  std::string names;
  for (const FieldInfo& g : particleFields())
    if (g.name != "kind" && g.name != "cell")
      names += (names.empty() ? "" : ", ") + std::string(g.name);
  return "'" + name + "' is not a field to colour by (one of: " + names + ")";
}

FrameRenderer::FrameRenderer(OffscreenContext& context)
    : context_(context),
      scene_(vtkSmartPointer<vtkRenderer>::New()),
      strip_(vtkSmartPointer<vtkRenderer>::New()) {
  // Two renderers: the channel above, the label strip below; both on the same background.
  for (vtkRenderer* r : {scene_.Get(), strip_.Get()}) {
    r->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
    context_.window()->AddRenderer(r);
  }
  scene_->GetActiveCamera()->ParallelProjectionOn();
}

FrameRenderer::~FrameRenderer() {
  context_.window()->RemoveRenderer(scene_);
  context_.window()->RemoveRenderer(strip_);
}

vtkSmartPointer<vtkImageData> FrameRenderer::render(vtkPolyData* frame, const FrameStyle& style) {
  // The frame's field data and arrays; the style against them.
  FrameView view;
  std::string error;
  if (!readFrameView(frame, view, error)) throw std::invalid_argument(error);
  vtkDataArray* kind = frame->GetPointData()->GetArray("kind");
  vtkDataArray* part = frame->GetCellData()->GetArray("part");
  vtkDataArray* ring_cell = frame->GetCellData()->GetArray("cell");
  if (!kind || !part || !ring_cell)
    throw std::invalid_argument(
        "frame lacks the arrays 'kind', 'part' or 'cell' (not an rbcflow frame)");
  if (style.width < 64 || style.width > 8192 ||
      (style.height != 0 && (style.height < 32 || style.height > 8192)))
    throw std::invalid_argument("image size " + std::to_string(style.width) + " x " +
                                std::to_string(style.height) + " px out of range (64..8192)");
  vtkDataArray* field = nullptr;
  if (!style.color_by.empty()) {
    if (const std::string e = checkColorBy(style.color_by); !e.empty())
      throw std::invalid_argument(e);
    field = frame->GetPointData()->GetArray(style.color_by.c_str());
    if (!field)
      throw std::invalid_argument("frame has no point array '" + style.color_by +
                                  "' (the run did not write that field)");
  }

  // Layout: the framed region fits the channel renderer with a pad; the strip sits below it.
  const double k = style.width / kRefWidth;
  const double pad = kPad * k, strip = std::round((field ? kStripBar : kStrip) * k);
  const bool window_x = style.x_min < style.x_max;
  const double x0 = window_x ? style.x_min : 0, x1 = window_x ? style.x_max : view.length;
  const double y0 = 0, y1 = view.height;
  const int width = style.width;
  const int height = style.height != 0
                         ? style.height
                         : 2 * int(std::lround(0.5 * ((width - 2 * pad) * (y1 - y0) / (x1 - x0) +
                                                      2 * pad + strip)));
  const double scene_h = height - strip;
  if (scene_h < 16 || height > 8192 || !(view.length > 0 && view.height > 0))
    throw std::invalid_argument("image height " + std::to_string(height) + " px for a " +
                                std::to_string(x1 - x0) + " x " + std::to_string(y1 - y0) +
                                " m region: no room for the channel or too tall (max 8192)");
  const double m_per_px = std::max((x1 - x0) / (width - 2 * pad), (y1 - y0) / (scene_h - 2 * pad));

  // The layers, drawn at depths that keep them in order under the parallel camera: fluid,
  // walls, membranes on top.
  const Layers layers = sortLayers(frame, kind, part, ring_cell);
  const double dz = 0.01 * (y1 - y0);
  std::vector<double> values;
  vtkSmartPointer<vtkLookupTable> lut;
  ColourRange range{};
  if (field) {
    values = pointValues(field, layers.fluid);
    range = robustRange(values);
    lut = viridis(range.lo, range.hi);
  }
  const double radius = std::max(0.5 * kPointFraction * view.dx, 0.75 * m_per_px);
  auto fluid = fluidActor(frame, layers.fluid, kind, values, lut, disc(radius, m_per_px));
  auto membranes = membraneActor(frame, layers.rings, view.length, 2 * dz);
  auto walls = wallActor(frame, layers.walls, dz);
  membranes->GetProperty()->SetLineWidth(float(kLineWidth * k));
  walls->GetProperty()->SetLineWidth(float(kLineWidth * k));

  // The channel renderer: the framed region centred, a parallel camera looking down -z.
  vtkRenderWindow* window = context_.window();
  window->SetSize(width, height);
  scene_->SetViewport(0, strip / height, 1, 1);
  strip_->SetViewport(0, 0, 1, strip / height);
  scene_->RemoveAllViewProps();
  strip_->RemoveAllViewProps();
  scene_->AddActor(fluid);
  scene_->AddActor(walls);
  scene_->AddActor(membranes);
  vtkCamera* camera = scene_->GetActiveCamera();
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  camera->SetFocalPoint(cx, cy, 0);
  camera->SetPosition(cx, cy, 10 * (y1 - y0));
  camera->SetViewUp(0, 1, 0);
  camera->SetParallelScale(0.5 * scene_h * m_per_px);
  camera->SetClippingRange(5 * (y1 - y0), 15 * (y1 - y0));

  // The strip: time and scene on the left, the scale bar on the right, the colour bar between.
  const double font = std::max(10.0, kFont * k), mid = 0.5 * strip;
  strip_->AddActor2D(label(timeLabel(view.t), pad, mid, font, kText));
  strip_->AddActor2D(label(view.scene_name + "   step " + std::to_string(view.step),
                           pad + 8.5 * font, mid, 0.8 * font, kTextMuted));
  const double bar_um = scaleBarMicrons(0.15 * (x1 - x0) * 1e6);
  addScaleBar(strip_, bar_um, bar_um * 1e-6 / m_per_px, width - pad, mid - 0.35 * font, font, k);
  if (field) {
    const FieldInfo& info = *findParticleField(style.color_by);
    strip_->AddActor2D(colourBar(lut, range.labels,
                                 style.color_by + " (" + std::string(info.unit) + ")", 0.8 * font));
  }

  return context_.renderImage();
}

void FrameRenderer::writePng(vtkPolyData* frame, const FrameStyle& style, const fs::path& png) {
  writePngAtomically(render(frame, style), png);
}

void writePngAtomically(vtkImageData* image, const fs::path& png) {
  // A missing folder is reported here, before VTK's writer would print its own error.
  const std::string part = png.string() + ".part";
  std::error_code ec;
  const fs::path folder = png.parent_path().empty() ? fs::path(".") : png.parent_path();
  if (!fs::is_directory(folder, ec))
    throw std::runtime_error(png.string() + ": cannot write PNG (no folder " + folder.string() +
                             ")");
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetInputData(image);
  writer->SetFileName(part.c_str());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !fs::exists(part, ec) || fs::file_size(part, ec) == 0) {
    fs::remove(part, ec);
    throw std::runtime_error(png.string() + ": cannot write PNG (folder missing or not writable?)");
  }
  renameIntoPlace(part, png);
}

}  // namespace rbcflow::render

// Diagnostics plots with VTK charts (see plots.hpp).
#include "render/plots.hpp"

#include <cmath>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotArea.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <map>
#include <stdexcept>

#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "solver/io/diagnostics.hpp"

namespace rbcflow::render {

namespace fs = std::filesystem;

namespace {

// Tick labels keep VTK's default size: a larger one (by font size or window DPI) clips their first
// glyph in VTK 9.1's context device, so the picture is sized for 12 pt labels.
constexpr int kPlotWidth = 960, kPlotHeight = 500;  // [px], the legend takes ~140 px on the right

// A series in SI units times `scale`: the plotting unit.
std::vector<double> scaled(std::vector<double> v, double scale) {
  for (double& x : v) x *= scale;
  return v;
}

// One quantity plotted against time: its file, labels and the member of RunDiagnostics::Cell.
struct Quantity {
  const char* file;
  const char* title;
  const char* axis;
  std::vector<double> RunDiagnostics::Cell::*values;
  bool zero_is_none;  // 0 means "no value" (next_distance of the last cell)
};
const Quantity kQuantities[] = {
    {"di.png", "Deformation index", "DI = x-extent / y-extent (-)", &RunDiagnostics::Cell::di,
     false},
    {"velocity.png", "Mean x-velocity of each cell", "velocity (mm/s)",
     &RunDiagnostics::Cell::velocity_x, false},
    {"distance.png", "Centre distance to the next cell downstream", "distance (\xC2\xB5m)",
     &RunDiagnostics::Cell::next_distance, true},
    {"dp.png", "Pressure difference across each cell", "\xCE\x94P upstream - downstream (Pa)",
     &RunDiagnostics::Cell::dp, false},
    {"inclination.png", "Inclination of each cell's long axis (shear flow)", "angle to +x (deg)",
     &RunDiagnostics::Cell::inclination, false},
};

// Line styles by run, so that overlaid runs stay apart where their cells share a colour.
constexpr int kRunStyles[] = {vtkPen::SOLID_LINE, vtkPen::DASH_LINE, vtkPen::DOT_LINE,
                              vtkPen::DASH_DOT_LINE, vtkPen::DASH_DOT_DOT_LINE};

void styleText(vtkTextProperty* p, int size) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0.1, 0.1, 0.1);
  p->BoldOff();
}

// The chart of quantity `q` for every run and cell; false if no series has a value.
bool buildChart(vtkChartXY* chart, const Quantity& q, const std::vector<RunDiagnostics>& runs) {
  chart->SetTitle(q.title);
  styleText(chart->GetTitleProperties(), 16);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("time (ms)");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(q.axis);
  for (int a : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    styleText(chart->GetAxis(a)->GetTitleProperties(), 14);
  }
  // A margin around the chart, so that tick labels and titles never touch the picture's edge.
  chart->SetAutoSize(false);
  chart->SetSize(vtkRectf(24, 8, kPlotWidth - 40, kPlotHeight - 18));
  bool any = false;
  for (std::size_t r = 0; r < runs.size(); ++r)
    for (std::size_t c = 0; c < runs[r].cells.size(); ++c) {
      // The series as a two-column table, without the rows that hold no value.
      const std::vector<double>& v = runs[r].cells[c].*q.values;
      auto t = vtkSmartPointer<vtkDoubleArray>::New();
      t->SetName("t");
      auto y = vtkSmartPointer<vtkDoubleArray>::New();
      const std::string label = runs[r].name + " " + runs[r].cells[c].role;
      y->SetName(label.c_str());
      for (std::size_t i = 0; i < v.size() && i < runs[r].t.size(); ++i)
        if (!(q.zero_is_none && v[i] == 0)) {
          t->InsertNextValue(runs[r].t[i]);
          y->InsertNextValue(v[i]);
        }
      if (y->GetNumberOfTuples() == 0) continue;
      const auto& rgb = kCellPalette[c % kCellPalette.size()];
      // The replicas' range, under the curve, in the cell's colour.
      if (c < runs[r].lower.size() && c < runs[r].upper.size()) {
        const std::vector<double>&lo = runs[r].lower[c].*q.values, &hi = runs[r].upper[c].*q.values;
        auto bt = vtkSmartPointer<vtkDoubleArray>::New(), bl = vtkSmartPointer<vtkDoubleArray>::New(),
             bh = vtkSmartPointer<vtkDoubleArray>::New();
        bt->SetName("t");
        bl->SetName("lower");
        bh->SetName("upper");
        for (std::size_t i = 0; i < lo.size() && i < hi.size() && i < v.size() && i < runs[r].t.size(); ++i)
          if (!(q.zero_is_none && v[i] == 0)) {
            bt->InsertNextValue(runs[r].t[i]);
            bl->InsertNextValue(lo[i]);
            bh->InsertNextValue(hi[i]);
          }
        auto band = vtkSmartPointer<vtkTable>::New();
        band->AddColumn(bt);
        band->AddColumn(bl);
        band->AddColumn(bh);
        auto* area = vtkPlotArea::SafeDownCast(chart->AddPlot(vtkChart::AREA));
        area->SetInputData(band);
        area->SetInputArray(0, "t");
        area->SetInputArray(1, "lower");
        area->SetInputArray(2, "upper");
        auto byte = [](double x) { return static_cast<unsigned char>(std::lround(255 * x)); };
        area->SetColor(byte(rgb[0]), byte(rgb[1]), byte(rgb[2]), 64);  // a quarter opaque
        area->SetLegendVisibility(false);
      }
      auto table = vtkSmartPointer<vtkTable>::New();
      table->AddColumn(t);
      table->AddColumn(y);
      vtkPlot* plot = chart->AddPlot(vtkChart::LINE);
      plot->SetInputData(table, 0, 1);
      plot->SetColor(rgb[0], rgb[1], rgb[2]);
      plot->SetWidth(2.5);
      plot->GetPen()->SetLineType(kRunStyles[r % std::size(kRunStyles)]);
      plot->SetLabel(label);
      any = true;
    }
  chart->SetShowLegend(true);
  // The legend beside the plot area, where it can hide no curve.
  chart->GetLegend()->SetInline(false);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  styleText(chart->GetLegend()->GetLabelProperties(), 12);
  return any;
}

}  // namespace

RunDiagnostics readRunDiagnostics(const fs::path& run) {
  const RunSeries series = readRunSeries(run / "diagnostics.h5");
  RunDiagnostics d;
  d.name = fs::absolute(run).lexically_normal().filename().string();
  if (d.name.empty())
    d.name = fs::absolute(run).lexically_normal().parent_path().filename().string();
  d.t = scaled(series.t, 1e3);
  for (const RunSeries::Cell& s : series.cells) {
    RunDiagnostics::Cell c;
    c.di = s["di"];
    c.velocity_x = scaled(s["velocity_x"], 1e3);
    c.next_distance = scaled(s["next_distance"], 1e6);
    c.dp = s["dp"];
    c.centroid_x = scaled(s["centroid_x"], 1e6);
    c.inclination = s["inclination"];
    c.role = s.role;
    d.cells.push_back(std::move(c));
  }
  return d;
}

const std::vector<std::string>& plotFileNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Quantity& q : kQuantities) n.push_back(q.file);
    return n;
  }();
  return names;
}

std::vector<std::string> writeRunPlots(const std::vector<fs::path>& runs, const fs::path& out_dir,
                                       const std::vector<std::string>& names) {
  // Every run is read before anything is drawn; runs without cells are noted and left out.
  std::vector<RunDiagnostics> data;
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const fs::path& run = runs[i];
    RunDiagnostics d = readRunDiagnostics(run);
    if (i < names.size()) d.name = names[i];
    if (d.cells.empty())
      notes.push_back((run / "diagnostics.h5").string() + ": no cells; left out of the plots");
    else
      data.push_back(std::move(d));
  }
  if (data.empty()) {
    std::string files;
    for (const fs::path& run : runs) files += " " + (run / "diagnostics.h5").string();
    throw std::runtime_error("nothing to plot: no run has cells (no /cells in" + files + ")");
  }
  for (std::string& note : writeDiagnosticsPlots(std::move(data), out_dir)) notes.push_back(note);
  return notes;
}

std::vector<std::string> writeDiagnosticsPlots(std::vector<RunDiagnostics> data,
                                               const fs::path& out_dir) {
  std::vector<std::string> notes;
  if (data.empty()) throw std::runtime_error("nothing to plot: no run");
  const fs::path dir = out_dir / "plots";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create folder (" + ec.message() + ")");

  // One chart at a time in a context of our own, on a white renderer.
  OffscreenContext context;
  vtkRenderWindow* window = context.window();
  window->SetSize(kPlotWidth, kPlotHeight);
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(1, 1, 1);
  window->AddRenderer(renderer);
  int written = 0;
  for (const Quantity& q : kQuantities) {
    auto chart = vtkSmartPointer<vtkChartXY>::New();
    if (!buildChart(chart, q, data)) {
      notes.push_back((dir / q.file).string() + " not written: no cell has a value (" + q.title +
                      ")");
      continue;
    }
    auto actor = vtkSmartPointer<vtkContextActor>::New();
    actor->GetScene()->AddItem(chart);
    renderer->RemoveAllViewProps();
    renderer->AddActor(actor);
    writePngAtomically(context.renderImage(), dir / q.file);
    ++written;
  }
  renderer->RemoveAllViewProps();
  window->RemoveRenderer(renderer);
  if (written == 0)
    throw std::runtime_error("nothing to plot: the cell series of every run are empty (no rows)");
  return notes;
}

}  // namespace rbcflow::render

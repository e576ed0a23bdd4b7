// FrameSnapshot -> vtkPolyData (layout in polydata.hpp).
#include "render/polydata.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>

#include <stdexcept>

namespace rbcflow::render {

namespace {

vtkSmartPointer<vtkDoubleArray> doubleArray(const char* name, int components, vtkIdType n) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(n);
  a->Fill(0.0);
  return a;
}

vtkSmartPointer<vtkIntArray> intArray(const char* name, vtkIdType n, int fill) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfTuples(n);
  a->Fill(fill);
  return a;
}

}  // namespace

vtkSmartPointer<vtkPolyData> toPolyData(const FrameSnapshot& s,
                                        const std::vector<std::string>& fields) {
  for (const std::string& f : fields)
    if (!findParticleField(f)) throw std::invalid_argument("unknown particle field '" + f + "'");

  // Points: particles, then ring nodes, then wall-line points.
  const vtkIdType np = vtkIdType(s.size());
  vtkIdType nring = 0, nwall = 0;
  for (const auto& m : s.membranes) nring += vtkIdType(m.x.size());
  for (const auto& w : s.walls) nwall += vtkIdType(w.size());
  const vtkIdType n = np + nring + nwall;
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  vtkIdType k = 0;
  for (const Vec2& x : s.x) points->SetPoint(k++, x.x(), x.y(), 0.0);
  for (const auto& m : s.membranes)
    for (const Vec2& x : m.x) points->SetPoint(k++, x.x(), x.y(), 0.0);
  for (const auto& w : s.walls)
    for (const Vec2& x : w) points->SetPoint(k++, x.x(), x.y(), 0.0);

  // Cells: a vertex per particle, a closed polyline per membrane, a polyline per wall.
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->AllocateExact(np, np);
  for (vtkIdType i = 0; i < np; ++i) verts->InsertNextCell(1, &i);
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  std::vector<vtkIdType> ids;
  vtkIdType first = np;
  for (const auto& m : s.membranes) {
    ids.clear();
    for (std::size_t j = 0; j < m.x.size(); ++j) ids.push_back(first + vtkIdType(j));
    ids.push_back(first);  // closed
    lines->InsertNextCell(vtkIdType(ids.size()), ids.data());
    first += vtkIdType(m.x.size());
  }
  for (const auto& w : s.walls) {
    ids.clear();
    for (std::size_t j = 0; j < w.size(); ++j) ids.push_back(first + vtkIdType(j));
    lines->InsertNextCell(vtkIdType(ids.size()), ids.data());
    first += vtkIdType(w.size());
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetVerts(verts);
  pd->SetLines(lines);

  // Point arrays "kind" and "cell", defined on ring nodes and wall points too.
  auto kind = intArray("kind", n, static_cast<int>(Kind::Wall));
  auto cell = intArray("cell", n, -1);
  for (vtkIdType i = 0; i < np; ++i) {
    kind->SetValue(i, static_cast<int>(s.kind[i]));
    cell->SetValue(i, s.cell[i]);
  }
  k = np;
  for (std::size_t c = 0; c < s.membranes.size(); ++c)
    for (std::size_t j = 0; j < s.membranes[c].x.size(); ++j, ++k) {
      kind->SetValue(k, static_cast<int>(Kind::Membrane));
      cell->SetValue(k, int(c));
    }
  pd->GetPointData()->AddArray(kind);
  pd->GetPointData()->AddArray(cell);

  // The chosen fields; ring nodes take the node velocity, other values stay 0 there.
  for (const std::string& name : fields) {
    if (name == "kind" || name == "cell") continue;
    const FieldInfo& info = *findParticleField(name);
    const std::vector<double> values = fieldValues(s, name);
    auto a = doubleArray(name.c_str(), info.components, n);
    for (vtkIdType i = 0; i < np; ++i)
      for (int c = 0; c < info.components; ++c)
        a->SetComponent(i, c, values[std::size_t(i) * info.components + c]);
    if (name == "velocity" || name == "speed") {
      k = np;
      for (const auto& m : s.membranes)
        for (const Vec2& v : m.v) {
          if (name == "velocity") { a->SetComponent(k, 0, v.x()); a->SetComponent(k, 1, v.y()); }
          else a->SetComponent(k, 0, v.norm());
          ++k;
        }
    }
    pd->GetPointData()->AddArray(a);
  }

  // Cell arrays: which part each cell is, and the cell index of a membrane.
  const vtkIdType ncells = np + vtkIdType(s.membranes.size() + s.walls.size());
  auto part = intArray("part", ncells, 0);
  auto cell_of = intArray("cell", ncells, -1);
  for (std::size_t c = 0; c < s.membranes.size(); ++c) {
    part->SetValue(np + vtkIdType(c), 1);
    cell_of->SetValue(np + vtkIdType(c), int(c));
  }
  for (std::size_t w = 0; w < s.walls.size(); ++w)
    part->SetValue(np + vtkIdType(s.membranes.size() + w), 2);
  pd->GetCellData()->AddArray(part);
  pd->GetCellData()->AddArray(cell_of);

  // Field data: time, step, domain and which scene this frame belongs to.
  auto fd = pd->GetFieldData();
  auto time = doubleArray("TimeValue", 1, 1);
  time->SetValue(0, s.t);
  fd->AddArray(time);
  auto step = doubleArray("step", 1, 1);
  step->SetValue(0, double(s.step));
  fd->AddArray(step);
  auto domain = doubleArray("domain", 3, 1);
  domain->SetTuple3(0, s.length, s.height, s.dx);
  fd->AddArray(domain);
  auto name = vtkSmartPointer<vtkStringArray>::New();
  name->SetName("scene_name");
  name->InsertNextValue(s.scene_name);
  fd->AddArray(name);
  auto fp = vtkSmartPointer<vtkStringArray>::New();
  fp->SetName("scene_fingerprint");
  fp->InsertNextValue(std::to_string(s.scene_fingerprint));
  fd->AddArray(fp);
  return pd;
}

bool readFrameView(vtkPolyData* pd, FrameView& view, std::string& error) {
  vtkFieldData* fd = pd ? pd->GetFieldData() : nullptr;
  auto number = [&](const char* name, int comps) -> vtkDataArray* {
    vtkDataArray* a = fd ? fd->GetArray(name) : nullptr;
    if (!a || a->GetNumberOfTuples() < 1 || a->GetNumberOfComponents() != comps) {
      error = std::string("field data '") + name + "' missing (not an rbcflow frame)";
      return nullptr;
    }
    return a;
  };
  auto text = [&](const char* name) -> vtkStringArray* {
    auto* a = fd ? vtkStringArray::SafeDownCast(fd->GetAbstractArray(name)) : nullptr;
    if (!a || a->GetNumberOfValues() < 1) {
      error = std::string("field data '") + name + "' missing (not an rbcflow frame)";
      return nullptr;
    }
    return a;
  };
  vtkDataArray *time = number("TimeValue", 1), *step = time ? number("step", 1) : nullptr,
               *domain = step ? number("domain", 3) : nullptr;
  vtkStringArray *name = domain ? text("scene_name") : nullptr,
                 *fp = name ? text("scene_fingerprint") : nullptr;
  if (!fp) return false;
  view.t = time->GetComponent(0, 0);
  view.step = std::uint64_t(step->GetComponent(0, 0));
  view.length = domain->GetComponent(0, 0);
  view.height = domain->GetComponent(0, 1);
  view.dx = domain->GetComponent(0, 2);
  view.scene_name = name->GetValue(0);
  view.scene_fingerprint = fp->GetValue(0);
  return true;
}

}  // namespace rbcflow::render

// ParaView .vtp/.pvd series (see vtp_series.hpp).
#include "render/vtp_series.hpp"

#include <vtkCallbackCommand.h>
#include <vtkExecutive.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "render/polydata.hpp"
#include "solver/base/file_io.hpp"

namespace rbcflow::render {

namespace fs = std::filesystem;

VtpSeries::VtpSeries(fs::path dir, std::vector<std::string> fields)
    : dir_(std::move(dir)), index_(dir_ / "series.pvd"), fields_(std::move(fields)) {
  std::error_code ec;
  fs::create_directories(dir_ / "vtk", ec);
  if (ec) throw std::runtime_error((dir_ / "vtk").string() + ": cannot create folder (" +
                                   ec.message() + ")");
}

void VtpSeries::write(const FrameSnapshot& s) {
  // One series holds one scene: a frame of another scene would make the index meaningless.
  if (have_fingerprint_ && s.scene_fingerprint != fingerprint_)
    throw std::runtime_error(index_.string() + ": frame at t = " + std::to_string(s.t) +
                             " s is from a different scene ('" + s.scene_name + "')");
  fingerprint_ = s.scene_fingerprint;
  have_fingerprint_ = true;

  // The frame under a temporary name, renamed when the writer reports success.
  char name[64];
  std::snprintf(name, sizeof name, "frame_%09llu.vtp", static_cast<unsigned long long>(s.step));
  const fs::path file = dir_ / "vtk" / name;
  const std::string part = file.string() + ".part";
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(toPolyData(s, fields_));
  writer->SetFileName(part.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw binary
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0) {
    std::error_code ec;
    fs::remove(part, ec);
    throw std::runtime_error(file.string() + ": cannot write frame (disk full or not writable?)");
  }
  renameIntoPlace(part, file);

  // The index lists this frame only once it is complete.
  entries_.push_back({s.t, "vtk/" + std::string(name)});
  writeIndex();
}

void VtpSeries::writeIndex() const {
  const std::string part = index_.string() + ".part";
  {
    std::ofstream f(part);
    f << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
    char line[256];
    for (const SeriesEntry& e : entries_) {
      std::snprintf(line, sizeof line, "    <DataSet timestep=\"%.17g\" part=\"0\" file=\"%s\"/>\n",
                    e.t, e.file.c_str());
      f << line;
    }
    f << "  </Collection>\n</VTKFile>\n";
    f.flush();
    if (!f) throw std::runtime_error(index_.string() + ": cannot write index (disk full?)");
  }
  renameIntoPlace(part, index_);
}

std::size_t VtpSeries::resumeBefore(double t) {
  entries_.clear();
  for (const SeriesEntry& e : readSeriesIndex(index_).value_or(std::vector<SeriesEntry>{}))
    if (e.t < t) entries_.push_back(e);
  return entries_.size();
}

vtkSmartPointer<vtkPolyData> readFrameFile(const fs::path& vtp) {
  std::error_code ec;
  if (!fs::is_regular_file(vtp, ec))
    throw std::runtime_error(vtp.string() + ": frame file missing");
  // VTK reports a damaged file through ErrorEvents of the reader, its executive and its XML
  // parser; they are caught here instead of printed.
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  bool failed = false;
  auto on_error = vtkSmartPointer<vtkCallbackCommand>::New();
  on_error->SetClientData(&failed);
  on_error->SetCallback([](vtkObject*, unsigned long, void* flag, void*) {
    *static_cast<bool*>(flag) = true;
  });
  reader->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, on_error);
  reader->SetReaderErrorObserver(on_error);
  reader->SetParserErrorObserver(on_error);
  reader->SetFileName(vtp.c_str());
  reader->Update();
  vtkPolyData* pd = reader->GetOutput();
  FrameView view;
  std::string error;
  if (failed || reader->GetErrorCode() != 0 || !pd || pd->GetNumberOfPoints() == 0)
    throw std::runtime_error(vtp.string() + ": cannot read frame (damaged or not a .vtp file)");
  if (!readFrameView(pd, view, error)) throw std::runtime_error(vtp.string() + ": " + error);
  return pd;
}

}  // namespace rbcflow::render

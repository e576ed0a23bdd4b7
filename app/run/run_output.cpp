#include "app/run/run_output.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <stdexcept>

#include <vtkPolyData.h>

#include "render/polydata.hpp"

#include "solver/io/h5_text.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_parse.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

namespace {

// A restarted run may continue only the files of its own scene: every key that shapes the
// particles (the table's fixed keys) must be as the folder's diagnostics.h5 recorded it. Other
// keys (the end time, stiffnesses, output) may change on a restart.
void checkSameScene(const fs::path& diag, const SceneSpec& spec) {
  if (!fs::exists(diag)) return;
  std::optional<std::string> old_text;
  try {
    old_text = fileTextAttr(diag.string(), "scene");
  } catch (const H5::Exception&) {
  }
  if (!old_text)
    throw std::runtime_error(diag.string() + ": not a diagnostics file of rbcflow (no scene "
                             "attribute); continue into another folder with --out");
  const ParseResult old = parseSceneString(*old_text, diag.string());
  if (!old.spec) throw std::runtime_error(diag.string() + ": its scene attribute does not parse");
  const SceneDiff diff = sceneDiff(*old.spec, spec);
  if (const SceneChange* c = diff.firstAtLeast(EditPolicy::Fixed))
    throw std::runtime_error(diag.string() + ": written by another scene (" + c->key + " = " +
                             c->from + " there, " + c->to +
                             " in the restart); continue into another folder with --out");}

DiagnosticsFile openDiagnostics(const fs::path& dir, const SceneSpec& spec,
                                const std::string& scene,
                                const std::optional<RunOutput::Resume>& resume) {
  const std::string path = (dir / "diagnostics.h5").string();
  if (resume) checkSameScene(diagnosticsResumeSource(path), spec);
  return resume ? DiagnosticsFile(path, scene, resume->step) : DiagnosticsFile(path, scene);
}
}  // namespace

std::string newRunId() {
  const std::time_t t = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&t));
  std::random_device rd;
  char id[64];
  std::snprintf(id, sizeof id, "%s-%08x", stamp, static_cast<unsigned>(rd()));
  return id;
}

std::optional<std::string> folderRunId(const fs::path& dir) {
  std::optional<std::string> found;
  H5::Exception::dontPrint();
  for (const char* name : {"diagnostics.h5", "diagnostics.h5.ckpt", "diagnostics.h5.part", "checkpoint.h5"}) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / name, ec)) continue;
    if (!found) found = "";
    try {
      if (const auto id = fileTextAttr((dir / name).string(), "run_id")) return id;
    } catch (const H5::Exception&) {  // a .part left by a killed run may not open
    }
  }
  return found;
}

RunOutput::RunOutput(const fs::path& dir, const SceneSpec& spec, const std::string& scene,
                     std::optional<Resume> resume, const std::string& run_id)
    : dir_(dir), scene_(scene), run_id_(run_id), diag_(openDiagnostics(dir, spec, scene, resume)) {
  if (!run_id_.empty()) diag_.setRunId(run_id_);
  const std::vector<std::string> fields = splitFieldList(spec.fields);
  if (spec.vtk) {
    vtp_ = std::make_unique<render::VtpSeries>(dir, fields);
    if (resume) vtp_->resumeBefore(resume->t);
  }
  if (spec.h5_fields) {
    const std::optional<std::uint64_t> last = resume ? std::optional(resume->step) : std::nullopt;
    fields_ = std::make_unique<FieldsFile>((dir / "fields.h5").string(), scene, fields, last);
  }
  if (spec.render_frames) {
    png_ = true;
    style_.width = spec.render_width;
    style_.height = spec.render_height;
    style_.color_by = spec.render_color_by;
    if (!style_.color_by.empty()) png_fields_.push_back(style_.color_by);
    png_index_ = resume ? resume->frames : 0;
    // llvmpipe rasterises in the writer thread itself rather than in one thread per core of its
    // own, unless the user chose otherwise: while the solver's threads hold every core, extra
    // rasteriser threads only preempt them (and one preempted OpenMP thread stalls the rest at
    // the next barrier). Read when the first context of the process is made, which is later.
    setenv("LP_NUM_THREADS", "0", 0);
    std::error_code ec;
    fs::create_directories(dir / "frames", ec);
    if (ec) throw std::runtime_error((dir / "frames").string() + ": cannot create folder (" +
                                     ec.message() + ")");
  }
}

RunOutput::~RunOutput() {
  if (closed_) return;
  try {
    close("incomplete");
  } catch (...) {
  }
}

void RunOutput::row(const GlobalDiagnostics& g, std::vector<CellDiagnostics> cells) {
  thread_.post([this, g, cells = std::move(cells)] { diag_.append(g, cells); });
}

void RunOutput::frame(FrameSnapshot s) {
  ++frames_;
  thread_.post([this, s = std::move(s)] {
    diag_.append(s.global, s.cells);
    if (vtp_) vtp_->write(s);
    if (fields_) fields_->append(s);
    if (png_) writePng(s);
  });
}

// One PNG frame; the context and renderer are made here, on the writer thread, the first time.
void RunOutput::writePng(const FrameSnapshot& s) {
  if (!renderer_) {
    gl_ = std::make_unique<render::OffscreenContext>();
    gl_description_ = gl_->describe();
    renderer_ = std::make_unique<render::FrameRenderer>(*gl_);
  }
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.png", png_index_++);
  renderer_->writePng(render::toPolyData(s, png_fields_), style_, dir_ / "frames" / name);
}

// The rows so far go to the diagnostics journal first, so that whichever checkpoint a restart
// finds, the journal holds at least every row before it.
void RunOutput::checkpoint(Checkpoint c, const std::string& name) {
  c.run_id = run_id_;
  thread_.post([this, path = (dir_ / name).string(), c = std::move(c)] {
    diag_.journal();
    writeCheckpoint(path, c);
  });
}

// Every file is closed even after an error, so that what was written stays valid; the first
// error is the one reported.
void RunOutput::close(const std::string& status) {
  closed_ = true;
  std::exception_ptr first;
  auto attempt = [&](auto&& f) {
    try {
      f();
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  };
  // The GL objects belong to the writer thread: they are released there.
  if (renderer_) attempt([&] {
      thread_.post([this] {
        renderer_.reset();
        gl_.reset();
      });
    });
  attempt([&] { thread_.finish(); });
  std::string final_status = status;
  if (first) try {
      std::rethrow_exception(first);
    } catch (const std::exception& e) {
      final_status = std::string("output error: ") + e.what();
    }
  attempt([&] { diag_.close(final_status); });
  if (fields_) attempt([&] { fields_->close(final_status); });
  if (first) std::rethrow_exception(first);
}

}  // namespace rbcflow::app

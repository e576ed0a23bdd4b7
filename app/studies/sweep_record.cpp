// The typed reader of sweep.json (app/studies/sweep_record.hpp).
#include "app/studies/sweep_record.hpp"

#include <fstream>
#include <stdexcept>

#include "solver/base/file_io.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string pathComponentProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name == "." || name == "..") return "is '" + name + "', which names a folder, not a run";
  if (name.find('/') != std::string::npos) return "holds a '/'";
  if (name.find('\0') != std::string::npos) return "holds a NUL byte";
  if (name.size() > kMaxNameLength)
    return "is " + std::to_string(name.size()) + " bytes long, more than the " +
           std::to_string(kMaxNameLength) + " a folder name may have here";
  return "";
}

namespace {

// Reads the fields of one JSON object, each checked for its type; errors name the file and the
// field's path ("variations[3].study").
class Fields {
 public:
  Fields(const json& j, const fs::path& file, std::string where)
      : j_(j), file_(file), where_(std::move(where)) {
    if (!j_.is_object()) fail("", "is " + typeName(j_) + ", expected an object");
  }
  // A field absent or null leaves `out` as it is.
  void text(const char* key, std::string& out) const {
    if (const json* v = find(key)) {
      if (!v->is_string()) fail(key, "is " + typeName(*v) + ", expected a string");
      out = v->get<std::string>();
    }
  }
  template <class Number>
  void number(const char* key, Number& out) const {
    if (const json* v = find(key)) {
      if (!v->is_number()) fail(key, "is " + typeName(*v) + ", expected a number");
      if constexpr (std::is_integral_v<Number>) {
        if (!v->is_number_integer() || (std::is_unsigned_v<Number> && v->get<double>() < 0))
          fail(key, "is " + v->dump() + ", expected a whole number");
        out = v->get<Number>();
      } else {
        out = v->get<Number>();
      }
    }
  }
  template <class Number>
  void number(const char* key, std::optional<Number>& out) const {
    if (!find(key)) return;
    Number n{};
    number(key, n);
    out = n;
  }
  // An array of strings; with `nulls`, a null element reads as "".
  void texts(const char* key, std::vector<std::string>& out, bool nulls = false) const {
    if (const json* v = find(key)) {
      if (!v->is_array()) fail(key, "is " + typeName(*v) + ", expected an array of strings");
      for (std::size_t i = 0; i < v->size(); ++i) {
        if (nulls && (*v)[i].is_null()) {
          out.emplace_back();
          continue;
        }
        if (!(*v)[i].is_string())
          fail(std::string(key) + "[" + std::to_string(i) + "]",
               "is " + typeName((*v)[i]) + ", expected a string");
        out.push_back((*v)[i].get<std::string>());
      }
    }
  }
  // A name that becomes a folder: one path component.
  void name(const char* key, std::string& out, bool required) const {
    text(key, out);
    if (!required && out.empty()) return;
    if (const std::string problem = pathComponentProblem(out); !problem.empty())
      fail(key, "'" + out + "' " + problem);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    const std::string field = where_ + (where_.empty() || key.empty() ? "" : ".") + key;
    throw std::invalid_argument(file_.string() + ": " + (field.empty() ? "" : field + ": ") + reason);
  }

 private:
  const json* find(const char* key) const {
    const auto it = j_.find(key);
    return it == j_.end() || it->is_null() ? nullptr : &*it;
  }
  static std::string typeName(const json& v) {
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    if (v.is_boolean()) return "a boolean";
    if (v.is_array()) return "an array";
    if (v.is_object()) return "an object";
    return "null";
  }
  const json& j_;
  const fs::path& file_;
  std::string where_;
};

}  // namespace

SweepRecord parseSweepRecord(const json& j, const fs::path& file) {
  SweepRecord r;
  const Fields top(j, file, "");
  if (!j.contains("studies") || !j.contains("variations"))
    top.fail("", "no studies or variations (not a sweep record)");
  top.text("version", r.version);
  top.text("out", r.out);
  top.text("updated", r.updated);
  top.number("ranks", r.ranks);
  top.number("threads_per_run", r.threads_per_run);
  top.number("wall_seconds", r.wall_seconds);
  top.number("cpu_seconds", r.cpu_seconds);
  for (const char* list : {"studies", "variations"})
    if (!j[list].is_array()) top.fail(list, "is not an array");
  for (std::size_t i = 0; i < j["studies"].size(); ++i) {
    const json& s = j["studies"][i];
    const Fields f(s, file, "studies[" + std::to_string(i) + "]");
    SweepRecord::Study study;
    f.text("file", study.file);
    f.name("name", study.name, true);
    f.text("title", study.title);
    f.text("findings", study.findings);
    study.raw = s;
    r.studies.push_back(std::move(study));
  }
  for (std::size_t i = 0; i < j["variations"].size(); ++i) {
    const json& v = j["variations"][i];
    const Fields f(v, file, "variations[" + std::to_string(i) + "]");
    SweepRecord::Variation var;
    f.name("study", var.study, true);
    f.name("variation", var.variation, true);
    f.number("replica", var.replica);
    f.text("dir", var.dir);
    // The run folder lies inside the sweep folder: relative, with no ".." on its way.
    const fs::path dir(var.dir);
    if (dir.is_absolute()) f.fail("dir", "'" + var.dir + "' is not relative to the sweep folder");
    for (const fs::path& part : dir)
      if (part == "..") f.fail("dir", "'" + var.dir + "' leaves the sweep folder");
    f.text("scene", var.scene);
    f.texts("set", var.set);
    f.text("status", var.status);
    f.text("cause", var.cause);
    f.text("same_as", var.same_as);
    f.text("version", var.version);
    f.number("t", var.t);
    f.number("steps", var.steps);
    f.number("wall_seconds", var.wall_seconds);
    f.number("cpu_seconds", var.cpu_seconds);
    f.text("host", var.host);
    f.number("rank", var.rank);
    f.texts("starts", var.starts);
    f.texts("versions", var.versions, true);
    var.raw = v;
    r.variations.push_back(std::move(var));
  }
  return r;
}

SweepRecord readSweepRecord(const fs::path& file) {
  std::string text, error;
  if (!readTextFile(file, kMaxSweepRecordBytes, text, error))
    throw std::invalid_argument(file.string() + ": " + error);
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(file.string() + ": not JSON (" + e.what() + ")");
  }
  return parseSweepRecord(j, file);
}

std::map<std::string, SweepRecord::Variation> variationsByName(const fs::path& file) {
  std::map<std::string, SweepRecord::Variation> out;
  for (SweepRecord::Variation& v : readSweepRecord(file).variations) out[v.variation] = std::move(v);
  return out;
}

}  // namespace rbcflow::app

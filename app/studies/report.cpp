// The report: one HTML page for the studies of one or several sweep folders: per study the
// paper-style figures (DI, velocity, centre distance, ΔP against time, every variation and cell
// by role), one variation's frames at the paper's snapshot times, every finding of the paper
// checked (findings.hpp), and the runs' metadata with links to their ParaView series. Figures
// are PNG files in REPORT_files/ beside the page, so it opens from disk with no server; the
// findings also go to REPORT.json.
#include <vtkPolyData.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/studies/ensemble.hpp"
#include "app/studies/findings.hpp"
#include "app/studies/report.hpp"
#include "app/studies/sweep_record.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "render/plots.hpp"
#include "render/vtp_series.hpp"
#include "solver/base/file_io.hpp"
#include "solver/scene/scene_parse.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string fmt(const char* f, double v) { return formatf(f, v); }

// A path relative to the page's folder (absolute only when none can be made), so that a page
// names no folder of the machine it was made on.
fs::path fromPage(const fs::path& target, const fs::path& page_dir) {
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(target), fs::absolute(page_dir), ec);
  if (ec || rel.empty()) rel = fs::absolute(target);
  return rel;
}

// A path as the page links it: relative to the page's folder, '/'-separated, each part escaped.
std::string href(const fs::path& target, const fs::path& page_dir) {
  const fs::path rel = fromPage(target, page_dir);
  std::string s;
  for (const auto& part : rel) {
    if (!s.empty()) s += "/";
    for (unsigned char c : part.string()) {
      if (std::isalnum(c) || std::string("-_.~").find(char(c)) != std::string::npos) s += char(c);
      else {
        char hex[4];  // each byte as %XX, the byte taken unsigned (UTF-8 letters are > 127)
        std::snprintf(hex, sizeof hex, "%%%02X", unsigned(c));
        s += hex;
      }
    }
  }
  return s;
}

// One study of one sweep folder, as read for the page.
struct StudySection {
  std::string name, title, file, findings_key;
  fs::path sweep_dir;
  std::vector<SweepRecord::Variation> records;  // its runs' records in sweep.json (one per
                                                // replica of a replicated variation)
  std::vector<fs::path> dirs;   // their run folders
  std::vector<StudyRun> jobs;   // their runs
  // One per variation: its run, or the mean of its replicas (with their range as a band); the
  // folder whose frames show it; and, for a replicated variation, its replicas' indices in jobs.
  std::vector<StudyRun> runs;
  std::vector<fs::path> run_dirs;
  std::vector<std::vector<std::size_t>> replicas;
  // Replica set r: replica r of every replicated variation, the one run of the others; empty
  // when no variation has replicas.
  std::vector<std::vector<StudyRun>> replica_sets;
  std::vector<std::string> notes;
};

// The times of the snapshot strip [s]: the paper's Fig. 11 times in the uniform capillary
// (0 to 0.4 ms by 0.08 ms) when the run reached 0.4 ms, else six evenly to the run's end.
std::vector<double> snapshotTimes(const std::string& findings, double t_end) {
  std::vector<double> t;
  if (findings != "3.6" && findings != "validation" && t_end >= 0.4e-3 - 1e-12 && t_end < 0.45e-3)
    for (int k = 0; k <= 5; ++k) t.push_back(k * 0.08e-3);
  else
    for (int k = 0; k <= 5; ++k) t.push_back(t_end * k / 5);
  return t;
}

// The frames of `run_dir` nearest to `times`, rendered into `out` (frame_<k>.png); returns the
// files and the times they show.
std::vector<std::pair<fs::path, double>> renderSnapshots(render::OffscreenContext& gl,
                                                         const fs::path& run_dir,
                                                         const std::vector<double>& times,
                                                         const fs::path& out) {
  std::vector<std::pair<fs::path, double>> shots;
  const auto entries = render::readSeriesIndex(run_dir / "series.pvd");
  if (!entries || entries->empty()) return shots;
  render::FrameRenderer renderer(gl);
  render::FrameStyle style;
  style.width = 640;  // small: the report is committed with its figures
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < entries->size(); ++i)
      if (std::abs((*entries)[i].t - times[k]) < std::abs((*entries)[best].t - times[k])) best = i;
    const fs::path png = out / ("frame_" + std::to_string(k) + ".png");
    renderer.writePng(render::readFrameFile(run_dir / (*entries)[best].file), style, png);
    shots.push_back({png, (*entries)[best].t});
  }
  return shots;
}

// The studies of a sweep folder, their runs read.
std::vector<StudySection> readSweep(const fs::path& dir) {
  const fs::path file = dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw std::invalid_argument(file.string() + ": missing (not the folder of rbcflow sweep)");
  const SweepRecord sweep = readSweepRecord(file);
  std::vector<StudySection> out;
  for (const SweepRecord::Study& s : sweep.studies) {
    StudySection sec;
    sec.name = s.name;
    sec.title = s.title;
    sec.file = s.file;
    sec.findings_key = s.findings;
    sec.sweep_dir = dir;
    std::vector<std::string> order;
    std::map<std::string, std::vector<std::size_t>> members;  // variation -> its runs in jobs
    for (const SweepRecord::Variation& v : sweep.variations) {
      if (v.study != sec.name) continue;
      sec.records.push_back(v);
      const fs::path run_dir = dir / v.dir;
      sec.dirs.push_back(run_dir);
      StudyRun r;
      r.variation = v.variation;
      r.status = v.status;
      r.cause = v.cause;
      r.t_stop = v.t.value_or(NAN);
      std::error_code ec;
      if (fs::is_regular_file(run_dir / "scene.resolved.toml", ec)) {
        const ParseResult p = parseSceneFile((run_dir / "scene.resolved.toml").string());
        r.spec = p.spec;
      }
      // Only complete runs decide a finding (StudyRun::usable); a failed run's curves are
      // drawn to where it stopped, and an interrupted one is only listed.
      if (r.status == "complete" || r.status == "failed") {
        try {
          r.diag = render::readRunDiagnostics(run_dir);
        } catch (const std::exception& e) {
          sec.notes.push_back(e.what());
        }
      }
      if (!members.count(r.variation)) order.push_back(r.variation);
      members[r.variation].push_back(sec.jobs.size());
      sec.jobs.push_back(std::move(r));
    }
    // Each variation: its run, or the mean of its replicas when every one is complete.
    std::size_t k_min = SIZE_MAX;
    for (const std::string& name : order) {
      const std::vector<std::size_t>& idx = members[name];
      sec.run_dirs.push_back(sec.dirs[idx[0]]);
      if (sec.records[idx[0]].replica < 0) {
        sec.runs.push_back(sec.jobs[idx[0]]);
        sec.replicas.emplace_back();
        continue;
      }
      StudyRun m;
      m.variation = name;
      m.spec = sec.jobs[idx[0]].spec;
      m.status = "complete";
      std::vector<render::RunDiagnostics> diags;
      for (std::size_t i : idx) {
        if (sec.jobs[i].status != "complete") m.status = sec.jobs[i].status;
        else if (sec.jobs[i].diag) diags.push_back(*sec.jobs[i].diag);
      }
      if (m.status == "complete" && diags.size() == idx.size()) {
        try {
          m.diag = ensembleMean(summariseReplicas(diags, m.spec ? periodOf(*m.spec) : 0.0),
                                name + " (mean of " + std::to_string(idx.size()) + ")");
        } catch (const std::exception& e) {
          sec.notes.push_back(name + ": " + e.what());
          m.status = "not replicas of one scene";
        }
      }
      sec.runs.push_back(std::move(m));
      sec.replicas.push_back(idx);
      k_min = std::min(k_min, idx.size());
    }
    if (k_min != SIZE_MAX)
      for (std::size_t r = 0; r < k_min; ++r) {
        std::vector<StudyRun> set;
        for (std::size_t p = 0; p < sec.runs.size(); ++p)
          set.push_back(sec.replicas[p].empty() ? sec.runs[p] : sec.jobs[sec.replicas[p][r]]);
        sec.replica_sets.push_back(std::move(set));
      }
    out.push_back(std::move(sec));
  }
  return out;
}

const char* kStyle = R"css(
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 3px 6px; vertical-align: top; text-align: left; }
th { background: #f0f0f0; }
td.pass { background: #d8f5d0; } td.fail { background: #f8d0d0; } td.notrun { background: #eee; }
td.spread { background: #f8ecc0; }
.figs img { width: 49%; }
.strip figure { display: inline-block; width: 32%; margin: 0 0 0.5em; } .strip img { width: 100%; }
.small { color: #666; font-size: 0.85em; }
)css";

// Once the page has loaded, the body's data-images says how many images decoded ("12/12"):
// what a reader sees as a broken figure, for a test in a headless browser to read.
const char* kImageCheck = R"js(<script>
window.addEventListener('load', function () {
  var all = document.images, ok = 0;
  for (var i = 0; i < all.length; ++i) if (all[i].complete && all[i].naturalWidth > 0) ++ok;
  document.body.dataset.images = ok + '/' + all.length;
});
</script>
)js";

std::string verdictClass(Finding::Verdict v) {
  switch (v) {
    case Finding::Verdict::Pass: return "pass";
    case Finding::Verdict::Fail: return "fail";
    case Finding::Verdict::WithinSpread: return "spread";
    case Finding::Verdict::NotRun: break;
  }
  return "notrun";
}

}  // namespace

ReportSummary writeReport(const ReportOptions& o) {
  // Every folder is read before anything is written.
  std::vector<StudySection> sections;
  std::vector<SweepRecord> records;
  for (const std::string& d : o.dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw std::invalid_argument(d + ": no such folder");
    auto s = readSweep(d);
    sections.insert(sections.end(), s.begin(), s.end());
    records.push_back(readSweepRecord(fs::path(d) / "sweep.json"));
  }
  const fs::path page = o.out.empty() ? fs::path(o.dirs[0]) / "report.html" : fs::path(o.out);
  const fs::path page_dir = page.parent_path().empty() ? fs::path(".") : page.parent_path();
  const fs::path files = page_dir / (page.stem().string() + "_files");
  std::error_code ec;
  fs::create_directories(files, ec);
  if (ec)
    throw std::runtime_error(files.string() + ": cannot create folder (" + ec.message() + ")");

  std::ostringstream body, summary;
  json report = {{"page", page.string()}, {"studies", json::array()}};
  int counts[4] = {0, 0, 0, 0};  // by Finding::Verdict
  render::OffscreenContext gl;
  std::map<std::string, int> used_names;
  for (StudySection& s : sections) {
    // A folder of its own per study (a second sweep folder with the same study gets a suffix).
    const int n = used_names[s.name]++;
    const std::string id = n ? s.name + "_" + std::to_string(n + 1) : s.name;
    const fs::path sdir = files / id;
    fs::create_directories(sdir, ec);

    body << "<h2 id=\"" << esc(id) << "\">" << esc(s.title.empty() ? s.name : s.title) << "</h2>\n";
    body << "<p class=\"small\">study <code>" << esc(fromPage(s.file, page_dir).string())
         << "</code> in sweep folder <code>" << esc(fromPage(s.sweep_dir, page_dir).string())
         << "</code>; "
         << "findings: " << esc(s.findings_key.empty() ? "none (not one of the paper's studies)" : s.findings_key)
         << "</p>\n";

    // The findings.
    const std::vector<Finding> findings =
        checkFindingsWithReplicas(s.findings_key, s.runs, s.replica_sets);
    json jf = json::array();
    if (!findings.empty()) {
      body << "<table class=\"findings\"><tr><th>finding</th><th>the paper</th><th>numbers</th>"
              "<th>rule</th><th>verdict</th></tr>\n";
      for (const Finding& f : findings) {
        ++counts[int(f.verdict)];
        body << "<tr class=\"finding\"><td>" << esc(f.id) << "</td><td>" << esc(f.claim) << "</td><td>"
             << esc(f.numbers) << "</td><td>" << esc(f.rule) << "</td><td class=\""
             << verdictClass(f.verdict) << "\">" << verdictName(f.verdict) << "</td></tr>\n";
        summary << "<tr><td><a href=\"#" << esc(id) << "\">" << esc(f.id) << "</a></td><td>"
                << esc(f.claim) << "</td><td class=\"" << verdictClass(f.verdict) << "\">"
                << verdictName(f.verdict) << "</td></tr>\n";
        std::fprintf(stderr, "  %-8s %-16s %s\n    %s\n", verdictName(f.verdict), f.id.c_str(),
                     f.claim.c_str(), f.numbers.c_str());
        jf.push_back({{"id", f.id}, {"claim", f.claim}, {"numbers", f.numbers}, {"rule", f.rule},
                      {"verdict", verdictName(f.verdict)}});
      }
      body << "</table>\n";
      if (s.replica_sets.empty())
        body << "<p class=\"small\">These runs have no replicas (<code>replicas = K</code> in the "
                "study): a margin is a difference between single runs, so a margin smaller than "
                "the model's run-to-run spread (docs/results/error_bar.md) is not "
                "decisive.</p>\n";
      else
        body << "<p class=\"small\">A variation with replicas (runs that differ only by the 1e-6 "
                "dx jitter of the initial lattice) is the mean of them; a verdict stands only "
                "when each of the " << s.replica_sets.size() << " replica sets (replica r of "
                "every such variation) gives it, else it is \"within spread\".</p>\n";
    }

    // The figures: every complete or failed run with cells, overlaid.
    std::vector<render::RunDiagnostics> plotted;
    for (const StudyRun& r : s.runs)
      if (r.diag && !r.diag->cells.empty()) {
        plotted.push_back(*r.diag);
        if (plotted.back().lower.empty())
          plotted.back().name = r.variation + (r.status == "failed" ? " (failed)" : "");
      }
    if (!plotted.empty()) {
      try {
        for (const std::string& note : render::writeDiagnosticsPlots(plotted, sdir)) s.notes.push_back(note);
        body << "<div class=\"figs\">";
        for (const std::string& name : render::plotFileNames())
          if (fs::exists(sdir / "plots" / name))
            body << "<img src=\"" << href(sdir / "plots" / name, page_dir) << "\" alt=\""
                 << esc(s.name + " " + name) << "\">";
        body << "</div>\n<p class=\"small\">Each curve is a variation (line style) and a cell by "
                "its role (colour); the mean of a variation's replicas is drawn with their range "
                "as a band.</p>\n";
      } catch (const std::exception& e) {
        s.notes.push_back(std::string("plots: ") + e.what());
      }
    }

    // One variation's frames at the paper's snapshot times: the first complete one.
    for (std::size_t i = 0; i < s.runs.size(); ++i) {
      if (!s.runs[i].diag || !fs::exists(s.run_dirs[i] / "series.pvd")) continue;
      try {
        const auto shots = renderSnapshots(
            gl, s.run_dirs[i], snapshotTimes(s.findings_key, s.runs[i].diag->t.back() * 1e-3), sdir);
        body << "<p>Frames of <b>" << esc(s.runs[i].variation)
             << (s.replicas[i].empty() ? "" : " (replica 0)") << "</b>:</p><div class=\"strip\">";
        for (const auto& [png, t] : shots)
          body << "<figure><img src=\"" << href(png, page_dir) << "\" alt=\"frame at t = "
               << fmt("%.3g", t * 1e3) << " ms\"><figcaption>t = " << fmt("%.3g", t * 1e3)
               << " ms</figcaption></figure>";
        body << "</div>\n";
      } catch (const std::exception& e) {
        s.notes.push_back(std::string("frames: ") + e.what());
      }
      break;
    }

    // The runs.
    body << "<table class=\"runs\"><tr><th>variation</th><th>status</th><th>overrides</th>"
            "<th>steps</th><th>t end [ms]</th><th>wall [s]</th><th>host / rank</th><th>starts</th>"
            "<th>files</th></tr>\n";
    for (std::size_t i = 0; i < s.records.size(); ++i) {
      const SweepRecord::Variation& v = s.records[i];
      std::string set;
      for (const std::string& x : v.set) set += (set.empty() ? "" : "<br>") + esc(x);
      // Each start with the binary that made it, where the sweep recorded it.
      std::string starts;
      for (std::size_t k = 0; k < v.starts.size(); ++k) {
        starts += (starts.empty() ? "" : "; ") + v.starts[k];
        if (k < v.versions.size() && !v.versions[k].empty()) starts += " (" + v.versions[k] + ")";
      }
      if (!v.same_as.empty()) starts = "the same run as " + v.same_as;
      const std::string label =
          v.variation + (v.replica >= 0 ? " replica " + std::to_string(v.replica) : "");
      body << "<tr><td>" << esc(label) << "</td><td>" << esc(v.status)
           << (!v.cause.empty() ? "<br><span class=\"small\">" + esc(v.cause) + "</span>" : "")
           << "</td><td class=\"small\">" << set << "</td><td>"
           << (v.steps ? std::to_string(*v.steps) : "") << "</td><td>"
           << (v.t ? fmt("%.4g", *v.t * 1e3) : "") << "</td><td>"
           << (v.wall_seconds ? fmt("%.0f", *v.wall_seconds) : "") << "</td><td>"
           << esc(v.host) << (v.rank ? " / " + std::to_string(*v.rank) : "")
           << "</td><td class=\"small\">" << esc(starts) << "</td><td>";
      for (const char* f : {"series.pvd", "scene.resolved.toml", "diagnostics.h5"})
        if (fs::exists(s.dirs[i] / f))
          body << "<a href=\"" << href(s.dirs[i] / f, page_dir) << "\">" << f << "</a> ";
      body << "</td></tr>\n";
    }
    body << "</table>\n";
    for (const std::string& note : s.notes) body << "<p class=\"small\">note: " << esc(note) << "</p>\n";
    report["studies"].push_back({{"name", s.name}, {"findings_section", s.findings_key}, {"findings", jf}});
  }

  // The sweeps' metadata: version, machines, ranks, time.
  std::ostringstream meta;
  meta << "<table><tr><th>sweep folder</th><th>version</th><th>updated</th><th>ranks × threads</th>"
          "<th>hosts</th><th>CPU hours</th><th>wall hours</th></tr>\n";
  for (std::size_t k = 0; k < o.dirs.size(); ++k) {
    const SweepRecord& j = records[k];
    std::map<std::string, int> hosts;
    for (const SweepRecord::Variation& v : j.variations)
      if (!v.host.empty()) ++hosts[v.host];
    std::string h;
    for (const auto& [name, n] : hosts) h += (h.empty() ? "" : ", ") + name;
    meta << "<tr><td><code>" << esc(fromPage(o.dirs[k], page_dir).string())
         << "</code></td><td>" << esc(j.version) << "</td><td>" << esc(j.updated) << "</td><td>"
         << j.ranks << " × " << j.threads_per_run << "</td><td>" << esc(h) << "</td><td>"
         << fmt("%.2f", j.cpu_seconds / 3600) << "</td><td>" << fmt("%.2f", j.wall_seconds / 3600)
         << "</td></tr>\n";
  }
  meta << "</table>\n";

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rbcflow report"
       << "</title><style>" << kStyle << "</style></head><body>\n<h1>rbcflow: the paper's studies</h1>\n"
       << "<p>Findings: <b>" << counts[0] << " pass</b>, <b>" << counts[1] << " fail</b>, <b>"
       << counts[3] << " within spread</b>, <b>"
       << counts[2] << " not run</b>. A finding is checked on complete runs only; \"not run\" "
       << "says what it lacks.</p>\n<table class=\"summary\"><tr><th>finding</th><th>the paper</th>"
       << "<th>verdict</th></tr>\n" << summary.str() << "</table>\n" << meta.str() << body.str()
       << kImageCheck << "</body></html>\n";
  report["pass"] = counts[0];
  report["fail"] = counts[1];
  report["not_run"] = counts[2];
  report["within_spread"] = counts[3];
  writeTextAtomically(page, html.str());
  writeTextAtomically(page_dir / (page.stem().string() + ".json"), report.dump(2) + "\n");
  return ReportSummary{page, counts[0], counts[1], counts[3], counts[2]};
}

}  // namespace rbcflow::app

#include "solver/scene/scene_reference.hpp"

#include "solver/scene/scene_params.hpp"

namespace rbcflow {

namespace {

// Text safe inside a Markdown table cell: pipes escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// Inline code, or an empty cell for empty text.
std::string code(const std::string& text) {
  return text.empty() ? "" : "`" + text + "`";
}

// The value type as a reader would write it.
std::string typeCell(const ParamInfo& p) {
  switch (p.type) {
    case ParamType::Double:
      return "number";
    case ParamType::Int:
      return "integer";
    case ParamType::Bool:
      return "boolean";
    case ParamType::String:
      return "string";
    case ParamType::Choice: {
      std::string out;
      for (const std::string& c : p.choices)
        out += (out.empty() ? "" : " \\| ") + code("\"" + c + "\"");
      return out;
    }
    case ParamType::Vec2:
      return "[number, number]";
  }
  return {};
}


}  // namespace

// A fixed preamble, then the table in parameter-table order.
std::string sceneReferenceMarkdown() {
  std::string out =
      "# Scene file reference\n"
      "\n"
      "Generated from the parameter table in `solver/scene/scene_params.cpp` by `rbcflow keys`; do not\n"
      "edit by hand, regenerate with `rbcflow keys > docs/scene-reference.md`.\n"
      "\n"
      "A scene is a TOML file. Each key below is written in its section: `domain.dx` is `dx` "
      "under\n"
      "`[domain]`. Any other key or section is an error. Integers are accepted where numbers are\n"
      "expected. `rbcflow run --set key.path=value` overrides a key, e.g. `--set time.dt=1e-6` or\n"
      "`--set boundary.top.type=wall`. Keys marked *required* have no default.\n"
      "\n"
      "`cells[]` keys belong to `[[cells]]`, a TOML array of tables: one `[[cells]]` block per "
      "cell,\n"
      "each with its own keys (`radius` for `cells[].radius`). Errors name the element, counted "
      "from 0\n"
      "(`cells[1].radius`), and `--set cells[0].bending_stiffness=2.5e-8` changes the first cell "
      "(it\n"
      "cannot add one).\n"
      "\n"
      "Edit: *live* keys change in place while a simulation runs; changing a *rebuild* key builds\n"
      "the simulation again and restores its state into it, so the run goes on from its time (as\n"
      "a restart with `--set` does); *fixed* keys shape the particles and are fixed for a run (the\n"
      "window starts again from t = 0, and a restart refuses a change).\n"
      "\n"
      "| Key | Type | Unit | Range | Default | Edit | Description |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const ParamInfo& p : sceneParams()) {
    out += "| " + code(p.key) + " | " + typeCell(p) + " | " + cell(p.unit) + " | " +
           cell(p.range.text()) + " | " + (p.required ? "*required*" : cell(code(p.default_text))) +
           " | " + editPolicyName(p.edit) + " | " + cell(p.doc) +
           (p.required_reason.empty() ? "" : " (required: " + cell(p.required_reason) + ")") +
           " |\n";
  }
  return out;
}

}  // namespace rbcflow

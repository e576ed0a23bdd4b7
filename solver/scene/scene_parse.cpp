#include "solver/scene/scene_parse.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <set>
#include <tuple>
#include <utility>

#include "solver/base/file_io.hpp"
#include "solver/base/toml_guard.hpp"
#include "solver/scene/scene_params.hpp"

namespace rbcflow {

namespace {

// The file name errors about command-line overrides carry.
constexpr const char* kSetFile = "--set";

// A node's TOML type as a person would name it.
const char* typeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::array:
      return "array";
    case toml::node_type::table:
      return "table";
    case toml::node_type::none:
      return "nothing";
  }
  return "?";
}

// The type name with its article: "an integer", "a string".
std::string withArticle(const char* type) {
  return std::string(std::string_view("aeiou").find(type[0]) == std::string_view::npos ? "a "
                                                                                       : "an ") +
         type;
}

SourcePos toPos(const toml::source_region& r) {
  return {static_cast<int>(r.begin.line), static_cast<int>(r.begin.column)};
}

// Letters, digits, '_' and '-': the only key names the table uses. A quoted key such as
// "domain.dx" is one TOML key with a dot in it, never a scene key.
bool isBareKey(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

// The components of a dotted path.
std::vector<std::string> splitDots(const std::string& path) {
  std::vector<std::string> out;
  for (std::size_t start = 0;;) {
    const std::size_t dot = path.find('.', start);
    out.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) return out;
    start = dot + 1;
  }
}

// "unknown key; did you mean 'domain.length'?"
std::string unknownReason(const std::string& what, const std::string& path) {
  const std::string hint = suggestScenePath(path);
  return hint.empty() ? what : what + "; did you mean '" + hint + "'?";
}

// "a section, not a key; set one of its keys, such as 'domain.length'"
std::string sectionReason(const std::string& section) {
  if (findSceneArray(section))
    for (const ParamInfo& p : sceneParams())
      if (p.array() == section)
        return "an array of tables, not a key; set a key of one element, such as '" +
               p.elementKey(0) + "'";
  for (const ParamInfo& p : sceneParams())
    if (p.key.compare(0, section.size() + 1, section + ".") == 0)
      return "a section, not a key; set one of its keys, such as '" + p.key + "'";
  return "a section, not a key";
}

// One parse: the spec being filled, where its values came from, and every error found.
class SceneReader {
 public:
  explicit SceneReader(std::string file) : file_(std::move(file)) {}

  // Put each "key.path=value" into the document, creating sections as needed.
  void applyOverrides(toml::table& doc, const std::vector<std::string>& overrides) {
    for (const std::string& text : overrides) {
      const std::size_t eq = text.find('=');
      const std::string key = trim(std::string_view(text).substr(0, eq));
      if (eq == std::string::npos || key.empty()) {
        errors_.push_back({kSetFile, 0, 0, "", "expected key.path=value, got '" + text + "'"});
        continue;
      }
      // "cells[0].radius" is the table key "cells[].radius" of element 0.
      const ElementPath element = splitElementPath(key);
      const ParamInfo* p = findSceneParam(element.key);
      if (!p) {
        const bool whole_element = element.index && element.key.size() > 2 &&
                                   findSceneArray(element.key.substr(0, element.key.size() - 2));
        const std::string section =
            whole_element ? element.key.substr(0, element.key.size() - 2) : key;
        errors_.push_back(
            {kSetFile, 0, 0, key,
             isSceneSection(section) ? sectionReason(section) : unknownReason("unknown key", key)});
        continue;
      }
      if (!p->array().empty() && !element.index) {
        errors_.push_back({kSetFile, 0, 0, key,
                           "a key of every [[" + p->array() + "]] block; name one element, " +
                               "such as '" + p->elementKey(0) + "'"});
        continue;
      }
      toml::table* section =
          p->array().empty() ? sectionFor(doc, *p) : elementFor(doc, *p, *element.index, key);
      if (!section) continue;
      setOverride(*section, p->name(), key, trim(std::string_view(text).substr(eq + 1)));
    }
  }

  // Walk a table: known keys are read, known sections descended into, anything else reported.
  void readTable(const toml::table& table, const std::string& prefix) {
    for (auto&& [k, node] : table) {
      const std::string name(k.str());
      const bool bare = isBareKey(name);
      const std::string shown = bare ? name : "\"" + name + "\"";
      const std::string path = prefix.empty() ? shown : prefix + "." + shown;
      const SourcePos key_pos = toPos(k.source());

      // A key of the table.
      if (const ParamInfo* p = bare ? findSceneParam(path) : nullptr) {
        readValue(*p, 0, node, key_pos);
        continue;
      }

      // An array of tables, [[cells]]: each element is read like a section of its own.
      if (const SceneArray* array = bare ? findSceneArray(path) : nullptr) {
        readArray(*array, node, key_pos);
        continue;
      }

      // A known section: tables are located at their header.
      if (bare && isSceneSection(path)) {
        const toml::table* sub = node.as_table();
        if (!sub) {
          error(path, key_pos, "expected a table [" + path + "], got " + typeName(node));
          continue;
        }
        const SourcePos header = toPos(node.source());
        if (header.line > 0) spec_.positions[path] = header;
        readTable(*sub, path);
        continue;
      }

      // Anything else is a mistake; do not look inside an unknown section ([x] or [[x]]).
      const bool section = node.is_table() || node.is_array_of_tables();
      const SourcePos at = section && node.source().begin.line > 0 ? toPos(node.source()) : key_pos;
      error(path, at, unknownReason(section ? "unknown section" : "unknown key", path));
    }
  }

  // Required keys nobody set: one error per absent section, else one per key at its section;
  // in an array of tables, one per element that lacks the key, at the element's header.
  void checkRequired(const toml::table& doc) {
    std::vector<std::string> absent;  // absent sections, in table order
    for (const ParamInfo& p : sceneParams()) {
      if (!p.required) continue;
      if (!p.array().empty()) {
        for (std::size_t i = 0; i < paramElements(p, spec_); ++i) {
          const std::string key = p.elementKey(i);
          if (seen_.count(key)) continue;
          const auto header = spec_.positions.find(p.array() + "[" + std::to_string(i) + "]");
          error(key, header == spec_.positions.end() ? SourcePos{} : header->second,
                "missing required key" +
                    (p.required_reason.empty() ? "" : " (" + p.required_reason + ")"));
        }
        continue;
      }
      if (seen_.count(p.key)) continue;
      const std::string section = p.section();
      const toml::node* node = doc.at_path(section).node();
      if (!node) {
        if (std::find(absent.begin(), absent.end(), section) == absent.end())
          absent.push_back(section);
        continue;
      }
      if (!node->is_table()) continue;  // already reported as a wrong type
      std::string reason = "missing required key";
      if (!p.required_reason.empty()) reason += " (" + p.required_reason + ")";
      const auto header = spec_.positions.find(section);
      error(p.key, header == spec_.positions.end() ? SourcePos{} : header->second, reason);
    }
    for (const std::string& section : absent) {
      std::string keys;
      for (const ParamInfo& p : sceneParams()) {
        if (!p.required || p.section() != section) continue;
        keys += (keys.empty() ? "" : ", ") + p.name();
        if (!p.required_reason.empty()) keys += " (" + p.required_reason + ")";
      }
      error(section, {}, "missing required section [" + section + "], which must set " + keys);
    }
  }

  // The spec when nothing went wrong; errors of the file in line order, then the rest.
  ParseResult finish() {
    std::stable_sort(errors_.begin(), errors_.end(), [&](const SceneError& a, const SceneError& b) {
      const auto rank = [&](const SceneError& e) {
        return std::make_tuple(e.file != file_, e.line == 0, e.line, e.column);
      };
      return rank(a) < rank(b);
    });
    if (!errors_.empty()) return {std::nullopt, std::move(errors_)};
    spec_.source_file = file_;
    return {std::move(spec_), {}};
  }

 private:
  // An error about `key`, located in the file, or on the command line if --set gave the value.
  void error(const std::string& key, SourcePos pos, std::string reason) {
    if (from_set_.count(key))
      errors_.push_back({kSetFile, 0, 0, key, std::move(reason)});
    else
      errors_.push_back({file_, pos.line, pos.column, key, std::move(reason)});
  }

  // The table an override of `p` goes into, created as needed; nullptr (with an error) when the
  // file already holds something other than a table on the way.
  toml::table* sectionFor(toml::table& doc, const ParamInfo& p) {
    toml::table* current = &doc;
    std::string walked;
    for (const std::string& part : splitDots(p.section())) {
      walked += (walked.empty() ? "" : ".") + part;
      if (!current->contains(part)) current->insert(part, toml::table{});
      current = current->get(part)->as_table();
      if (!current) {
        errors_.push_back(
            {kSetFile, 0, 0, p.key, "cannot set it: '" + walked + "' in the scene is not a table"});
        return nullptr;
      }
    }
    return current;
  }

  // The table of element `index` of p's array, which the file must already have; nullptr (with
  // an error naming the count) otherwise. --set changes an element, it never adds one.
  toml::table* elementFor(toml::table& doc, const ParamInfo& p, std::size_t index,
                          const std::string& key) {
    const std::string name = p.array();
    toml::node* node = doc.get(name);
    if (node && node->is_table()) {
      errors_.push_back(
          {kSetFile, 0, 0, key,
           "cannot set it: '" + name + "' in the scene is a table, not [[" + name + "]] blocks"});
      return nullptr;
    }
    toml::array* array = node ? node->as_array() : nullptr;
    const std::size_t count = array ? array->size() : 0;
    if (node && !array) {
      errors_.push_back(
          {kSetFile, 0, 0, key, "cannot set it: '" + name + "' in the scene is not an array"});
      return nullptr;
    }
    if (index >= count) {
      const std::string has =
          count == 0
              ? "the scene has no [[" + name + "]] blocks"
              : "the scene has " + std::to_string(count) + " [[" + name + "]] block" +
                    (count == 1 ? "" : "s") + " (" + name + "[0]" +
                    (count == 1 ? "" : " to " + name + "[" + std::to_string(count - 1) + "]") + ")";
      errors_.push_back({kSetFile, 0, 0, key,
                         "no element " + std::to_string(index) + ": " + has +
                             "; --set changes an element, it does not add one"});
      return nullptr;
    }
    toml::table* element = (*array)[index].as_table();
    if (!element)
      errors_.push_back({kSetFile, 0, 0, key,
                         "cannot set it: " + name + "[" + std::to_string(index) +
                             "] in the scene is not a table"});
    return element;
  }

  // Store one override value under `name`: TOML when it parses as exactly one value, else a plain
  // string. `key` is the full path ("cells[0].radius") the value is now attributed to.
  void setOverride(toml::table& section, const std::string& name, const std::string& key,
                   const std::string& value) {
    // A value nested too deep for the parser (tomlNestingProblem) is taken as the string it
    // spells, and refused by its key's type.
    const std::string text = "v = " + value;
    if (!tomlNestingProblem(text)) {
      try {
        toml::table parsed = toml::parse(std::string_view(text), std::string_view(kSetFile));
        if (parsed.size() == 1 && parsed.contains("v")) {
          section.insert_or_assign(name, std::move(*parsed.get("v")));
          from_set_.insert(key);
          return;
        }
      } catch (const toml::parse_error&) {
        // Not TOML: a bare word such as wall is taken as the string it spells.
      }
    }
    section.insert_or_assign(name, value);
    from_set_.insert(key);
  }

  // [[cells]] blocks: size the array, then read each element's keys with the usual rules; a
  // [cells] table or a value is a mistake worth its own message.
  void readArray(const SceneArray& array, const toml::node& node, SourcePos key_pos) {
    const std::string& name = array.name;
    const toml::array* elements = node.as_array();
    const bool all_tables =
        elements && std::all_of(elements->begin(), elements->end(),
                                [](const toml::node& n) { return n.is_table(); });
    if (!all_tables) {
      const SourcePos at = node.source().begin.line > 0 ? toPos(node.source()) : key_pos;
      std::string got = typeName(node);
      if (elements)
        for (const toml::node& n : *elements)
          if (!n.is_table()) {
            got = "an array containing " + withArticle(typeName(n));
            break;
          }
      error(name, at,
            "expected [[" + name + "]] blocks (an array of tables), got " +
                (node.is_table() ? "a table [" + name + "]; write [[" + name + "]], not [" + name +
                                       "], once per element"
                                 : got));
      return;
    }
    if (elements->source().begin.line > 0) spec_.positions[name] = toPos(elements->source());
    array.resize(spec_, elements->size());
    for (std::size_t i = 0; i < elements->size(); ++i) {
      const toml::table& element = *(*elements)[i].as_table();
      const std::string prefix = name + "[" + std::to_string(i) + "]";
      const SourcePos header = toPos(element.source());
      if (header.line > 0) spec_.positions[prefix] = header;
      for (auto&& [k, value] : element) {
        const std::string key(k.str());
        const bool bare = isBareKey(key);
        const std::string path = prefix + "." + (bare ? key : "\"" + key + "\"");
        const SourcePos pos = toPos(k.source());
        if (const ParamInfo* p = bare ? findSceneParam(name + "[]." + key) : nullptr) {
          readValue(*p, i, value, pos);
          continue;
        }
        const SourcePos at =
            value.is_table() && value.source().begin.line > 0 ? toPos(value.source()) : pos;
        error(path, at, unknownReason(value.is_table() ? "unknown section" : "unknown key", path));
      }
    }
  }

  // Convert, range-check and store one value of element `element` (0 for a fixed key),
  // remembering where it was written.
  void readValue(const ParamInfo& p, std::size_t element, const toml::node& node, SourcePos pos) {
    const std::string key = p.elementKey(element);
    seen_.insert(key);
    if (!from_set_.count(key)) spec_.positions[key] = pos;
    std::string why;
    const std::optional<ParamValue> v = convert(p, node, why);
    if (!v) return error(key, pos, why);
    if (const auto bad = checkParamValue(p, *v)) return error(key, pos, *bad);
    p.set(spec_, element, *v);
  }

  // The node as a value of p's type, or nothing with `why` set. Integers are accepted as doubles.
  static std::optional<ParamValue> convert(const ParamInfo& p, const toml::node& node,
                                           std::string& why) {
    const auto number = [](const toml::node& n) -> std::optional<double> {
      if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
      if (const auto* f = n.as_floating_point()) return f->get();
      return std::nullopt;
    };
    why = "expected " + expectedText(p) + ", got " + typeName(node);
    switch (p.type) {
      case ParamType::Double:
        if (const auto x = number(node)) return ParamValue{*x};
        return std::nullopt;
      case ParamType::Int:
        if (const auto* i = node.as_integer()) return ParamValue{i->get()};
        return std::nullopt;
      case ParamType::Bool:
        if (const auto* b = node.as_boolean()) return ParamValue{b->get()};
        return std::nullopt;
      case ParamType::String:
      case ParamType::Choice:
        if (const auto* s = node.as_string()) return ParamValue{s->get()};
        return std::nullopt;
      case ParamType::Vec2: {
        const toml::array* a = node.as_array();
        if (!a) return std::nullopt;
        if (a->size() != 2) {
          why = "expected " + expectedText(p) + ", got an array of " + std::to_string(a->size()) +
                (a->size() == 1 ? " value" : " values");
          return std::nullopt;
        }
        const auto x = number((*a)[0]), y = number((*a)[1]);
        if (!x || !y) {
          why = "expected " + expectedText(p) + ", got an array containing " +
                withArticle(typeName(x ? (*a)[1] : (*a)[0]));
          return std::nullopt;
        }
        return ParamValue{Vec2(*x, *y)};
      }
    }
    return std::nullopt;
  }

  std::string file_;                // source name used in errors and as spec.source_file
  SceneSpec spec_;                  // defaults, overwritten key by key
  std::set<std::string> from_set_;  // keys whose value came from --set
  std::set<std::string> seen_;      // keys given a value, valid or not
  std::vector<SceneError> errors_;
};

}  // namespace

// Read the whole file, then parse its text.
ParseResult parseSceneFile(const std::string& path, const std::vector<std::string>& overrides) {
  std::string text, error;
  if (!readTextFile(path, kMaxTextFileBytes, text, error))
    return ParseResult{std::nullopt, {{path, 0, 0, "", "cannot read the scene file: " + error}}};
  return parseSceneString(text, path, overrides);
}

// Syntax first (one error and stop), then overrides, the walk and the required keys.
ParseResult parseSceneString(const std::string& text, const std::string& source_name,
                             const std::vector<std::string>& overrides) {
  toml::table doc;
  if (const auto deep = tomlNestingProblem(text))
    return {std::nullopt, {{source_name, deep->line, deep->column, "", deep->reason}}};
  try {
    doc = toml::parse(std::string_view(text), std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    const SourcePos at = toPos(e.source());
    return {std::nullopt, {{source_name, at.line, at.column, "", std::string(e.description())}}};
  }
  SceneReader reader(source_name);
  reader.applyOverrides(doc, overrides);
  reader.readTable(doc, "");
  reader.checkRequired(doc);
  return reader.finish();
}

}  // namespace rbcflow

// A guard in front of toml++: it parses nested tables by recursion, so a table header or dotted
// key tens of thousands of levels deep (`[a.a.a...]`, 100 KB of text) exhausts the stack. Scene
// and study keys are at most four levels deep and their lines hold a few numbers each, so a line
// with more than kMaxDotsPerLine dots outside strings and comments is refused, with its place,
// before toml++ sees the text.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace rbcflow {

constexpr std::size_t kMaxDotsPerLine = 1000;

struct TomlGuardProblem {
  int line = 0, column = 0;  // 1-based, where the line starts
  std::string reason;
};

// The first line of `text` with more than kMaxDotsPerLine dots outside strings and comments.
inline std::optional<TomlGuardProblem> tomlNestingProblem(std::string_view text) {
  enum { Plain, Basic, Literal, MultiBasic, MultiLiteral, Comment } state = Plain;
  int line = 1;
  std::size_t dots = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    auto at = [&](std::string_view s) { return text.substr(i, s.size()) == s; };
    if (c == '\n') {
      ++line;
      dots = 0;
      if (state == Comment || state == Basic || state == Literal) state = Plain;
      continue;
    }
    switch (state) {
      case Plain:
        if (c == '#') state = Comment;
        else if (at("\"\"\"")) state = MultiBasic, i += 2;
        else if (at("'''")) state = MultiLiteral, i += 2;
        else if (c == '"') state = Basic;
        else if (c == '\'') state = Literal;
        else if (c == '.' && ++dots > kMaxDotsPerLine)
          return TomlGuardProblem{line, 1, "more than " + std::to_string(kMaxDotsPerLine) +
                                               " dots on one line outside strings: a key or table "
                                               "nested that deep is not a scene's; rbcflow refuses it "
                                               "before parsing"};
        break;
      case Basic:
        if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n') ++i;  // an escaped character
        else if (c == '"') state = Plain;
        break;
      case Literal:
        if (c == '\'') state = Plain;
        break;
      case MultiBasic:
        if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n') ++i;
        else if (at("\"\"\"")) state = Plain, i += 2;
        break;
      case MultiLiteral:
        if (at("'''")) state = Plain, i += 2;
        break;
      case Comment:
        break;
    }
  }
  return std::nullopt;
}

}  // namespace rbcflow

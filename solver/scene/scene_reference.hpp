// The scene reference for the docs: a Markdown table of every scene key, generated from the
// parameter table so that the docs cannot drift from the parser. docs/scene-reference.md is this
// text (`rbcflow keys > docs/scene-reference.md`), and a test keeps the two equal.
#pragma once

#include <string>

namespace rbcflow {

// Title, a short guide, and one row per key: key, type, unit, range, default, edit, description.
std::string sceneReferenceMarkdown();

}  // namespace rbcflow

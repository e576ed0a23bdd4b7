// CI must run exactly the README's test command.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(Readme, CiRunsTheReadmeTestCommand) {
  const std::string root = RBCFLOW_SOURCE_DIR;
  const std::string readme = read(root + "/README.md"), ci = read(root + "/.ci/run");
  // The test command is the line of the README's second code block that runs ctest.
  const auto at = readme.find("ctest --test-dir");
  ASSERT_NE(at, std::string::npos);
  const auto begin = readme.rfind('\n', at) + 1, end = readme.find('\n', at);
  const std::string command = readme.substr(begin, end - begin);
  EXPECT_NE(ci.find("\n" + command + "\n"), std::string::npos) << "README: " << command;
}

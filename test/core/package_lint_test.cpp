// The package's build files against catkin's conventions: catkin_lint (Debian catkin-lint) at
// warning level 1 finds no problem in CMakeLists.txt, package.xml and the launch files (an
// exported external include path, a find_package twice, a launch file's missing exec_depend ...).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace {

TEST(PackageLint, CatkinLintFindsNoProblem) {
  // --skip-path build: a build directory inside the checkout holds a second copy of the package
  // (the workspace's links); 2>&1: catkin_lint writes its findings to stderr.
  const std::string command =
      std::string("cd '") + POINT_PUSH_SOURCE_DIR + "' && catkin_lint -W1 --skip-path build . 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  ASSERT_TRUE(pipe) << command;
  std::string out;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  const int status = pclose(pipe.release());
  ASSERT_NE(out.find("checked 1 packages"), std::string::npos)
      << "catkin_lint did not check the package:\n"
      << out;
  EXPECT_NE(out.find("found 0 problems"), std::string::npos) << out;
  EXPECT_EQ(status, 0) << out;
}

}  // namespace

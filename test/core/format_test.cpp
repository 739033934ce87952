// The sources' format: clang-format (Debian clang-format, the repository's .clang-format: Google
// style, 100 columns) would change nothing in src/, include/ and test/. `make format` applies it.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace {

std::string run(const std::string& command, int* status) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  std::string out;
  if (!pipe) return out;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  *status = pclose(pipe.release());
  return out;
}

TEST(PackageLint, ClangFormatChangesNothing) {
  // The file count guards against a find that matched nothing (a check that cannot fail).
  int status = -1;
  const std::string dir = std::string("cd '") + POINT_PUSH_SOURCE_DIR + "' && ";
  const std::string files = "find src include test -name '*.h' -o -name '*.cpp'";
  const std::string count = run(dir + files + " | wc -l", &status);
  ASSERT_EQ(status, 0);
  EXPECT_GT(std::stoi(count), 100) << "found only " << count << " sources";
  const std::string out =
      run(dir + files + " | xargs clang-format --dry-run --Werror 2>&1", &status);
  EXPECT_EQ(status, 0) << "clang-format would change these (run `make format`):\n"
                       << out.substr(0, 4000);
}

}  // namespace

// The documentation holds together: README.md stays a front page (at most 200 lines), every
// relative link in README.md and doc/*.md reaches a file of the repository (and, with #anchor, a
// heading of it), and no source, build or launch file cites a Markdown page that is not in the
// repository (a "doc/design.md, \"Section\"" citation must also name a heading that is there).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = fs::path(POINT_PUSH_SOURCE_DIR);

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Markdown without its fenced code blocks (``` ... ```) and inline code spans: links and headings
// are only outside them (a `# comment` line in a shell block is no heading).
std::vector<std::string> proseLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  bool fence = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      fence = !fence;
      continue;
    }
    if (!fence) lines.push_back(std::regex_replace(line, std::regex("`[^`]*`"), "``"));
  }
  return lines;
}

// GitHub's anchor for a heading: lower case, punctuation dropped (letters, digits, '-', '_' and
// spaces kept), spaces as '-'. Bytes >= 0x80 are kept as letters: right for "é" or "α", wrong
// for a dash like "—", which no heading here uses.
std::string slug(const std::string& heading) {
  std::string out;
  for (unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80)
      out += static_cast<char>(std::tolower(c));
    else if (c == ' ')
      out += '-';
  }
  return out;
}

// The heading texts of a Markdown file (without the #s, trimmed).
std::vector<std::string> headings(const fs::path& md) {
  std::vector<std::string> out;
  static const std::regex heading("^#{1,6} +(.*?) *$");
  for (const std::string& line : proseLines(readFile(md))) {
    std::smatch m;
    if (std::regex_match(line, m, heading)) out.push_back(m[1].str());
  }
  return out;
}

bool hasAnchor(const fs::path& md, const std::string& anchor) {
  for (const std::string& h : headings(md))
    if (slug(h) == anchor) return true;
  return false;
}

bool insideRepository(const fs::path& path) {
  const std::string root = fs::weakly_canonical(kRoot).string() + "/";
  return fs::weakly_canonical(path).string().rfind(root, 0) == 0;
}

std::vector<fs::path> docPages() {
  std::vector<fs::path> pages{kRoot / "README.md"};
  for (const auto& entry : fs::directory_iterator(kRoot / "doc"))
    if (entry.path().extension() == ".md") pages.push_back(entry.path());
  std::sort(pages.begin() + 1, pages.end());
  return pages;
}

TEST(Docs, ReadmeIsAFrontPageOfAtMost200Lines) {
  const std::string text = readFile(kRoot / "README.md");
  ASSERT_FALSE(text.empty()) << "no README.md in " << kRoot;
  const auto lines = std::count(text.begin(), text.end(), '\n');
  EXPECT_LE(lines, 200) << "README.md has " << lines
                        << " lines: move manuals and results to a page of doc/ and link it";
}

TEST(Docs, EveryRelativeLinkReachesAFileAndHeadingOfTheRepository) {
  static const std::regex link(R"(\]\(([^)\s]+)\))");
  int checked = 0;
  for (const fs::path& page : docPages()) {
    const std::string name = fs::relative(page, kRoot).string();
    for (const std::string& line : proseLines(readFile(page))) {
      for (std::sregex_iterator it(line.begin(), line.end(), link), end; it != end; ++it) {
        const std::string target = (*it)[1].str();
        if (std::regex_search(target, std::regex("^[a-z]+:"))) continue;  // http:, mailto:
        ++checked;
        const auto hash = target.find('#');
        const std::string file = target.substr(0, hash);
        const fs::path path = file.empty() ? page : page.parent_path() / file;
        if (!fs::is_regular_file(path) || !insideRepository(path)) {
          ADD_FAILURE() << name << ": link (" << target << "): no such file in the repository";
          continue;
        }
        if (hash != std::string::npos && path.extension() == ".md") {
          EXPECT_TRUE(hasAnchor(path, target.substr(hash + 1)))
              << name << ": link (" << target << "): no such heading in " << file;
        }
      }
    }
  }
  EXPECT_GT(checked, 20) << "the pages link each other; so few links means the parsing broke";
}

// Comments cite pages by their repository path ("doc/design.md, \"Interfaces\""); a page that is
// not in the repository helps no reader. Not citations: the tools' own outputs (reproduce writes
// tables.md and control_errors.md into --out), and the description of the test data that lives
// beside the repository (../shared/data/), which the tests that need it name when it is missing.
TEST(Docs, NoFileCitesAMarkdownPageThatIsNotInTheRepository) {
  const std::set<std::string> outputs{"tables.md", "control_errors.md"};
  const std::string test_data = "../shared/data/";
  static const std::regex cited(R"(([A-Za-z0-9_./-]*[A-Za-z0-9_-]\.md)\b)");
  static const std::regex section(R"re(doc/design\.md, "([^"]+)")re");
  std::vector<fs::path> files{kRoot / "CMakeLists.txt", kRoot / "Makefile", kRoot / "package.xml"};
  for (const char* dir : {"src", "include", "test", "launch", "config", "scripts", "msg", "srv"})
    if (fs::is_directory(kRoot / dir))
      for (const auto& entry : fs::recursive_directory_iterator(kRoot / dir))
        if (entry.is_regular_file()) files.push_back(entry.path());
  const std::vector<std::string> design = headings(kRoot / "doc/design.md");
  int citations = 0;
  for (const fs::path& file : files) {
    const std::string name = fs::relative(file, kRoot).string();
    std::istringstream in(readFile(file));
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      for (std::sregex_iterator it(line.begin(), line.end(), cited), end; it != end; ++it) {
        const fs::path page = (*it)[1].str();
        if (outputs.count(page.filename().string()) || page.string().rfind(test_data, 0) == 0)
          continue;
        ++citations;
        const auto inRepository = [](const fs::path& p) {
          return fs::is_regular_file(p) && insideRepository(p);
        };
        const bool found = inRepository(kRoot / page) || inRepository(file.parent_path() / page);
        EXPECT_TRUE(found) << name << ":" << number << " cites " << page.string()
                           << ", which is not in the repository";
      }
      for (std::sregex_iterator it(line.begin(), line.end(), section), end; it != end; ++it) {
        const std::string heading = (*it)[1].str();
        EXPECT_TRUE(std::find(design.begin(), design.end(), heading) != design.end())
            << name << ":" << number << " cites doc/design.md, \"" << heading
            << "\", which has no such heading";
      }
    }
  }
  EXPECT_GT(citations, 5) << "the code cites doc/design.md; so few citations means the scan broke";
}

}  // namespace

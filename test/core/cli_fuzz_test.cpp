// A seeded fuzz suite of the point_push tool: corrupted and random feedback tables, body files and
// bags through the real CLI (table-info, push, steady, simulate, track). Every run must end by
// itself with exit code 0, 1 or 2 (never a signal: no abort, no SIGFPE, no SIGSEGV), within 10 s
// of wall time, under a 2 GiB address-space limit (bounded memory). Each failure names the seed,
// the command and the input file, kept under the test's temporary directory for reproduction.
//
// Seed: fixed (kSeed) so that `make test` is reproducible; POINT_PUSH_FUZZ_SEED=<n> runs another,
// POINT_PUSH_FUZZ_CLI=<binary> runs the cases against another build of the tool.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "table_file_edit.h"

namespace fs = std::filesystem;

namespace {

constexpr unsigned kSeed = 20261218;
constexpr double kWallLimit = 10.0;                     // [s] per run
constexpr rlim_t kAddressSpaceLimit = rlim_t{2} << 30;  // [bytes] per run

const std::string kSource = POINT_PUSH_SOURCE_DIR;
const std::string kBox = kSource + "/config/box.yaml";
const std::string kTable = kSource + "/config/default.table";
const std::string kBag = kSource + "/bags/sim_push.bag";

unsigned seed() {
  const char* s = std::getenv("POINT_PUSH_FUZZ_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : kSeed;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string dir() {
  static const std::string d = [] {
    const std::string p = ::testing::TempDir() + "pp_cli_fuzz_" + std::to_string(getpid()) + "/";
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string write(const std::string& name, const std::string& bytes) {
  const std::string path = dir() + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

struct Outcome {
  bool timed_out = false;
  int status = 0;
  double seconds = 0.0;
  std::string err;
};

// Runs the CLI with `args` (no shell), stdout and stderr to files, RLIMIT_AS set in the child;
// killed (SIGKILL) after kWallLimit.
Outcome runCli(const std::vector<std::string>& args) {
  const std::string out_file = dir() + "stdout.txt", err_file = dir() + "stderr.txt";
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit as{kAddressSpaceLimit, kAddressSpaceLimit}, core{0, 0};
    setrlimit(RLIMIT_AS, &as);
    setrlimit(RLIMIT_CORE, &core);
    if (!std::freopen(out_file.c_str(), "w", stdout) ||
        !std::freopen(err_file.c_str(), "w", stderr))
      _exit(120);
    std::vector<char*> argv;
    const char* other = std::getenv("POINT_PUSH_FUZZ_CLI");
    static const std::string cli = other ? other : POINT_PUSH_CLI;
    argv.push_back(const_cast<char*>(cli.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(cli.c_str(), argv.data());
    _exit(121);
  }
  Outcome o;
  for (;;) {
    const pid_t done = waitpid(pid, &o.status, WNOHANG);
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done == pid) break;
    if (o.seconds > kWallLimit) {
      kill(pid, SIGKILL);
      waitpid(pid, &o.status, 0);
      o.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  o.err = slurp(err_file);
  return o;
}

// The slowest run so far, printed at the end of each test: the margin below kWallLimit.
struct Slowest {
  double seconds = 0.0;
  std::string what;
} slowest;

// One fuzz case: the command on the input; a failure keeps the input under a name of its own.
void check(const std::string& what, const std::vector<std::string>& args,
           const std::string& input) {
  const Outcome o = runCli(args);
  if (o.seconds > slowest.seconds) slowest = {o.seconds, what + " (" + args.front() + ")"};
  std::string cmd = "point_push";
  for (const std::string& a : args) cmd += " " + a;
  const bool signalled = !o.timed_out && WIFSIGNALED(o.status);
  const int code = WIFEXITED(o.status) ? WEXITSTATUS(o.status) : -1;
  const bool ok = !o.timed_out && !signalled && (code == 0 || code == 1 || code == 2);
  if (!ok) {
    std::string kept = input;
    if (!input.empty() && fs::is_regular_file(input) && input.rfind(dir(), 0) == 0) {
      kept = input + ".failed";
      fs::copy_file(input, kept, fs::copy_options::overwrite_existing);
    }
    ADD_FAILURE() << "seed " << seed() << ", case " << what << ": "
                  << (o.timed_out ? "killed after " + std::to_string(kWallLimit) + " s"
                      : signalled ? std::string("signal ") + std::to_string(WTERMSIG(o.status)) +
                                        " (" + strsignal(WTERMSIG(o.status)) + ")"
                                  : "exit code " + std::to_string(code))
                  << "\n  command: " << cmd << "\n  input kept: " << kept
                  << "\n  stderr: " << o.err.substr(0, 400);
  }
  // A refusal is one line on stderr.
  if (ok && code == 2) {
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << what << ": " << cmd << "\n"
                                                               << o.err;
  }
}

// Removes the generated inputs (the failed ones were kept as *.failed by check()).
void removeInputs(const std::vector<std::string>& files) {
  for (const std::string& f : files)
    if (f.rfind(dir(), 0) == 0 && fs::is_regular_file(f)) fs::remove(f);
  std::cout << "seed " << seed() << ": " << files.size() << " inputs; slowest run "
            << slowest.seconds << " s: " << slowest.what << "\n";
  slowest = {};
}

// Mutations of a file's bytes.
std::string flipBytes(std::string s, std::mt19937& rng, int count) {
  if (s.empty()) return s;
  std::uniform_int_distribution<size_t> at(0, s.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < count; ++i) s[at(rng)] = static_cast<char>(byte(rng));
  return s;
}

std::string truncated(const std::string& s, std::mt19937& rng) {
  return s.substr(0, std::uniform_int_distribution<size_t>(0, s.size())(rng));
}

std::string garbage(std::mt19937& rng, size_t n) {
  std::string s(n, '\0');
  std::uniform_int_distribution<int> byte(0, 255);
  for (char& c : s) c = static_cast<char>(byte(rng));
  return s;
}

// A number a hostile file might hold: edge values, huge and tiny magnitudes, signs, non-numbers.
std::string hostileNumber(std::mt19937& rng) {
  static const char* edges[] = {"0",
                                "-0",
                                "-1",
                                "1",
                                "1e300",
                                "-1e300",
                                "1e-300",
                                "1e308",
                                "-1e308",
                                "nan",
                                ".nan",
                                "inf",
                                "-inf",
                                ".inf",
                                "1e400",
                                "x",
                                "",
                                "0x10",
                                "1e",
                                "4.9e-324",
                                "2147483648",
                                "-2147483649",
                                "99999999999999999999"};
  if (std::uniform_int_distribution<int>(0, 1)(rng) == 0)
    return edges[std::uniform_int_distribution<size_t>(0, sizeof edges / sizeof *edges - 1)(rng)];
  const double mag = std::pow(10.0, std::uniform_real_distribution<double>(-12.0, 12.0)(rng));
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g",
                std::uniform_int_distribution<int>(0, 1)(rng) ? mag : -mag);
  return buf;
}

// The numeric tokens of a YAML text (start, length), to replace one.
std::vector<std::pair<size_t, size_t>> numberTokens(const std::string& text) {
  std::vector<std::pair<size_t, size_t>> out;
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '#') comment = true;
    if (text[i] == '\n') comment = false;
    if (comment) continue;
    const bool starts = (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '-') &&
                        (i == 0 || std::strchr(" [{:,", text[i - 1]));
    if (!starts) continue;
    size_t j = i + 1;
    while (j < text.size() &&
           (std::isalnum(static_cast<unsigned char>(text[j])) || std::strchr(".-+", text[j])))
      ++j;
    out.push_back({i, j - i});
    i = j;
  }
  return out;
}

}  // namespace

// Tables: byte flips and truncations (refused by the checksum), and content with a recomputed
// checksum: hostile numbers in header fields and samples. Each through table-info and push.
TEST(CliFuzz, Tables) {
  std::mt19937 rng(seed());
  const std::string table = slurp(kTable);
  ASSERT_GT(table.size(), 1000u) << kTable;
  const char* fields[] = {"speed",        "max_angle",   "segments", "plans_solved",
                          "plans_failed", "theta_scale", "samples"};
  std::vector<std::pair<std::string, std::string>> cases;  // name, content
  for (int i = 0; i < 6; ++i) cases.push_back({"flip", flipBytes(table, rng, 1 + i)});
  for (int i = 0; i < 3; ++i) cases.push_back({"truncated", truncated(table, rng)});
  cases.push_back({"garbage", garbage(rng, 4096)});
  cases.push_back({"header only", table.substr(0, table.find("samples"))});
  for (int i = 0; i < 24; ++i) {
    const char* f =
        fields[std::uniform_int_distribution<size_t>(0, sizeof fields / sizeof *fields - 1)(rng)];
    cases.push_back(
        {std::string("field ") + f, table_file_edit::withField(table, f, hostileNumber(rng))});
  }
  for (int i = 0; i < 14; ++i) {
    const long index = std::uniform_int_distribution<long>(0, 10000)(rng);
    std::string line;
    for (int k = 0; k < 4; ++k) {
      const bool hostile = std::uniform_int_distribution<int>(0, 2)(rng) == 0;
      line += (k ? " " : "") + (hostile ? hostileNumber(rng) : std::string("0.1"));
    }
    cases.push_back(
        {"sample " + std::to_string(index), table_file_edit::withSample(table, index, line)});
  }
  std::vector<std::string> files;
  for (size_t i = 0; i < cases.size(); ++i)
    files.push_back(write("table_" + std::to_string(i) + ".table", cases[i].second));
  files.push_back("/dev/zero");
  files.push_back(dir());
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string what = i < cases.size() ? cases[i].first : files[i];
    check("table " + what, {"table-info", files[i]}, files[i]);
    check("table " + what,
          {"push", "--table", files[i], "--body", kBox, "--start", "-0.8,0.2,0.3", "--max-time",
           "15", "--out", dir() + "push.csv"},
          files[i]);
  }
  removeInputs(files);
}

// Body files: a hostile number in place of one of box.yaml's, duplicate keys, a second document,
// byte flips, truncation, garbage, /dev/zero and a directory. Each through steady and simulate.
TEST(CliFuzz, BodyFiles) {
  std::mt19937 rng(seed() + 1);
  const std::string box = slurp(kBox);
  const auto tokens = numberTokens(box);
  ASSERT_GE(tokens.size(), 15u) << "config/box.yaml's numbers";
  std::vector<std::pair<std::string, std::string>> cases;
  for (int i = 0; i < 40; ++i) {
    std::string text = box;
    const int edits = std::uniform_int_distribution<int>(1, 3)(rng);
    std::string what = "numbers";
    std::vector<size_t> picks;
    for (int e = 0; e < edits; ++e)
      picks.push_back(std::uniform_int_distribution<size_t>(0, tokens.size() - 1)(rng));
    std::sort(picks.rbegin(), picks.rend());  // from the back: earlier offsets stay valid
    picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
    for (size_t p : picks) {
      const std::string v = hostileNumber(rng);
      what += " " + text.substr(tokens[p].first, tokens[p].second) + "->" + v;
      text.replace(tokens[p].first, tokens[p].second, v);
    }
    cases.push_back({what, text});
  }
  cases.push_back({"duplicate key", box + "inertia: 0.5\n"});
  cases.push_back({"second document", box + "---\n" + box});
  cases.push_back(
      {"deep nesting", "mass: " + std::string(5000, '[') + std::string(5000, ']') + "\n"});
  for (int i = 0; i < 8; ++i) cases.push_back({"flip", flipBytes(box, rng, 1 + 2 * i)});
  for (int i = 0; i < 3; ++i) cases.push_back({"truncated", truncated(box, rng)});
  cases.push_back({"garbage", garbage(rng, 2048)});
  std::vector<std::string> files;
  for (size_t i = 0; i < cases.size(); ++i)
    files.push_back(write("body_" + std::to_string(i) + ".yaml", cases[i].second));
  files.push_back("/dev/zero");
  files.push_back(dir());
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string what = "body " + (i < cases.size() ? cases[i].first : files[i]);
    check(what, {"steady", "--body", files[i], "--speed", "0.1", "--angle", "0.3"}, files[i]);
    check(what,
          {"simulate", "--body", files[i], "--speed", "0.1", "--angle", "0.3", "--duration", "2",
           "--out", dir() + "sim.csv"},
          files[i]);
  }
  removeInputs(files);
}

// Bags: bytes replaced where rosbag and ros::serialization read structure while iterating (a
// scan's ranges count, chunk headers, message record headers), in the bag header and the index
// at the end (read at open), anywhere; truncations and garbage; through track.
TEST(CliFuzz, Bags) {
  std::mt19937 rng(seed() + 2);
  const std::string bag = slurp(kBag);
  ASSERT_GT(bag.size(), 100000u) << kBag;
  const auto offsets = [&](const std::string& word) {
    std::vector<size_t> out;
    for (size_t at = bag.find(word); at != std::string::npos && out.size() < 2000;
         at = bag.find(word, at + 1))
      out.push_back(at);
    return out;
  };
  // "laser" is the scans' frame_id: 7 floats (angle_min .. range_max) follow, then the ranges
  // count.
  const std::vector<size_t> scans = offsets("laser"), chunks = offsets("compression="),
                            records = offsets("conn=");
  ASSERT_FALSE(scans.empty() || chunks.empty() || records.empty());
  const auto pick = [&](const std::vector<size_t>& v) {
    return v[std::uniform_int_distribution<size_t>(0, v.size() - 1)(rng)];
  };
  const auto replaced = [&](size_t at, int count) {
    std::string b = bag;
    for (int k = 0; k < count && at + k < b.size(); ++k)
      b[at + k] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    return b;
  };
  std::vector<std::pair<std::string, std::string>> cases;
  for (int i = 0; i < 12; ++i) {
    const size_t at = pick(scans) + 5 + 28 + std::uniform_int_distribution<size_t>(0, 3)(rng);
    cases.push_back({"ranges count byte " + std::to_string(at), replaced(at, 1)});
  }
  for (int i = 0; i < 10; ++i) {
    const size_t at = pick(chunks) - 40 + std::uniform_int_distribution<size_t>(0, 80)(rng);
    cases.push_back({"chunk header bytes " + std::to_string(at), replaced(at, 2)});
  }
  for (int i = 0; i < 10; ++i) {
    const size_t at = pick(records) - 16 + std::uniform_int_distribution<size_t>(0, 40)(rng);
    cases.push_back({"record header bytes " + std::to_string(at), replaced(at, 2)});
  }
  for (int i = 0; i < 8; ++i) {
    const bool head = i % 2 == 0;
    const size_t at = head ? std::uniform_int_distribution<size_t>(0, 4095)(rng)
                           : bag.size() - 1 - std::uniform_int_distribution<size_t>(0, 8191)(rng);
    cases.push_back(
        {std::string(head ? "header" : "index") + " byte " + std::to_string(at), replaced(at, 1)});
  }
  for (int i = 0; i < 3; ++i) cases.push_back({"flips", flipBytes(bag, rng, 50)});
  for (int i = 0; i < 3; ++i) cases.push_back({"truncated", truncated(bag, rng)});
  cases.push_back({"garbage", "#ROSBAG V2.0\n" + garbage(rng, 8192)});
  std::vector<std::string> files;
  for (size_t i = 0; i < cases.size(); ++i)
    files.push_back(write("bag_" + std::to_string(i) + ".bag", cases[i].second));
  files.push_back("/dev/zero");
  files.push_back(dir());
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string what = "bag " + (i < cases.size() ? cases[i].first : files[i]);
    check(what, {"track", "--bag", files[i], "--topic", "/scan", "--out", dir() + "track.csv"},
          files[i]);
  }
  removeInputs(files);
}

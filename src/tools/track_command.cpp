// point_push track: the laser box tracker (perception/box_tracker.h) run offline on a bag of
// sensor_msgs/LaserScan, without a ROS master (rosbag's C++ API reads the file directly).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <ros/exception.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>

#include "cli.h"
#include "commands.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/util/files.h"

namespace point_push {
namespace cli {
namespace {

const char* kTrackHelp =
    "usage: point_push track --bag F.bag --topic /scan --out poses.csv [--footprint L,W]\n"
    "                        [--region XMIN,XMAX,YMIN,YMAX]\n"
    "\n"
    "Runs the box tracker on every sensor_msgs/LaserScan of one topic of a bag, in bag order,\n"
    "without a ROS master, and writes poses.csv with header stamp,x,y,theta,status: the box centre\n"
    "[m, m, rad] in the scan's frame while tracking, status `none` (and empty pose) when no box is\n"
    "found. Refused scans are counted on stderr.\n"
    "\n"
    "  --bag F.bag            the bag file\n"
    "  --topic T              the LaserScan topic\n"
    "  --footprint L,W        box footprint [m] (default 0.3,0.3)\n"
    "  --region XMIN,XMAX,YMIN,YMAX  search region of the box centre in the scan frame [m]\n"
    "                         (default 0.2,3,-1.5,1.5)\n"
    "  --out poses.csv        output\n"
    "\n"
    "A corrupted bag is refused (exit code 2) with no output, also when it crashes the bag reader:\n"
    "the bag is read in a child process.\n";

// Reads the bag and writes the CSV (the child's work). Returns the exit code; throws like any
// command.
int trackBag(const std::string& bag_path, const std::string& topic, const std::string& out, const BoxTrackerParams& p) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw UsageError(bag_path + ": cannot be read as a bag (" + e.what() + ")");
  }
  BoxTracker tracker(p);
  AtomicFile f(out);
  f.stream() << "stamp,x,y,theta,status\n";
  long scans = 0, refused = 0, found = 0;
  // rosbag reads chunks and deserialises messages lazily, while iterating: a corrupted bag that
  // opened fine throws here (rosbag::BagFormatException, ros::serialization's
  // StreamOverrunException, both ros::Exception).
  try {
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    if (view.size() == 0) throw UsageError(bag_path + ": no messages on topic " + topic);
    for (const rosbag::MessageInstance& m : view) {
      const sensor_msgs::LaserScan::ConstPtr msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg) throw UsageError(bag_path + ": topic " + topic + " does not hold sensor_msgs/LaserScan");
      const Scan s = scanFromMessage(*msg);
      const TrackEstimate e = tracker.update(s);
      ++scans;
      if (!e.error.empty()) ++refused;
      f.stream().precision(10);
      f.stream() << s.stamp << ',';
      if (e.has_pose) {
        ++found;
        f.stream() << e.pose(0) << ',' << e.pose(1) << ',' << e.pose(2) << ",tracking\n";
      } else {
        f.stream() << ",,,none\n";
      }
    }
  } catch (const ros::Exception& e) {
    throw UsageError(bag_path + ": corrupted bag, refused after " + std::to_string(scans) + " scans (" + e.what() +
                     ")");
  }
  f.commit();
  std::cerr << "track: " << scans << " scans, box in " << found << ", " << refused << " refused\n";
  return 0;
}

// One line for stderr, whatever the message holds.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}


}  // namespace

int runTrack(const std::vector<std::string>& args) {
  const Options o(args, {{"bag", true}, {"topic", true}, {"footprint", true}, {"region", true}, {"out", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kTrackHelp;
    return 0;
  }
  const std::string bag_path = o.text("bag"), topic = o.text("topic"), out = o.text("out");
  BoxTrackerParams p;
  if (const auto f = o.optionalList("footprint", 2)) p.length = (*f)(0), p.width = (*f)(1);
  if (const auto r = o.optionalList("region", 4))
    p.search_x_min = (*r)(0), p.search_x_max = (*r)(1), p.search_y_min = (*r)(2), p.search_y_max = (*r)(3);
  if (const std::string bad = p.validate(); !bad.empty()) throw UsageError("tracker parameters: " + bad);
  try {
    // A bag may be large, but it must be a file: rosbag would read a device forever.
    checkInputFile(bag_path, std::numeric_limits<std::size_t>::max());
  } catch (const FileError& e) {
    throw UsageError(e.what());
  }

  // rosbag trusts the file: some corruptions crash it where no exception can be caught (a
  // segfault on a damaged chunk header, a failed assertion on a huge record length). So the bag
  // is read in a child process whose stderr comes through a pipe: its messages are passed on
  // when it exits, and a child stopped by a signal is reported as a corrupted bag, in one line.
  // (Threads: none yet, rosbag has not been touched in this process.)
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) throw UsageError(std::string("cannot create a pipe: ") + std::strerror(errno));
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) throw UsageError(std::string("cannot start the bag reader: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(pipe_fd[0]);
    ::dup2(pipe_fd[1], STDERR_FILENO);
    ::close(pipe_fd[1]);
    int code = 2;
    try {
      code = trackBag(bag_path, topic, out, p);
    } catch (const std::bad_alloc&) {
      std::cerr << "point_push track: " << bag_path << ": corrupted bag (out of memory reading it)\n";
    } catch (const std::exception& e) {
      std::cerr << "point_push track: " << oneLine(e.what()) << "\n";
    }
    std::cout.flush();
    std::cerr.flush();
    ::_exit(code);
  }
  ::close(pipe_fd[1]);
  std::string messages;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (messages.size() < 65536) messages.append(buf, static_cast<size_t>(n));  // bounded, drained
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) {
    // On a refusal only our own line: rosbag logs its parse errors too (console_bridge, two lines
    // each), and our message already carries the exception's text.
    const int code = WEXITSTATUS(status);
    const size_t ours = messages.rfind("point_push track: ");
    std::cerr << (code != 0 && ours != std::string::npos ? messages.substr(ours) : messages);
    return code;
  }
  std::remove((out + ".partial").c_str());  // the child's AtomicFile did not get to clean up
  const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  throw UsageError(bag_path + ": corrupted bag: the bag reader crashed (" + (sig ? strsignal(sig) : "unknown") +
                   "); no output written");
}

}  // namespace cli
}  // namespace point_push

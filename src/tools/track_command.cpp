// point_push track: the laser box tracker (perception/box_tracker.h) run offline on a bag of
// sensor_msgs/LaserScan, without a ROS master (rosbag's C++ API reads the file directly).
#include <geometry_msgs/TransformStamped.h>
#include <ros/exception.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <signal.h>
#include <sys/wait.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>

#include "bag_tf.h"
#include "cli.h"
#include "commands.h"
#include "point_push/perception/box_tracker.h"
#include "point_push/util/files.h"

namespace point_push {
namespace cli {
namespace {

const char* kTrackHelp =
    "usage: point_push track --bag F.bag --topic /scan --out poses.csv [--footprint L,W]\n"
    "                        [--region XMIN,XMAX,YMIN,YMAX] [--corner-radius R]\n"
    "                        [--size-tolerance DL,DW] [--frame F] [--odom F]\n"
    "                        [--mount P:X,Y,YAW]\n"
    "\n"
    "Runs the box tracker on every sensor_msgs/LaserScan of one topic of a bag, in bag order,\n"
    "without a ROS master, and writes poses.csv with header stamp,x,y,theta,status,length,width:\n"
    "the scan's stamp (sec.nsec, exact), the box centre [m, m, rad] in the scan's frame and the\n"
    "track's size [m] while tracking, status `none` (and empty pose) when no box is found.\n"
    "Refused scans are counted on stderr.\n"
    "\n"
    "  --bag F.bag            the bag file\n"
    "  --topic T              the LaserScan topic\n"
    "  --footprint L,W        box footprint [m] (default 0.3,0.3)\n"
    "  --corner-radius R      radius of the footprint's rounded corners [m] (default 0: sharp)\n"
    "  --size-tolerance DL,DW the true size is within the footprint +- DL, DW [m]: the track\n"
    "                         estimates it (default 0,0: the footprint is exact)\n"
    "  --region XMIN,XMAX,YMIN,YMAX  search region of the box centre in the scan frame [m]\n"
    "                         (default 0.2,3,-1.5,1.5)\n"
    "  --frame F              write the poses in frame F (x, y, theta of the box in F) through\n"
    "                         the bag's /tf and /tf_static at each scan's stamp; a scan without\n"
    "                         that transform gets status `no_transform` (counted on stderr)\n"
    "  --odom F               the fixed frame of the laser's own motion (the node's fixed_frame,\n"
    "                         default: --frame's): for scans whose beams are not simultaneous\n"
    "                         (time_increment > 0) the tracker gets the laser's motion between\n"
    "                         scans from the bag's tf, as the node does, and its tracks follow\n"
    "                         the box's own motion; the poses stay in the scan's frame unless\n"
    "                         --frame is given\n"
    "  --mount P:X,Y,YAW      the scan's frame is at x, y [m], yaw [rad] in frame P (a static\n"
    "                         transform, for a bag whose tf lacks the laser's mount)\n"
    "  --out poses.csv        output\n"
    "\n"
    "A corrupted bag is refused (exit code 2) with no output, also when it crashes the bag "
    "reader:\n"
    "the bag is read in a child process.\n";

// Reads the bag and writes the CSV (the child's work). Returns the exit code; throws like any
// command. `frame`: "" for the scan's own frame, else the fixed frame the poses are written in.
struct Mount {
  std::string parent;
  double x = 0.0, y = 0.0, yaw = 0.0;
};

int trackBag(const std::string& bag_path, const std::string& topic, const std::string& out,
             const BoxTrackerParams& p, const std::string& frame, const std::string& odom,
             const std::optional<Mount>& mount) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw UsageError(bag_path + ": cannot be read as a bag (" + e.what() + ")");
  }
  BoxTracker tracker(p);
  long scans = 0, refused = 0, found = 0, no_transform = 0;
  double last_stamp = 0.0;
  // rosbag reads chunks and deserialises messages lazily, while iterating: a corrupted bag that
  // opened fine throws here (rosbag::BagFormatException, ros::serialization's
  // StreamOverrunException, both ros::Exception).
  try {
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    if (view.size() == 0) throw UsageError(bag_path + ": no messages on topic " + topic);
    // --frame: the bag's whole tf history, so a scan finds its transform wherever it lies.
    const std::unique_ptr<tf2::BufferCore> tf_history =
        !frame.empty() || !odom.empty()
            ? bagTransforms(bag, view, bag_path,
                            "--" + (frame.empty() ? "odom " + odom : "frame " + frame))
            : std::make_unique<tf2::BufferCore>();
    tf2::BufferCore& tf = *tf_history;
    AtomicFile f(out);
    f.stream() << "stamp,x,y,theta,status,length,width\n";
    bool mounted = false;
    // The laser in F at a stamp: x, y, yaw, and whether it is upright (an upside-down laser
    // counts theta clockwise); nullopt without a transform.
    struct Placed {
      Eigen::Vector3d pose;
      bool upright;
    };
    auto laserIn = [&](const std::string& laser, const ros::Time& stamp) -> std::optional<Placed> {
      try {
        const auto t = tf.lookupTransform(odom, laser, stamp).transform;
        const auto& q = t.rotation;
        const double xx = 1 - 2 * (q.y * q.y + q.z * q.z), yx = 2 * (q.x * q.y + q.w * q.z);
        return Placed{Eigen::Vector3d(t.translation.x, t.translation.y, std::atan2(yx, xx)),
                      1 - 2 * (q.x * q.x + q.y * q.y) >= 0.0};
      } catch (const tf2::TransformException&) {
        return std::nullopt;
      }
    };
    std::optional<Placed> last_laser;
    for (const rosbag::MessageInstance& m : view) {
      const sensor_msgs::LaserScan::ConstPtr msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg)
        throw UsageError(bag_path + ": topic " + topic + " does not hold sensor_msgs/LaserScan");
      if (mount && !mounted) {  // --mount: a static transform parent <- the scan's frame
        geometry_msgs::TransformStamped t;
        t.header.frame_id = mount->parent;
        t.child_frame_id = msg->header.frame_id;
        t.transform.translation.x = mount->x;
        t.transform.translation.y = mount->y;
        t.transform.rotation.z = std::sin(0.5 * mount->yaw);
        t.transform.rotation.w = std::cos(0.5 * mount->yaw);
        tf.setTransform(t, "--mount", true);
        mounted = true;
      }
      Scan s = scanFromMessage(*msg);
      // A swept scan: the laser's motion since the last one, from tf (Scan::sensor_motion).
      std::optional<Placed> laser;
      if (!odom.empty() && s.time_increment > 0.0) {
        laser = laserIn(msg->header.frame_id, msg->header.stamp);
        if (laser && last_laser && laser->upright && last_laser->upright && s.stamp > last_stamp) {
          s.sensor_motion = sensorMotion(last_laser->pose, laser->pose);
          s.sensor_velocity = *s.sensor_motion / (s.stamp - last_stamp);
        }
      }
      const TrackEstimate e = tracker.update(s);
      if (!odom.empty() && s.time_increment > 0.0) {
        // The motion is since the last scan the tracker took (none after a refused one).
        last_laser = e.error.empty() ? laser : std::nullopt;
        last_stamp = s.stamp;
      }
      ++scans;
      if (!e.error.empty()) ++refused;
      // The message's own sec.nsec: a double (or 10 digits) would round an epoch stamp.
      f.stream() << msg->header.stamp.sec << '.' << std::setw(9) << std::setfill('0')
                 << msg->header.stamp.nsec << std::setfill(' ') << ',';
      f.stream().precision(10);
      Eigen::Vector3d pose = e.pose;
      bool placed = true;
      if (e.has_pose && !frame.empty()) {
        try {
          const auto t =
              tf.lookupTransform(frame, msg->header.frame_id, msg->header.stamp).transform;
          const auto& q = t.rotation;
          // The laser's x axis in F, and its handedness (an upside-down laser counts theta
          // clockwise).
          const double xx = 1 - 2 * (q.y * q.y + q.z * q.z), yx = 2 * (q.x * q.y + q.w * q.z);
          const double xy = 2 * (q.x * q.y - q.w * q.z), yy = 1 - 2 * (q.x * q.x + q.z * q.z);
          const double zz = 1 - 2 * (q.x * q.x + q.y * q.y);
          pose = Eigen::Vector3d(t.translation.x + xx * e.pose(0) + xy * e.pose(1),
                                 t.translation.y + yx * e.pose(0) + yy * e.pose(1),
                                 std::atan2(yx, xx) + (zz >= 0.0 ? e.pose(2) : -e.pose(2)));
        } catch (const tf2::TransformException&) {
          placed = false;
          ++no_transform;
        }
      }
      if (e.has_pose && placed) {
        ++found;
        f.stream() << pose(0) << ',' << pose(1) << ',' << pose(2) << ",tracking," << e.length << ','
                   << e.width << '\n';
      } else if (e.has_pose) {
        f.stream() << ",,,no_transform,,\n";
      } else {
        f.stream() << ",,,none,,\n";
      }
    }
    f.commit();
  } catch (const ros::Exception& e) {
    throw UsageError(bag_path + ": corrupted bag, refused after " + std::to_string(scans) +
                     " scans (" + e.what() + ")");
  }
  std::cerr << "track: " << scans << " scans, box in " << found << ", " << refused << " refused";
  if (!frame.empty()) std::cerr << ", " << no_transform << " without a transform to " << frame;
  std::cerr << "\n";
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
  const Options o(args, {{"bag", true},
                         {"topic", true},
                         {"footprint", true},
                         {"region", true},
                         {"out", true},
                         {"corner-radius", true},
                         {"size-tolerance", true},
                         {"frame", true},
                         {"odom", true},
                         {"mount", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kTrackHelp;
    return 0;
  }
  const std::string bag_path = o.text("bag"), topic = o.text("topic"), out = o.text("out");
  BoxTrackerParams p;
  if (const auto f = o.optionalList("footprint", 2)) p.length = (*f)(0), p.width = (*f)(1);
  if (const auto r = o.optionalList("region", 4))
    p.search_x_min = (*r)(0), p.search_x_max = (*r)(1), p.search_y_min = (*r)(2),
    p.search_y_max = (*r)(3);
  if (const auto r = o.optionalNumber("corner-radius")) p.corner_radius = *r;
  if (const auto t = o.optionalList("size-tolerance", 2))
    p.length_tolerance = (*t)(0), p.width_tolerance = (*t)(1);
  if (const std::string bad = p.validate(); !bad.empty())
    throw UsageError("tracker parameters: " + bad);
  try {
    // A bag may be large, but it must be a file: rosbag would read a device forever.
    checkInputFile(bag_path, std::numeric_limits<std::size_t>::max());
  } catch (const FileError& e) {
    throw UsageError(e.what());
  }

  const std::string frame = o.has("frame") ? o.text("frame") : "";
  const std::string odom = o.has("odom") ? o.text("odom") : frame;
  std::optional<Mount> mount;
  if (o.has("mount")) {
    if (odom.empty()) throw UsageError("--mount: only with --frame or --odom");
    const std::string m = o.text("mount");
    const size_t colon = m.find(':');
    Mount k;
    char* end = nullptr;
    if (colon == std::string::npos || colon == 0)
      throw UsageError("--mount: must be P:X,Y,YAW (a frame, then three numbers)");
    k.parent = m.substr(0, colon);
    const std::string nums = m.substr(colon + 1);
    double v[3];
    const char* c = nums.c_str();
    for (int i = 0; i < 3; ++i) {
      v[i] = std::strtod(c, &end);
      if (end == c || !std::isfinite(v[i]) || std::abs(v[i]) > 1000.0 ||
          (i < 2 ? *end != ',' : *end != '\0'))
        throw UsageError("--mount: must be P:X,Y,YAW (a frame, then three finite numbers)");
      c = end + 1;
    }
    k.x = v[0], k.y = v[1], k.yaw = v[2];
    mount = k;
  }
  // rosbag trusts the file: some corruptions crash it where no exception can be caught (a
  // segfault on a damaged chunk header, a failed assertion on a huge record length). So the bag
  // is read in a child process whose stderr comes through a pipe: its messages are passed on
  // when it exits, and a child stopped by a signal is reported as a corrupted bag, in one line.
  // (Threads: none yet, rosbag has not been touched in this process.)
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0)
    throw UsageError(std::string("cannot create a pipe: ") + std::strerror(errno));
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0)
    throw UsageError(std::string("cannot start the bag reader: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(pipe_fd[0]);
    ::dup2(pipe_fd[1], STDERR_FILENO);
    ::close(pipe_fd[1]);
    int code = 2;
    try {
      code = trackBag(bag_path, topic, out, p, frame, odom, mount);
    } catch (const std::bad_alloc&) {
      std::cerr << "point_push track: " << bag_path
                << ": corrupted bag (out of memory reading it)\n";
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
  throw UsageError(bag_path + ": corrupted bag: the bag reader crashed (" +
                   (sig ? strsignal(sig) : "unknown") + "); no output written");
}

}  // namespace cli
}  // namespace point_push

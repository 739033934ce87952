#include "point_push/util/files.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace point_push {
namespace {

// stat() rather than opening first: opening a FIFO without a writer would block, and a device
// would be read from.
void checkStat(const std::string& path, std::size_t max_bytes) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) throw FileError(path + ": cannot be read (no such file)");
    throw FileError(path + ": cannot be read (" + std::strerror(errno) + ")");
  }
  if (S_ISDIR(st.st_mode)) throw FileError(path + ": is a directory, not a file");
  if (!S_ISREG(st.st_mode))
    throw FileError(path + ": is not a regular file (a device, pipe or socket)");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    throw FileError(path + ": is larger than the limit of " + std::to_string(max_bytes) +
                    " bytes (" + std::to_string(static_cast<long long>(st.st_size)) + " bytes)");
}

}  // namespace

void checkInputFile(const std::string& path, std::size_t max_bytes) {
  checkStat(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot be read (" + std::strerror(errno) + ")");
}

std::string readFileBounded(const std::string& path, std::size_t max_bytes) {
  checkStat(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot be read (" + std::strerror(errno) + ")");
  // At most max_bytes + 1 bytes, whatever the file has become since stat(): one more than the
  // limit tells that it grew past it.
  std::string text;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw FileError(path + ": is larger than the limit of " + std::to_string(max_bytes) +
                      " bytes");
  }
  if (in.bad()) throw FileError(path + ": cannot be read (read error)");
  return text;
}

}  // namespace point_push

// Reading an input file whole, bounded: every configuration, table and path file the core reads
// goes through here, so that a device (/dev/zero), a directory or a huge file is refused with a
// message instead of being read until memory runs out.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include "point_push/util/error.h"

namespace point_push {

/// [bytes] The largest YAML configuration file read (body, world): 4 MiB, a thousand times the
/// largest configuration in config/; a body listing 10 000 supports explicitly is about 0.4 MiB.
constexpr std::size_t kMaxConfigFileBytes = std::size_t{4} << 20;

/// The whole content of `path`, which must be a regular file (not a directory, device, pipe or
/// socket) of at most `max_bytes` bytes. Throws FileError: "cannot be read (no such file)", "is a
/// directory, not a file", "is not a regular file", "is larger than the limit of N bytes",
/// "cannot be read (...)".
std::string readFileBounded(const std::string& path, std::size_t max_bytes);

/// The same checks without reading: throws FileError if `path` is not a readable regular file of
/// at most `max_bytes` bytes (for files another library reads, e.g. a bag).
void checkInputFile(const std::string& path, std::size_t max_bytes);

}  // namespace point_push

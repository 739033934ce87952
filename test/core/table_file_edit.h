// Editing feedback table files in tests: a field or a sample replaced, and the checksum computed
// again (FNV-1a 64 of every byte before the checksum line, as FeedbackTable::save documents), so
// that what is tested is the content check behind a valid checksum, not the checksum.
#pragma once

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace table_file_edit {

/// `body` (everything before the checksum line) with a correct checksum line appended.
inline std::string withChecksum(const std::string& body) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
  char sum[20];
  std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(h));
  return body + "checksum fnv1a64 " + sum + "\n";
}

/// The file's text without its checksum line.
inline std::string bodyOf(const std::string& text) {
  return text.substr(0, text.rfind("checksum fnv1a64 "));
}

/// `text` (a whole table file) with the header line `key ...` replaced by `key value`, checksum
/// recomputed.
inline std::string withField(const std::string& text, const std::string& key,
                             const std::string& value) {
  std::string body = bodyOf(text);
  const size_t at = body.find("\n" + key + " ");
  if (at == std::string::npos) throw std::runtime_error("no field " + key);
  const size_t end = body.find('\n', at + 1);
  body.replace(at + 1, end - at - 1, key + " " + value);
  return withChecksum(body);
}

/// `text` with sample line `index` (0-based, after the `samples` line) replaced by `line`.
inline std::string withSample(const std::string& text, long index, const std::string& line) {
  std::string body = bodyOf(text);
  size_t at = body.find("\nsamples ");
  if (at == std::string::npos) throw std::runtime_error("no samples line");
  at = body.find('\n', at + 1);  // end of the samples line
  for (long i = 0; i < index; ++i) at = body.find('\n', at + 1);
  const size_t end = body.find('\n', at + 1);
  if (at == std::string::npos || end == std::string::npos)
    throw std::runtime_error("no such sample");
  body.replace(at + 1, end - at - 1, line);
  return withChecksum(body);
}

}  // namespace table_file_edit

#pragma once
/// \file
/// Whole-file reads and the atomic write every output of gaitc goes through. An output file is either
/// complete or absent: it is written to a temporary file beside it and renamed over the target only once
/// every byte is on disk, so a failed run never leaves a partial table or CSV behind.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gait {

/// Reads a whole file. Throws InputError(path, "cannot read: <reason>") if it cannot be opened or read.
std::string read_text_file(const std::string& path);
/// Reads a whole file as bytes; same errors as read_text_file().
std::vector<std::uint8_t> read_binary_file(const std::string& path);

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk, then
/// renamed over `path`. On failure the temporary file is removed, `path` is left as it was, and
/// InputError(path, "cannot write: <reason>") is thrown.
void write_file_atomic(const std::string& path, const void* bytes, std::size_t byte_count);
inline void write_file_atomic(const std::string& path, std::string_view text) {
  write_file_atomic(path, text.data(), text.size());
}

}  // namespace gait

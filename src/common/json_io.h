#pragma once

/// @file
/// Reading JSON documents with errors that name the file, and writing files atomically.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace adb {

/// What ReadJsonFile does with an object that holds a key twice.
enum class DuplicateKeys {
  kRefuse,    // an error: JSON parsers differ on which one wins
  kLastWins,  // the last one, for files of other tools that write them (Google Benchmark's
              // --benchmark_context=date=... repeats its own "date")
};

/// Reads and parses the JSON file at `path`.
/// @throws std::exception (ConfigError) naming the file when it is missing, unreadable or
///         malformed (with the byte offset of the parse error), or when an object holds a key
///         twice and `duplicates` is kRefuse (with the key's path and both lines).
nlohmann::json ReadJsonFile(const std::filesystem::path& path,
                            DuplicateKeys duplicates = DuplicateKeys::kRefuse);

/// Reads the whole file at `path` as text.
/// @throws std::exception (ConfigError) naming the file when it is missing or unreadable.
std::string ReadTextFile(const std::filesystem::path& path);

/// Writes `contents` to `path` atomically: a temporary file in the same directory is written,
/// flushed to disk and renamed over `path`, so a reader sees either the old file or the whole
/// new one, never a partial file.
/// @throws std::exception if the file cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

/// WriteFileAtomic in pieces, for a file too large to hold in memory: Append() buffers and
/// writes to a temporary file next to `path`, Commit() flushes it to disk and renames it over
/// `path`. Destroyed without Commit(), the temporary file is removed and `path` is untouched.
class AtomicFileWriter {
 public:
  /// @throws std::exception if the temporary file cannot be created.
  explicit AtomicFileWriter(const std::filesystem::path& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  /// @throws std::exception if the file cannot be written.
  void Append(std::string_view text);
  /// @throws std::exception if the file cannot be written, flushed or renamed.
  void Commit();

 private:
  void Flush();
  std::filesystem::path path_;
  std::string tmp_;
  std::string buffer_;
  int fd_ = -1;
};

}  // namespace adb

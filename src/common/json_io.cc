#include "common/json_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/config_error.h"

namespace adb {

std::string ReadTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw ConfigError(path.string(), "", "no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path.string(), "", "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError(path.string(), "", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

namespace {

// "line L, column C" of byte `offset` of `text`
std::string LineColumn(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// A SAX pass that keeps the JSON path of the value being read (`loads[3].time`), to name the
// field of an error the DOM parser reports without one (a number that overflows a double).
class PathTracker {
 public:
  using json = nlohmann::json;
  bool null() { return Value(); }
  bool boolean(bool) { return Value(); }
  bool number_integer(json::number_integer_t) { return Value(); }
  bool number_unsigned(json::number_unsigned_t) { return Value(); }
  bool number_float(json::number_float_t, const json::string_t&) { return Value(); }
  bool string(json::string_t&) { return Value(); }
  bool binary(json::binary_t&) { return Value(); }
  bool start_object(std::size_t) {
    frames_.push_back({false, 0, ""});
    return true;
  }
  bool key(json::string_t& k) {
    frames_.back().key = k;
    return true;
  }
  bool end_object() { return End(); }
  bool start_array(std::size_t) {
    frames_.push_back({true, 0, ""});
    return true;
  }
  bool end_array() { return End(); }
  bool parse_error(std::size_t position, const std::string& token,
                   const nlohmann::detail::exception&) {
    error_end = position;
    error_token = token;
    error_path = Path();
    return false;
  }

  std::size_t error_end = 0;  // the byte after the offending token
  std::string error_token, error_path;

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  // a scalar completed: the next array element
  bool Value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool End() {
    frames_.pop_back();
    return Value();
  }
  std::string Path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.array) {
        p += "[" + std::to_string(f.index) + "]";
      } else {
        p += (p.empty() ? "" : ".") + f.key;
      }
    }
    return p;
  }
  std::vector<Frame> frames_;
};

// the line (from 1) of byte `offset` of `text`
std::size_t LineOf(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
}

// A scan of well-formed JSON text for an object that holds a key twice (which the DOM parser
// accepts, the last one winning). Throws naming the key path and both lines.
void CheckNoDuplicateKeys(const std::string& text, const std::string& file) {
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;                          // the key being read (objects)
    std::map<std::string, std::size_t> keys;  // key -> byte offset of its first use
  };
  std::vector<Frame> frames;
  auto path = [&frames]() {
    std::string p;
    for (const Frame& f : frames) {
      if (f.array) {
        p += "[" + std::to_string(f.index) + "]";
      } else {
        p += (p.empty() ? "" : ".") + f.key;
      }
    }
    return p;
  };
  bool expect_key = false;  // inside an object, before a key
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      // a string: read it raw (escapes kept) up to the closing quote
      const std::size_t begin = i;
      std::string raw;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\' && i + 1 < text.size()) raw += text[i++];
        raw += text[i];
      }
      if (expect_key && !frames.empty() && !frames.back().array) {
        // decode the key the way the parser does, so "a" and "\u0061" are the same key
        std::string key = raw;
        if (raw.find('\\') != std::string::npos) {
          try {
            key = nlohmann::json::parse("\"" + raw + "\"").get<std::string>();
          } catch (const nlohmann::json::exception&) {
          }
        }
        Frame& f = frames.back();
        f.key = key;
        const auto [it, fresh] = f.keys.emplace(key, begin);
        if (!fresh) {
          throw ConfigError(file, path(),
                            "duplicate key \"" + key + "\" (line " +
                                std::to_string(LineOf(text, it->second)) + " and line " +
                                std::to_string(LineOf(text, begin)) + ")");
        }
        expect_key = false;
      }
    } else if (c == '{') {
      frames.push_back({false, 0, "", {}});
      expect_key = true;
    } else if (c == '[') {
      frames.push_back({true, 0, "", {}});
      expect_key = false;
    } else if (c == '}' || c == ']') {
      if (!frames.empty()) frames.pop_back();
      expect_key = false;
    } else if (c == ',') {
      if (!frames.empty()) {
        if (frames.back().array) {
          ++frames.back().index;
        } else {
          expect_key = true;
        }
      }
    }
  }
}

}  // namespace

nlohmann::json ReadJsonFile(const std::filesystem::path& path, DuplicateKeys duplicates) {
  const std::string text = ReadTextFile(path);
  try {
    nlohmann::json doc = nlohmann::json::parse(text);
    if (duplicates == DuplicateKeys::kRefuse) CheckNoDuplicateKeys(text, path.string());
    return doc;
  } catch (const nlohmann::json::parse_error& e) {
    // locate the byte offset as line:column for the message
    const std::size_t offset = e.byte == 0 ? 0 : e.byte - 1;
    throw ConfigError(path.string(), "",
                      "malformed JSON at " + LineColumn(text, offset) + ": " + e.what());
  } catch (const nlohmann::json::out_of_range&) {
    // a number beyond the range of a double: find its field and place
    PathTracker tracker;
    nlohmann::json::sax_parse(text, &tracker);
    const std::size_t size = tracker.error_token.size();
    const std::size_t begin = tracker.error_end >= size ? tracker.error_end - size : 0;
    throw ConfigError(path.string(), tracker.error_path,
                      "number out of range (beyond a double's largest, 1.8e308): " +
                          tracker.error_token + " at " + LineColumn(text, begin));
  }
}

namespace {

// all of `text` to `fd`
void WriteAll(int fd, std::string_view text, const std::filesystem::path& path) {
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
    }
    written += static_cast<std::size_t>(n);
  }
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::filesystem::path& path) : path_(path) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string name = ".";
  name.append(path.filename().string()).append(".tmp.XXXXXX");
  tmp_ = (dir / name).string();
  fd_ = ::mkstemp(tmp_.data());
  if (fd_ < 0) {
    throw std::runtime_error("cannot create a temporary file next to " + path.string() + ": " +
                             std::strerror(errno));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(tmp_.c_str());
}

void AtomicFileWriter::Append(std::string_view text) {
  constexpr std::size_t kBuffer = 1 << 20;
  if (buffer_.size() + text.size() < kBuffer) {
    buffer_.append(text);
    return;
  }
  Flush();
  WriteAll(fd_, text, path_);
}

void AtomicFileWriter::Flush() {
  WriteAll(fd_, buffer_, path_);
  buffer_.clear();
}

void AtomicFileWriter::Commit() {
  // write everything, then flush to disk before the rename makes it visible
  Flush();
  ::fchmod(fd_, 0644);
  const int fd = fd_;
  fd_ = -1;
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot flush " + path_.string() + ": " + std::strerror(err));
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot rename into " + path_.string() + ": " + std::strerror(err));
  }
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents) {
  AtomicFileWriter writer(path);
  writer.Append(contents);
  writer.Commit();
}

}  // namespace adb

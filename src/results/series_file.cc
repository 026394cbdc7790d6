#include "results/series_file.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "common/config_error.h"
#include "common/json_io.h"

namespace adb::results {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// --- the tree, the integer stream and the double pool ---------------------------------------

// tags of the tree stream
constexpr char kObject = 'O', kArray = 'A', kDoubles = 'D', kIntegers = 'I', kUnsigneds = 'U',
               kDouble = 'd', kInteger = 'i', kUnsigned = 'u', kNull = 'N', kTrue = 'T',
               kFalse = 'F', kString = 'S';

void PutVarint(std::uint64_t v, std::string* out) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

std::uint64_t ZigZag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
std::int64_t UnZigZag(std::uint64_t v) {
  return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1);
}

std::uint64_t Bits(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
double FromBits(std::uint64_t u) {
  double x = 0;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

bool IsFiniteFloat(const json& v) { return v.is_number_float() && std::isfinite(v.get<double>()); }

class Encoder {
 public:
  void Node(const json& v) {
    switch (v.type()) {
      case json::value_t::object:
        tree_.push_back(kObject);
        PutVarint(v.size(), &tree_);
        for (const auto& [key, child] : v.items()) {
          PutVarint(key.size(), &tree_);
          tree_ += key;
          Node(child);
        }
        return;
      case json::value_t::array:
        Array(v);
        return;
      case json::value_t::number_float:
        if (!std::isfinite(v.get<double>())) {
          tree_.push_back(kNull);
          return;
        }
        tree_.push_back(kDouble);
        doubles_.push_back(Bits(v.get<double>()));
        return;
      case json::value_t::number_integer:
        tree_.push_back(kInteger);
        PutVarint(ZigZag(v.get<std::int64_t>()), &ints_);
        return;
      case json::value_t::number_unsigned:
        tree_.push_back(kUnsigned);
        PutVarint(v.get<std::uint64_t>(), &ints_);
        return;
      case json::value_t::boolean:
        tree_.push_back(v.get<bool>() ? kTrue : kFalse);
        return;
      case json::value_t::string: {
        const std::string& s = v.get_ref<const std::string&>();
        tree_.push_back(kString);
        PutVarint(s.size(), &tree_);
        tree_ += s;
        return;
      }
      default:  // null, and nothing else a series holds
        tree_.push_back(kNull);
        return;
    }
  }

  // tree | integers | doubles (delta-coded per column, byte-shuffled), each with its length
  std::string Raw() const {
    std::string raw;
    PutVarint(tree_.size(), &raw);
    raw += tree_;
    PutVarint(ints_.size(), &raw);
    raw += ints_;
    const std::size_t n = doubles_.size();
    PutVarint(n, &raw);
    const std::size_t at = raw.size();
    raw.resize(at + 8 * n);
    for (int b = 0; b < 8; ++b) {
      char* plane = raw.data() + at + static_cast<std::size_t>(b) * n;
      for (std::size_t i = 0; i < n; ++i) plane[i] = static_cast<char>(doubles_[i] >> (8 * b));
    }
    return raw;
  }

 private:
  // an array of one kind of number is a column: its values delta-coded
  void Array(const json& v) {
    const bool all_float = !v.empty() && std::all_of(v.begin(), v.end(), IsFiniteFloat);
    const bool all_int = !v.empty() && std::all_of(v.begin(), v.end(), [](const json& x) {
      return x.is_number_integer() && !x.is_number_unsigned();
    });
    const bool all_unsigned = !v.empty() && std::all_of(v.begin(), v.end(), [](const json& x) {
      return x.is_number_unsigned();
    });
    if (all_float) {
      tree_.push_back(kDoubles);
      PutVarint(v.size(), &tree_);
      std::uint64_t prev = 0;
      for (const json& x : v) {
        const std::uint64_t u = Bits(x.get<double>());
        doubles_.push_back(u - prev);
        prev = u;
      }
    } else if (all_int || all_unsigned) {
      tree_.push_back(all_int ? kIntegers : kUnsigneds);
      PutVarint(v.size(), &tree_);
      std::uint64_t prev = 0;
      for (const json& x : v) {
        const std::uint64_t u =
            all_int ? static_cast<std::uint64_t>(x.get<std::int64_t>()) : x.get<std::uint64_t>();
        PutVarint(ZigZag(static_cast<std::int64_t>(u - prev)), &ints_);
        prev = u;
      }
    } else {
      tree_.push_back(kArray);
      PutVarint(v.size(), &tree_);
      for (const json& x : v) Node(x);
    }
  }

  std::string tree_, ints_;
  std::vector<std::uint64_t> doubles_;
};

class Decoder {
 public:
  Decoder(const std::string& raw, std::string file) : file_(std::move(file)) {
    std::size_t at = 0;
    tree_ = Section(raw, &at);
    ints_ = Section(raw, &at);
    const std::uint64_t n = Varint(raw, &at);
    if (n > (raw.size() - at) / 8 || raw.size() - at != 8 * n) Corrupt("the double pool");
    doubles_.assign(n, 0);
    for (int b = 0; b < 8; ++b) {
      const unsigned char* plane =
          reinterpret_cast<const unsigned char*>(raw.data() + at + static_cast<std::size_t>(b) * n);
      for (std::size_t i = 0; i < n; ++i) doubles_[i] |= std::uint64_t{plane[i]} << (8 * b);
    }
  }

  json Tree() {
    json v = Node(0);
    if (t_ != tree_.size() || i_ != ints_.size() || d_ != doubles_.size()) {
      Corrupt("data left over after the tree");
    }
    return v;
  }

 private:
  [[noreturn]] void Corrupt(const std::string& where) const {
    throw ConfigError(file_, "", "corrupt series file (" + where + ")");
  }

  std::uint64_t Varint(const std::string& s, std::size_t* at) const {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (*at >= s.size()) Corrupt("a number past the end");
      const auto byte = static_cast<unsigned char>(s[(*at)++]);
      v |= std::uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80) == 0) return v;
    }
    Corrupt("a number too long");
  }

  std::string_view Section(const std::string& raw, std::size_t* at) const {
    const std::uint64_t n = Varint(raw, at);
    if (n > raw.size() - *at) Corrupt("a section past the end");
    const std::string_view s(raw.data() + *at, n);
    *at += n;
    return s;
  }

  std::uint64_t TreeVarint() {
    std::string s(tree_.substr(t_, std::min<std::size_t>(10, tree_.size() - t_)));
    std::size_t at = 0;
    const std::uint64_t v = Varint(s, &at);
    t_ += at;
    return v;
  }
  std::uint64_t IntVarint() {
    std::string s(ints_.substr(i_, std::min<std::size_t>(10, ints_.size() - i_)));
    std::size_t at = 0;
    const std::uint64_t v = Varint(s, &at);
    i_ += at;
    return v;
  }
  std::uint64_t Double() {
    if (d_ >= doubles_.size()) Corrupt("the double pool ends early");
    return doubles_[d_++];
  }
  std::uint64_t Count() {
    const std::uint64_t n = TreeVarint();
    // every element takes at least one byte of the tree or one value of a pool
    if (n > tree_.size() + ints_.size() + doubles_.size()) Corrupt("a count too large");
    return n;
  }
  std::string Text() {
    const std::uint64_t n = TreeVarint();
    if (n > tree_.size() - t_) Corrupt("a string past the end");
    std::string s(tree_.substr(t_, n));
    t_ += n;
    return s;
  }

  json Node(int depth) {
    if (depth > 64) Corrupt("nested too deep");
    if (t_ >= tree_.size()) Corrupt("the tree ends early");
    const char tag = tree_[t_++];
    switch (tag) {
      case kObject: {
        const std::uint64_t n = Count();
        json o = json::object();
        for (std::uint64_t k = 0; k < n; ++k) {
          std::string key = Text();
          o[std::move(key)] = Node(depth + 1);
        }
        return o;
      }
      case kArray: {
        const std::uint64_t n = Count();
        json::array_t a;
        a.reserve(n);
        for (std::uint64_t k = 0; k < n; ++k) a.push_back(Node(depth + 1));
        return a;
      }
      case kDoubles: {
        const std::uint64_t n = Count();
        json::array_t a;
        a.reserve(n);
        std::uint64_t prev = 0;
        for (std::uint64_t k = 0; k < n; ++k) {
          prev += Double();
          a.emplace_back(FromBits(prev));
        }
        return a;
      }
      case kIntegers:
      case kUnsigneds: {
        const std::uint64_t n = Count();
        json::array_t a;
        a.reserve(n);
        std::uint64_t prev = 0;
        for (std::uint64_t k = 0; k < n; ++k) {
          prev += static_cast<std::uint64_t>(UnZigZag(IntVarint()));
          if (tag == kIntegers) {
            a.emplace_back(static_cast<std::int64_t>(prev));
          } else {
            a.emplace_back(prev);
          }
        }
        return a;
      }
      case kDouble:
        return FromBits(Double());
      case kInteger:
        return UnZigZag(IntVarint());
      case kUnsigned:
        return IntVarint();
      case kNull:
        return nullptr;
      case kTrue:
        return true;
      case kFalse:
        return false;
      case kString:
        return Text();
      default:
        Corrupt("an unknown tag");
    }
  }

  std::string file_;
  std::string_view tree_, ints_;
  std::vector<std::uint64_t> doubles_;
  std::size_t t_ = 0, i_ = 0, d_ = 0;
};

// --- the header ------------------------------------------------------------------------------

void Put32(std::uint32_t v, char* at) {
  for (int b = 0; b < 4; ++b) at[b] = static_cast<char>(v >> (8 * b));
}
void Put64(std::uint64_t v, char* at) {
  for (int b = 0; b < 8; ++b) at[b] = static_cast<char>(v >> (8 * b));
}
std::uint32_t Get32(const char* at) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= std::uint32_t{static_cast<unsigned char>(at[b])} << (8 * b);
  return v;
}
std::uint64_t Get64(const char* at) {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= std::uint64_t{static_cast<unsigned char>(at[b])} << (8 * b);
  return v;
}

std::uint32_t Crc32(const char* data, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

std::string Hex8(std::uint32_t v) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

fs::path SeriesPath(const fs::path& cell_file, const SeriesFileRef& ref) {
  return cell_file.parent_path() / ref.name;
}

// the series file's bytes, checked against what the cell records
std::string ReadChecked(const fs::path& cell_file, const SeriesFileRef& ref) {
  const fs::path path = SeriesPath(cell_file, ref);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw ConfigError(path.string(), "", "missing: " + cell_file.string() + " names it");
  }
  std::string bytes = ReadTextFile(path);
  if (bytes.size() != ref.bytes) {
    throw ConfigError(path.string(), "",
                      std::to_string(bytes.size()) + " bytes, the cell records " +
                          std::to_string(ref.bytes) + " (truncated or replaced?)");
  }
  if (Crc32Hex(bytes) != ref.crc32) {
    throw ConfigError(path.string(), "",
                      "checksum " + Crc32Hex(bytes) + ", the cell records " + ref.crc32);
  }
  return bytes;
}

// checks the header and the payload's checksum; returns the raw size
std::uint64_t CheckHeader(const std::string& bytes, const std::string& file) {
  if (bytes.size() < kSeriesHeaderBytes) {
    throw ConfigError(file, "",
                      "not a series file: " + std::to_string(bytes.size()) +
                          " bytes, shorter than its header (truncated?)");
  }
  if (std::memcmp(bytes.data(), kSeriesMagic, sizeof kSeriesMagic) != 0) {
    throw ConfigError(file, "", "not a series file (no ADBSERIE magic)");
  }
  if (Get32(bytes.data() + 36) != Crc32(bytes.data(), 36)) {
    throw ConfigError(file, "", "corrupt series file header (checksum)");
  }
  const std::uint32_t version = Get32(bytes.data() + 8);
  if (version != kSeriesFormatVersion) {
    throw ConfigError(file, "",
                      "series format version " + std::to_string(version) +
                          " is not supported (this adaptbench reads version " +
                          std::to_string(kSeriesFormatVersion) + ")");
  }
  const std::uint32_t layout = Get32(bytes.data() + 12);
  if (layout != kSeriesLayout) {
    throw ConfigError(file, "", "series layout " + std::to_string(layout) + " is not supported");
  }
  const std::uint64_t payload = Get64(bytes.data() + 16);
  if (payload != bytes.size() - kSeriesHeaderBytes) {
    throw ConfigError(file, "",
                      "the header says " + std::to_string(payload) +
                          " payload bytes, the file has " +
                          std::to_string(bytes.size() - kSeriesHeaderBytes) + " (truncated?)");
  }
  if (Get32(bytes.data() + 32) != Crc32(bytes.data() + kSeriesHeaderBytes, payload)) {
    throw ConfigError(file, "", "corrupt series file (payload checksum)");
  }
  return Get64(bytes.data() + 24);
}

}  // namespace

std::string Crc32Hex(const std::string& bytes) { return Hex8(Crc32(bytes.data(), bytes.size())); }

std::string SeriesFileName(const std::string& id) { return id + ".series"; }

std::string EncodeSeries(const json& series) {
  Encoder e;
  e.Node(series);
  const std::string raw = e.Raw();
  uLongf packed_size = compressBound(raw.size());
  std::string out(kSeriesHeaderBytes + packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data() + kSeriesHeaderBytes), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), raw.size(), 9) != Z_OK) {
    throw std::runtime_error("series: zlib could not compress");
  }
  out.resize(kSeriesHeaderBytes + packed_size);
  std::memcpy(out.data(), kSeriesMagic, sizeof kSeriesMagic);
  Put32(kSeriesFormatVersion, out.data() + 8);
  Put32(kSeriesLayout, out.data() + 12);
  Put64(packed_size, out.data() + 16);
  Put64(raw.size(), out.data() + 24);
  Put32(Crc32(out.data() + kSeriesHeaderBytes, packed_size), out.data() + 32);
  Put32(Crc32(out.data(), 36), out.data() + 36);
  return out;
}

json DecodeSeries(const std::string& bytes, const std::string& file) {
  const std::uint64_t raw_size = CheckHeader(bytes, file);
  if (raw_size > std::numeric_limits<uLongf>::max() || raw_size > (std::uint64_t{1} << 34)) {
    throw ConfigError(file, "", "corrupt series file (raw size)");
  }
  std::string raw(raw_size, '\0');
  uLongf got = raw_size;
  const int rc = uncompress(reinterpret_cast<Bytef*>(raw.data()), &got,
                            reinterpret_cast<const Bytef*>(bytes.data() + kSeriesHeaderBytes),
                            bytes.size() - kSeriesHeaderBytes);
  if (rc != Z_OK || got != raw_size) {
    throw ConfigError(file, "", "corrupt series file (the payload does not inflate)");
  }
  return Decoder(raw, file).Tree();
}

std::string WriteCellFiles(const fs::path& cells_dir, CellDocument* doc) {
  if (!doc->series_file) {
    const std::string bytes = EncodeSeries(doc->series);
    SeriesFileRef ref{SeriesFileName(doc->id), bytes.size(), Crc32Hex(bytes)};
    WriteFileAtomic(cells_dir / ref.name, bytes);
    doc->series_file = std::move(ref);
    doc->series = json::object();
  }
  std::string text = doc->ToJson().dump(1) + "\n";
  WriteFileAtomic(cells_dir / (doc->id + ".json"), text);
  return text;
}

json LoadSeries(const fs::path& cell_file, const CellDocument& doc) {
  if (!doc.series_file) return doc.series;
  const std::string bytes = ReadChecked(cell_file, *doc.series_file);
  return DecodeSeries(bytes, SeriesPath(cell_file, *doc.series_file).string());
}

void CheckSeriesFile(const fs::path& cell_file, const CellDocument& doc) {
  if (!doc.series_file) return;
  const std::string bytes = ReadChecked(cell_file, *doc.series_file);
  CheckHeader(bytes, SeriesPath(cell_file, *doc.series_file).string());
}

void CopyCellFiles(const fs::path& cell_file, const CellDocument& doc,
                   const fs::path& to_cells_dir) {
  if (doc.series_file) {
    const std::string bytes = ReadChecked(cell_file, *doc.series_file);
    CheckHeader(bytes, SeriesPath(cell_file, *doc.series_file).string());
    WriteFileAtomic(to_cells_dir / doc.series_file->name, bytes);
  }
  WriteFileAtomic(to_cells_dir / cell_file.filename(), ReadTextFile(cell_file));
}

bool SameSeries(const fs::path& file_a, const CellDocument& a, const fs::path& file_b,
                const CellDocument& b) {
  if (a.series_file && b.series_file) {
    return a.series_file->bytes == b.series_file->bytes &&
           a.series_file->crc32 == b.series_file->crc32;
  }
  return LoadSeries(file_a, a) == LoadSeries(file_b, b);
}

}  // namespace adb::results

#pragma once

/// @file
/// A cell's time series in a binary file of its own, `cells/<id>.series`, beside the cell's
/// JSON, which names it (CellDocument::series_file). The one place that writes and reads series:
/// the run writes them with WriteCellFiles, every reader (report, methods compared, history,
/// merge, resume) goes through LoadSeries, CheckSeriesFile or CopyCellFiles.
///
/// The file (all integers little-endian):
///
/// | bytes | what |
/// | --- | --- |
/// | 0–7 | magic `ADBSERIE` |
/// | 8–11 | format version (1) |
/// | 12–15 | layout (1: tree, integer columns, byte-shuffled delta-coded double columns, zlib) |
/// | 16–23 | payload bytes (compressed) |
/// | 24–31 | raw bytes (the payload inflated) |
/// | 32–35 | CRC-32 of the payload |
/// | 36–39 | CRC-32 of bytes 0–35 |
/// | 40– | payload |
///
/// The coding is lossless: LoadSeries returns the JSON value that was written, each number of
/// the same type and each double bit for bit (a non-finite double, which JSON cannot hold,
/// becomes null, as it would in JSON).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "results/document.h"

namespace adb::results {

inline constexpr char kSeriesMagic[8] = {'A', 'D', 'B', 'S', 'E', 'R', 'I', 'E'};
inline constexpr std::uint32_t kSeriesFormatVersion = 1;
inline constexpr std::uint32_t kSeriesLayout = 1;
inline constexpr std::size_t kSeriesHeaderBytes = 40;

/// The bytes of a series file holding `series` (any JSON value).
std::string EncodeSeries(const nlohmann::json& series);

/// The series a series file's bytes hold.
/// @throws ConfigError(file, "", "<what is wrong>") (exit 2): a file too short for its header,
///         another magic, version or layout, a length or checksum that does not match.
nlohmann::json DecodeSeries(const std::string& bytes, const std::string& file);

/// CRC-32 (zlib's) of `bytes`, as 8 lowercase hex digits (the form cell files record).
std::string Crc32Hex(const std::string& bytes);

/// The name of a cell's series file: "<id>.series".
std::string SeriesFileName(const std::string& id);

/// Writes the cell's files into `cells_dir`, each atomically: the series file first (when `doc`
/// has series inline: they move to `<id>.series` and doc->series_file names it), then
/// `<id>.json`. Returns the JSON text written.
/// @throws std::exception if a file cannot be written.
std::string WriteCellFiles(const std::filesystem::path& cells_dir, CellDocument* doc);

/// The series of the cell read from `cell_file`: decoded from its series file when it names one
/// (checked against the size and checksum the cell records, and the file's own header), else
/// those inline in the cell.
/// @throws ConfigError naming the series file: missing, another size or checksum than the cell
///         records, a corrupt or truncated file.
nlohmann::json LoadSeries(const std::filesystem::path& cell_file, const CellDocument& doc);

/// Checks the cell's series file without decoding it (present, the size and checksum the cell
/// records, a valid header); nothing to check for series inline.
/// @throws ConfigError naming the series file, as LoadSeries.
void CheckSeriesFile(const std::filesystem::path& cell_file, const CellDocument& doc);

/// Copies a cell's files (its JSON as written and its series file, checked first) from
/// `cell_file` into `to_cells_dir`, each atomically, the series file first.
/// @throws ConfigError for a series file that fails CheckSeriesFile; std::exception if a file
///         cannot be read or written.
void CopyCellFiles(const std::filesystem::path& cell_file, const CellDocument& doc,
                   const std::filesystem::path& to_cells_dir);

/// True when the two cells hold the same series (the recorded checksums and sizes when both
/// have series files, else the decoded series).
bool SameSeries(const std::filesystem::path& file_a, const CellDocument& a,
                const std::filesystem::path& file_b, const CellDocument& b);

}  // namespace adb::results

#pragma once
// The authors' CSV layout of one window (see docs/dataset-format.md): a header row ",0,1,...,F-1", then
// 2*R*C rows "index,v_0,...,v_{F-1}" (one column per frame, oldest first); rows 0..R*C-1 are dX and
// R*C..2*R*C-1 are dY of an R x C grid in row-major order. R = C = 30 in every file the authors wrote.
// Files ending in ".gz" are read and written gzip-compressed.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "tactile/core/field.hpp"
#include "tactile/dataset/dataset.hpp"

namespace tactile::dataset {

/// Reads one window; rows x cols is the grid the file must hold (2*rows*cols data rows). Throws IoError if
/// the file cannot be read, InvalidInput (naming file and line) on a malformed header, wrong row or column
/// count, a bad number or a non-finite value.
std::vector<Field> read_authors_csv(const std::filesystem::path& path, int rows = kFieldRows,
                                    int cols = kFieldCols);
/// Parses the text of one window (origin is used in error messages).
std::vector<Field> parse_authors_csv(const std::string& text, const std::string& origin, int rows = kFieldRows,
                                     int cols = kFieldCols);

/// Writes one window in the same layout (gzip if the name ends in ".gz"). Values are written with 9
/// significant digits, so float32 round-trips exactly. Throws InvalidInput on inconsistent frames.
void write_authors_csv(const std::filesystem::path& path, std::span<const Field> frames);
std::string format_authors_csv(std::span<const Field> frames);

/// Imports every *.csv / *.csv.gz below `root`. The label comes from the name of the file's parent folder
/// ("0".."6" or a class name, the authors' layout) or, failing that, from the file name's prefix before
/// '_' ("2_3.csv.gz" -> rolling). object = the file's path relative to root; split = Train (use
/// assign_validation_split()). Files are taken in sorted path order. Throws InvalidInput naming a file
/// whose label cannot be determined.
std::vector<Sample> import_authors_folder(const std::filesystem::path& root, float rate_hz = 30.f);

/// Exports samples as root/<class id>/<index>.csv.gz, the authors' layout. Returns the files written.
std::vector<std::filesystem::path> export_authors_folder(const std::filesystem::path& root,
                                                         std::span<const Sample> samples);

}  // namespace tactile::dataset

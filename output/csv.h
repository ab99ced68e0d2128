#pragma once
// Tidy CSV output shared by the studies and the bench.

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "output/result_file.h"

namespace quadmr {

// A tidy CSV file: header once, then rows; numbers with 17 significant digits.
// Written as a ResultFile: under a temporary name until complete, every write
// checked.  Close() commits it; so does the destructor when the scope ends normally
// (a study's writers go out of scope at its end), and it throws WriteError then if
// the commit fails.  Left by an exception, the file is discarded instead, so a study
// that fails or is interrupted leaves its files complete or absent.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter() noexcept(false);
  // Each cell is a number or a string; strings with commas, quotes or line breaks are
  // quoted.
  using Cell = std::variant<double, std::int64_t, std::string>;
  void Row(const std::vector<Cell>& cells);
  void Close() { file_.Commit(); }

 private:
  ResultFile file_;
  size_t columns_;
  int exceptions_at_start_;
  std::string line_;
};

std::string FormatNumber(double v);  // %.17g, "nan"/"inf" spelled out

}  // namespace quadmr

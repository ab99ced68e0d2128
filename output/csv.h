#pragma once
// Tidy CSV output shared by the studies and the bench.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

namespace quadmr {

// A tidy CSV file: header once, then rows; numbers with 17 significant digits.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
  // Each cell is a number or a string; strings with commas or quotes are quoted.
  using Cell = std::variant<double, std::int64_t, std::string>;
  void Row(const std::vector<Cell>& cells);
  void Flush() { out_.flush(); }

 private:
  std::ofstream out_;
  size_t columns_;
};

std::string FormatNumber(double v);  // %.17g, "nan"/"inf" spelled out

}  // namespace quadmr

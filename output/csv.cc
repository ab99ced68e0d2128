#include "output/csv.h"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace quadmr {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : out_(path), columns_(header.size()) {
  if (!out_) throw std::runtime_error("cannot write " + path.string());
  for (size_t i = 0; i < header.size(); ++i) out_ << (i ? "," : "") << header[i];
  out_ << '\n';
}

void CsvWriter::Row(const std::vector<Cell>& cells) {
  if (cells.size() != columns_)
    throw std::logic_error(fmt::format("CSV row has {} cells, header {}", cells.size(), columns_));
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) out_ << ',';
    if (const double* d = std::get_if<double>(&cells[i])) out_ << FormatNumber(*d);
    else if (const auto* n = std::get_if<std::int64_t>(&cells[i])) out_ << *n;
    else {
      const std::string& s = std::get<std::string>(cells[i]);
      if (s.find_first_of(",\"\n") == std::string::npos) {
        out_ << s;
      } else {
        out_ << '"';
        for (char c : s) out_ << (c == '"' ? "\"\"" : std::string(1, c));
        out_ << '"';
      }
    }
  }
  out_ << '\n';
}

}  // namespace quadmr

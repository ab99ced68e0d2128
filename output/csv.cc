#include "output/csv.h"

#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <stdexcept>

namespace quadmr {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", v);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : file_(path), columns_(header.size()), exceptions_at_start_(std::uncaught_exceptions()) {
  for (size_t i = 0; i < header.size(); ++i) line_ += (i ? "," : "") + header[i];
  line_ += '\n';
  file_.Write(line_);
}

CsvWriter::~CsvWriter() noexcept(false) {
  // Normal end of scope: commit (and report a failed commit).  Unwinding: the
  // ResultFile's destructor removes the incomplete file.
  if (std::uncaught_exceptions() == exceptions_at_start_) file_.Commit();
}

void CsvWriter::Row(const std::vector<Cell>& cells) {
  if (cells.size() != columns_)
    throw std::logic_error(fmt::format("CSV row has {} cells, header {}", cells.size(), columns_));
  line_.clear();
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) line_ += ',';
    if (const double* d = std::get_if<double>(&cells[i])) line_ += FormatNumber(*d);
    else if (const auto* n = std::get_if<std::int64_t>(&cells[i])) line_ += std::to_string(*n);
    else {
      const std::string& s = std::get<std::string>(cells[i]);
      if (s.find_first_of(",\"\n\r") == std::string::npos) {
        line_ += s;
      } else {
        line_ += '"';
        for (char c : s) line_ += (c == '"' ? std::string("\"\"") : std::string(1, c));
        line_ += '"';
      }
    }
  }
  line_ += '\n';
  file_.Write(line_);
}

}  // namespace quadmr

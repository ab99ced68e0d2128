#include "studies/runs/split.h"

#include <stdexcept>

namespace quadmr {

std::string EncodeRow(const std::vector<CsvWriter::Cell>& row) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& cell : row)
    std::visit([&j](const auto& v) { j.push_back(v); }, cell);
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(j);
  return std::string(bytes.begin(), bytes.end());
}

std::vector<CsvWriter::Cell> DecodeRow(const std::string& bytes) {
  std::vector<CsvWriter::Cell> row;
  for (const auto& v : nlohmann::json::from_cbor(bytes)) {
    if (v.is_number_float()) row.emplace_back(v.get<double>());
    else if (v.is_number_integer()) row.emplace_back(v.get<std::int64_t>());
    else if (v.is_string()) row.emplace_back(v.get<std::string>());
    else throw std::logic_error("DecodeRow: a cell that is neither number nor string");
  }
  return row;
}

}  // namespace quadmr

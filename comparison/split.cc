#include "comparison/split.h"

#include <stdexcept>

namespace quadmr {

namespace {

using Row = std::vector<CsvWriter::Cell>;

nlohmann::json RowJson(const Row& row) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& cell : row)
    std::visit([&j](const auto& v) { j.push_back(v); }, cell);
  return j;
}

Row RowFromJson(const nlohmann::json& j) {
  Row row;
  for (const auto& v : j) {
    if (v.is_number_float()) row.emplace_back(v.get<double>());
    else if (v.is_number_integer()) row.emplace_back(v.get<std::int64_t>());
    else if (v.is_string()) row.emplace_back(v.get<std::string>());
    else throw std::logic_error("DecodeRow: a cell that is neither number nor string");
  }
  return row;
}

std::string Cbor(const nlohmann::json& j) {
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(j);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

std::string EncodeRow(const Row& row) { return Cbor(RowJson(row)); }

Row DecodeRow(const std::string& bytes) { return RowFromJson(nlohmann::json::from_cbor(bytes)); }

std::string EncodeRows(const std::vector<Row>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& row : rows) j.push_back(RowJson(row));
  return Cbor(j);
}

std::vector<Row> DecodeRows(const std::string& bytes) {
  std::vector<Row> rows;
  for (const auto& row : nlohmann::json::from_cbor(bytes)) rows.push_back(RowFromJson(row));
  return rows;
}

}  // namespace quadmr

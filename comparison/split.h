#pragma once
// A study's side of parallel::SplitRuns (SPEC 6.4): its options with the progress
// bar, and results of one run as bytes: CBOR through nlohmann-json, which keeps every
// double bit for bit (NaN as CBOR's NaN, printed "nan" by the CSV writer whatever its
// sign) and integers as integers.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "output/csv.h"
#include "parallel/split_runs.h"
#include "output/study_common.h"

namespace quadmr {

// Runs named `what` (the study), on `threads` threads of this rank, ticking `progress`
// with this rank's share (progress shows on rank 0 only).
inline parallel::SplitOptions SplitFor(const std::string& what, Progress& progress,
                                       int threads = 1) {
  return {what, threads,
          [&progress](std::int64_t done, std::int64_t n) { progress.Tick(done, n); }};
}

// Any type with nlohmann-json's to_json / from_json.
template <class T>
std::string ToCbor(const T& value) {
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(nlohmann::json(value));
  return std::string(bytes.begin(), bytes.end());
}
template <class T>
T FromCbor(const std::string& bytes) {
  return nlohmann::json::from_cbor(bytes).get<T>();
}

// A CSV row: each cell keeps its kind (double, integer, string).
std::string EncodeRow(const std::vector<CsvWriter::Cell>& row);
std::vector<CsvWriter::Cell> DecodeRow(const std::string& bytes);
// Several rows (one run that writes a block of a file).
std::string EncodeRows(const std::vector<std::vector<CsvWriter::Cell>>& rows);
std::vector<std::vector<CsvWriter::Cell>> DecodeRows(const std::string& bytes);

}  // namespace quadmr

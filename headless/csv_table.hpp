// CSV tables the command-line tool writes and reads back (sweep jobs.csv, suite plan.csv and
// reports): RFC 4180 quoting, numbers with 17 significant digits so doubles round-trip.
#pragma once
#include <string>
#include <vector>

#include "engine/core/scene.hpp"

namespace arvo::cli {

/// An InputError with its fields filled in.
InputError inputError(const std::string& file, const std::string& pointer, const std::string& message,
                      int line = 0);

/// One field, quoted when it holds a comma, a quote or a newline.
std::string csvField(const std::string& s);
/// The fields joined by commas, with a trailing newline.
std::string csvLine(const std::vector<std::string>& fields);
/// Splits one CSV line (RFC 4180 quotes); false on an unterminated quote.
bool splitCsv(const std::string& line, std::vector<std::string>& out);
/// "a, b,,c" -> {"a", "b", "c"}: items split at `sep`, spaces around them and empty items dropped.
std::vector<std::string> splitList(const std::string& s, char sep = ',');
/// %.17g: the double reads back bit for bit.
std::string numText(double v);
/// The shortest %g text that reads back as the same double (0.1 -> "0.1").
std::string shortNumText(double v);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  ///< 1-based line of each row in the file
};

/// Reads a CSV whose header starts with `required` (else InputErrors saying it is not `what`);
/// every row must have as many fields as the header. Empty lines are skipped.
CsvTable readCsvTable(const std::string& path, const std::vector<std::string>& required,
                      const std::string& what);

}  // namespace arvo::cli

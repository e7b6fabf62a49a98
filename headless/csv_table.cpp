#include "headless/csv_table.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "engine/core/io.hpp"

namespace arvo::cli {

InputError inputError(const std::string& file, const std::string& pointer, const std::string& message,
                      int line) {
  InputError e;
  e.file = file;
  e.pointer = pointer;
  e.line = line;
  e.message = message;
  return e;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + csvField(fields[i]);
  return line + "\n";
}

bool splitCsv(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return !quoted;
}

std::vector<std::string> splitList(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find(sep, start);
    if (end == std::string::npos) end = s.size();
    const std::string item = s.substr(start, end - start);
    const auto a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
    if (a != std::string::npos) out.push_back(item.substr(a, b - a + 1));
    start = end + 1;
  }
  return out;
}

std::string numText(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string shortNumText(double v) {
  char b[64];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

CsvTable readCsvTable(const std::string& path, const std::vector<std::string>& required,
                      const std::string& what) {
  std::istringstream in(readFile(path));
  CsvTable t;
  std::string line;
  int n = 0;
  std::vector<InputError> errors;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> f;
    if (!splitCsv(line, f)) {
      errors.push_back(inputError(path, "", "unterminated quote", n));
      continue;
    }
    if (t.header.empty()) {
      if (f.size() < required.size() || !std::equal(required.begin(), required.end(), f.begin())) {
        std::string cols;
        for (const std::string& c : required) cols += (cols.empty() ? "" : ",") + c;
        throw InputErrors({inputError(path, "", "not " + what + " (header must start " + cols + ")", n)});
      }
      t.header = f;
      continue;
    }
    if (f.size() != t.header.size()) {
      errors.push_back(inputError(path, "", "expected " + std::to_string(t.header.size()) + " fields, got " +
                                                std::to_string(f.size()), n));
      continue;
    }
    t.rows.push_back(std::move(f));
    t.lines.push_back(n);
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  if (t.header.empty()) throw InputErrors({inputError(path, "", "empty file; expected " + what)});
  return t;
}

}  // namespace arvo::cli

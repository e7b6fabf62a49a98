#include "engine/data/param_file.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "engine/core/io.hpp"

namespace arvo {

namespace {

std::string pointerOf(const std::string& key) {
  // RFC 6901 escaping ('~' -> ~0, '/' -> ~1); table names never contain them but files may.
  std::string p = "/";
  for (char c : key) {
    if (c == '~') p += "~0";
    else if (c == '/') p += "~1";
    else p += c;
  }
  return p;
}

std::string rangeText(const ParamSpec& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]", s.min, s.max);
  return buf;
}

}  // namespace

void applyParamJson(const std::string& text, const std::string& file, ParamSet& params) {
  std::vector<InputError> errors;
  auto fail = [&](const std::string& pointer, const std::string& msg, int line = 0, int col = 0) {
    InputError e;
    e.file = file;
    e.pointer = pointer;
    e.line = line;
    e.column = col;
    e.message = msg;
    errors.push_back(e);
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offset -> line:column for the message.
    int line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    fail("", std::string("invalid JSON: ") + e.what(), line, col);
    throw InputErrors(std::move(errors));
  }
  if (!j.is_object()) {
    fail("", "expected a JSON object mapping parameter names to values");
    throw InputErrors(std::move(errors));
  }
  ParamSet out = params;
  const ParamTable& table = ParamTable::instance();
  for (const auto& [key, value] : j.items()) {
    if (!key.empty() && key[0] == '$') continue;  // notes
    const std::string ptr = pointerOf(key);
    const ParamSpec* spec = table.find(key);
    if (!spec) {
      fail(ptr, "unknown parameter (did you mean '" + table.nearest(key) + "'?)");
      continue;
    }
    switch (spec->kind) {
      case ParamKind::Real:
      case ParamKind::Int: {
        if (!value.is_number()) {
          fail(ptr, std::string("expected a number in ") + rangeText(*spec) + ", got " + value.dump());
          continue;
        }
        const double v = value.get<double>();
        if (spec->kind == ParamKind::Int && v != std::floor(v)) {
          fail(ptr, "expected a whole number in " + rangeText(*spec) + ", got " + value.dump());
          continue;
        }
        if (auto err = out.set(key, v)) fail(ptr, *err);
        break;
      }
      case ParamKind::Bool:
        if (!value.is_boolean()) {
          fail(ptr, "expected true or false, got " + value.dump());
          continue;
        }
        if (auto err = out.set(key, value.get<bool>() ? 1.0 : 0.0)) fail(ptr, *err);
        break;
      case ParamKind::Choice: {
        std::string choices;
        for (const auto& c : spec->choices) choices += (choices.empty() ? "" : ", ") + c;
        if (!value.is_string()) {
          fail(ptr, "expected one of: " + choices + ", got " + value.dump());
          continue;
        }
        if (auto err = out.setFromString(key, value.get<std::string>())) fail(ptr, *err);
        break;
      }
    }
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  params = out;
}

void applyParamFile(const std::string& path, ParamSet& params) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::exception& e) {
    InputError err;
    err.file = path;
    err.message = "cannot read the parameter file";
    throw InputErrors({err});
  }
  applyParamJson(text, path, params);
}

std::string paramFileJson(const ParamSet& params, const std::vector<std::string>& keys,
                          const std::string& comment) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  if (!comment.empty()) j["$comment"] = comment;
  std::vector<std::string> names = keys;
  if (names.empty())
    for (const ParamSpec& s : ParamTable::instance().all()) names.push_back(s.name);
  for (const std::string& name : names) {
    const ParamSpec* s = ParamTable::instance().find(name);
    if (!s) throw std::invalid_argument("paramFileJson: unknown parameter '" + name + "'");
    switch (s->kind) {
      case ParamKind::Real: j[name] = params.get(name); break;
      case ParamKind::Int: j[name] = params.getInt(name); break;
      case ParamKind::Bool: j[name] = params.getBool(name); break;
      case ParamKind::Choice: j[name] = params.getChoice(name); break;
    }
  }
  return j.dump(2) + "\n";
}

}  // namespace arvo

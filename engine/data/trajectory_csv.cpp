#include "engine/data/trajectory_csv.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "engine/data/gzip.hpp"
#include "engine/core/io.hpp"
#include "engine/core/scene.hpp"

namespace arvo {

namespace {
const char* kColumns[] = {"frame", "t", "id", "type", "x", "y", "heading", "speed", "steer"};
constexpr int kRequired = 9;

void appendNumber(std::string& out, double v) {
  char buf[32];
  // 17 significant digits round-trip doubles exactly (hashes and re-renders stay identical).
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}
}  // namespace

std::string trajectoryCsvHeader(bool with_behaviour) {
  std::string h;
  for (int i = 0; i < kRequired; ++i) {
    if (i) h += ',';
    h += kColumns[i];
  }
  if (with_behaviour) h += ",behaviour";
  return h;
}

std::string formatTrajectoryRow(const TrajectoryRow& r, bool with_behaviour) {
  std::string out = std::to_string(r.frame);
  out += ',';
  appendNumber(out, r.t);
  out += ',';
  out += std::to_string(r.id);
  out += ',';
  out += r.type;
  for (double v : {r.x, r.y, r.heading, r.speed, r.steer}) {
    out += ',';
    appendNumber(out, v);
  }
  if (with_behaviour) {
    out += ',';
    out += r.behaviour;
  }
  return out;
}

std::vector<TrajectoryRow> trajectoryRows(const World& world, std::int64_t frame) {
  std::vector<TrajectoryRow> rows;
  rows.reserve(world.agents().size());
  for (const Agent& a : world.agents()) {
    const AgentType& type = world.types()[a.type_index];
    const Vec2 c = footprintCentreOf(type, a.state);
    TrajectoryRow r;
    r.frame = frame;
    r.t = world.time();
    r.id = a.id;
    r.type = type.name;
    r.x = c.x;
    r.y = c.y;
    r.heading = a.state.theta;
    r.speed = a.state.v;
    r.steer = a.state.phi;
    r.behaviour = behaviourName(a.behaviour);
    rows.push_back(std::move(r));
  }
  return rows;
}

void appendTrajectoryRows(const World& world, std::int64_t frame, bool with_behaviour,
                          std::string& out) {
  for (const TrajectoryRow& r : trajectoryRows(world, frame)) {
    out += formatTrajectoryRow(r, with_behaviour);
    out += '\n';
  }
}

Scene sceneFromState(const Scene& original, const std::vector<TrajectoryRow>& rows,
                     double duration) {
  if (!(duration > 0.0)) throw std::invalid_argument("the duration must be > 0 s");
  Scene out = original;
  out.agents.clear();
  out.duration = duration;
  out.path.clear();
  for (const TrajectoryRow& r : rows) {
    const auto it = std::find_if(original.agents.begin(), original.agents.end(),
                                 [&](const AgentDef& a) { return a.id == r.id; });
    if (it == original.agents.end())
      throw std::invalid_argument("agent " + std::to_string(r.id) + " (frame " +
                                  std::to_string(r.frame) + ") is not in the scene");
    if (std::any_of(out.agents.begin(), out.agents.end(),
                    [&](const AgentDef& a) { return a.id == r.id; }))
      throw std::invalid_argument("agent " + std::to_string(r.id) + " has two rows in frame " +
                                  std::to_string(r.frame));
    AgentDef a = *it;
    a.position = {r.x, r.y};
    a.heading = r.heading;
    a.speed = r.speed;
    a.steer = r.steer;
    out.agents.push_back(a);
  }
  return out;
}

std::vector<TrajectoryRow> parseTrajectoryCsv(const std::string& text, const std::string& file) {
  std::vector<TrajectoryRow> rows;
  std::vector<InputError> errors;
  auto fail = [&](int line, const std::string& msg) {
    InputError e;
    e.file = file;
    e.line = line;
    e.message = msg;
    errors.push_back(e);
  };
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool have_header = false, with_behaviour = false;
  while (std::getline(in, line)) {
    ++lineno;
    // Spreadsheet exports start with a UTF-8 byte-order mark (the importers accept it too).
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsvLine(line);
    if (!have_header) {
      bool ok = cells.size() >= kRequired;
      for (int i = 0; ok && i < kRequired; ++i) ok = cells[i] == kColumns[i];
      if (!ok) {
        fail(lineno, "expected header '" + trajectoryCsvHeader(false) + "[,behaviour]'");
        break;
      }
      with_behaviour = cells.size() > kRequired && cells[kRequired] == "behaviour";
      have_header = true;
      continue;
    }
    const std::size_t expected = kRequired + (with_behaviour ? 1 : 0);
    if (cells.size() != expected) {
      fail(lineno, "expected " + std::to_string(expected) + " columns, found " +
                       std::to_string(cells.size()));
      if (errors.size() > 20) break;
      continue;
    }
    TrajectoryRow r;
    bool row_ok = true;
    auto number = [&](int col, double& outv) {
      const std::string& s = cells[col];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s.c_str(), &end);
      // ERANGE on underflow still yields a usable tiny value; only overflow is an error.
      const bool overflow = errno == ERANGE && std::fabs(v) > 1.0;
      if (s.empty() || end != s.c_str() + s.size() || overflow || !std::isfinite(v)) {
        fail(lineno, std::string("column '") + kColumns[col] + "': expected a finite number, got '" +
                         s + "'");
        row_ok = false;
        return;
      }
      outv = v;
    };
    auto integer = [&](int col, std::int64_t& outv) {
      const std::string& s = cells[col];
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(s.c_str(), &end, 10);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
        fail(lineno, std::string("column '") + kColumns[col] + "': expected an integer, got '" +
                         s + "'");
        row_ok = false;
        return;
      }
      outv = v;
    };
    integer(0, r.frame);
    number(1, r.t);
    integer(2, r.id);
    r.type = cells[3];
    if (r.type.empty()) {
      fail(lineno, "column 'type': expected a type name");
      row_ok = false;
    }
    number(4, r.x);
    number(5, r.y);
    if (row_ok && r.id < 0) {
      fail(lineno, "column 'id': expected an id >= 0, got '" + cells[2] + "'");
      row_ok = false;
    }
    for (int col : {4, 5}) {
      const double v = col == 4 ? r.x : r.y;
      if (row_ok && !(std::fabs(v) <= kMaxTrajectoryCoordinate)) {
        char limit[32];
        std::snprintf(limit, sizeof limit, "%g", kMaxTrajectoryCoordinate);
        fail(lineno, std::string("column '") + kColumns[col] + "': expected |" + kColumns[col] +
                         "| <= " + limit + " m, got '" + cells[col] + "'");
        row_ok = false;
      }
    }
    number(6, r.heading);
    number(7, r.speed);
    number(8, r.steer);
    if (with_behaviour) r.behaviour = cells[kRequired];
    if (row_ok) rows.push_back(std::move(r));
    if (errors.size() > 20) break;
  }
  if (!have_header && errors.empty()) fail(lineno > 0 ? lineno : 1, "empty file: expected a header");
  if (!errors.empty()) throw InputErrors(std::move(errors));
  return rows;
}

std::vector<TrajectoryRow> loadTrajectoryCsv(const std::string& path) {
  std::string text;
  try {
    text = readFile(path);
    // trajectories.csv.gz (run --compress): recognised by its magic bytes, whatever the name.
    if (isGzip(text)) text = gunzip(text, path);
  } catch (const std::exception& e) {
    InputError err;
    err.file = path;
    err.message = e.what();
    throw InputErrors({err});
  }
  return parseTrajectoryCsv(text, path);
}

}  // namespace arvo

#include "headless/diagnosis_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

#include "engine/core/statistics.hpp"

namespace arvo::cli {

namespace {

std::string fmt3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", x);
  return b;
}

struct Pooled {
  long samples = 0;
  double sum = 0.0;
  double mean() const { return samples > 0 ? sum / static_cast<double>(samples) : 0.0; }
};

}  // namespace

std::string diagnosisCsv(const std::vector<WindowResult>& results) {
  std::ostringstream out;
  out << "scenario,clip,start,frames,method,group,label,samples,mean_error_m\n";
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods)
      for (const DiagnosisCell& c : m.diagnosis)
        out << '"' << r.scenario << "\"," << r.clip << ',' << r.window.start << ','
            << r.window.frames << ',' << m.method << ',' << c.group << ',' << c.label << ','
            << c.samples << ',' << fmt3(c.mean()) << '\n';
  return out.str();
}

std::string diagnosisMarkdown(const std::vector<WindowResult>& results,
                              const std::vector<std::string>& methods) {
  // (group, label) -> method -> pooled; groups and labels in first-seen order.
  std::vector<std::string> groups;
  std::map<std::string, std::vector<std::string>> labels;
  std::map<std::pair<std::string, std::string>, std::map<std::string, Pooled>> cells;
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods)
      for (const DiagnosisCell& c : m.diagnosis) {
        if (std::find(groups.begin(), groups.end(), c.group) == groups.end()) groups.push_back(c.group);
        auto& ls = labels[c.group];
        if (std::find(ls.begin(), ls.end(), c.label) == ls.end()) ls.push_back(c.label);
        Pooled& p = cells[{c.group, c.label}][m.method];
        p.samples += c.samples;
        p.sum += c.error_sum;
      }
  for (auto& [g, ls] : labels)
    std::stable_sort(ls.begin(), ls.end(), [&g = g](const std::string& x, const std::string& y) {
      return diagnosisLabelRank(g, x) < diagnosisLabelRank(g, y);
    });
  std::ostringstream md;
  md << "# Open-loop error by situation\n\n"
     << "Mean displacement error (m) of each method's open-loop prediction, pooled over "
     << results.size() << " window(s): every frame of every agent from its first frame in the "
     << "window, labelled from the data alone (engine/eval/open_loop_diagnosis.hpp). `samples` "
     << "counts agent-frames (the same for every method).\n";
  const bool compare = std::find(methods.begin(), methods.end(), "autorvo") != methods.end() &&
                       std::find(methods.begin(), methods.end(), "cv") != methods.end();
  std::vector<std::string> losses;
  for (const std::string& g : groups) {
    md << "\n## " << g << "\n\n| " << g << " | samples |";
    for (const std::string& m : methods) md << ' ' << m << " |";
    if (compare) md << " autorvo - cv |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < methods.size() + (compare ? 1 : 0); ++i) md << "---|";
    md << '\n';
    for (const std::string& l : labels[g]) {
      const auto& by = cells[{g, l}];
      long samples = 0;
      for (const auto& [method, p] : by) samples = std::max(samples, p.samples);
      md << "| " << l << " | " << samples << " |";
      for (const std::string& m : methods) {
        const auto it = by.find(m);
        md << ' ' << (it != by.end() ? fmt3(it->second.mean()) : std::string("–")) << " |";
      }
      if (compare) {
        const auto a = by.find("autorvo"), c = by.find("cv");
        if (a != by.end() && c != by.end()) {
          const double d = a->second.mean() - c->second.mean();
          md << ' ' << (d >= 0 ? "+" : "") << fmt3(d) << " |";
          if (d > 0) losses.push_back(g + " = " + l + " (+" + fmt3(d) + " m, " +
                                      std::to_string(samples) + " samples)");
        } else {
          md << " – |";
        }
      }
      md << '\n';
    }
  }
  if (compare) {
    md << "\n## Where AutoRVO loses to cv\n\n";
    if (losses.empty()) md << "Nowhere: AutoRVO's mean error is at or below cv's in every group.\n";
    for (const std::string& l : losses) md << "- " << l << '\n';
  }
  md << entropyByType(results, methods);
  return md.str();
}

std::string entropyByType(const std::vector<WindowResult>& results,
                          const std::vector<std::string>& methods) {
  // type -> method -> pooled per-agent entropy; method -> Q's diagonal, one value per window.
  std::vector<std::string> types;
  std::map<std::string, std::map<std::string, Pooled>> by_type;
  std::map<std::string, std::vector<std::vector<double>>> q_diag;  // method -> dimension -> windows
  for (const WindowResult& r : results)
    for (const MethodScore& m : r.methods) {
      if (!m.has_entropy) continue;
      for (const AgentEntropy& a : m.per_agent) {
        if (!std::isfinite(a.entropy)) continue;  // e.g. seen in one frame: no residual
        if (std::find(types.begin(), types.end(), a.type) == types.end()) types.push_back(a.type);
        Pooled& p = by_type[a.type][m.method];
        ++p.samples;
        p.sum += a.entropy;
      }
      const std::size_t d = static_cast<std::size_t>(std::lround(std::sqrt(m.q.size())));
      if (d * d != m.q.size() || d == 0) continue;
      auto& diag = q_diag[m.method];
      diag.resize(std::max(diag.size(), d));
      for (std::size_t i = 0; i < d; ++i) diag[i].push_back(m.q[i * d + i]);
    }
  if (types.empty()) return "";
  std::ostringstream md;
  md << "\n## Entropy by agent type\n\nEach agent's own entropy (nats: 1/2 ln((2 pi e)^d det Q_j) "
     << "of its own one-frame residuals in the last EM step), averaged over the agents of a type "
     << "in all windows (agents without a finite one, e.g. seen in a single frame, left "
     << "out); lower is better.\n\n| type | agents |";
  for (const std::string& m : methods) md << ' ' << m << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) md << "---|";
  md << '\n';
  for (const std::string& t : types) {
    long agents = 0;
    for (const auto& [method, p] : by_type[t]) agents = std::max(agents, p.samples);
    md << "| " << t << " | " << agents << " |";
    for (const std::string& m : methods) {
      const auto it = by_type[t].find(m);
      md << ' ' << (it != by_type[t].end() ? fmt3(it->second.mean()) : std::string("–")) << " |";
    }
    md << '\n';
  }
  md << "\n## One-frame error variances\n\nThe diagonal of each method's estimated Q, the median "
     << "over windows (one clip's scale does not swamp the rest): position (m^2) and velocity "
     << "((m/s)^2) error of one frame's prediction.\n\n"
     << "| method | windows | x | y | vx | vy |\n|---|---|---|---|---|---|\n";
  for (const std::string& m : methods) {
    const auto it = q_diag.find(m);
    if (it == q_diag.end() || it->second.empty()) continue;
    md << "| " << m << " | " << it->second[0].size() << " |";
    for (std::size_t i = 0; i < 4; ++i) {
      char b[32];
      if (i < it->second.size() && !it->second[i].empty())
        std::snprintf(b, sizeof b, "%.3g", median(it->second[i]));
      else
        std::snprintf(b, sizeof b, "–");
      md << ' ' << b << " |";
    }
    md << '\n';
  }
  return md.str();
}

}  // namespace arvo::cli

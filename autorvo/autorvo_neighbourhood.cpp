// AutoRVO step 1 (spec 3.6): the neighbours, the safety set and what the filter needs of them
// now (docs/autorvo-method.md, "Step 1").
#include <algorithm>
#include <cmath>

#include "autorvo/autorvo_steps.hpp"
#include "engine/core/kinematics.hpp"

namespace arvo::autorvo {

namespace {

double typeRange(const AutoRvoParams& p, const AgentType& t) {
  if (t.motion == MotionModel::Pedestrian) return p.range_pedestrian;
  if (t.type_code <= 2) return p.range_bicycle;
  if (t.type_code == 3) return p.range_tricycle;
  return p.range_car;
}

// Slots of the K neighbours and of every other agent that could reach the agent within the
// horizon (filter only: safety never depends on K), with margins, buffers and f3 weights.
void gatherSlots(Decider& d, const Neighbourhood& nb) {
  const AutoRvoParams& p = d.p;
  Scratch& S = d.S;
  const AgentType& T = d.T;
  const double range = nb.range;
  const double horizon = nb.horizon;
  // Neighbours approaching the agent count from farther away: their own approach over the
  // reaction time is added to the range (head-on traffic closes at the sum of the speeds).
  const double approach_cap = p.range_approach ? p.reaction_time * d.max_speed : 0.0;
  const double my_reach = (std::abs(d.s0.v) + std::max(T.a_max, T.b_max) * d.tau) * horizon;
  const double query = std::max(range + approach_cap, my_reach + d.max_speed * horizon + 0.5);
  findNeighbours(d.snap, d.i, query, -1, range, S.found);
  // A walker keeps room to turn on the spot (part of the soft buffer).
  const double own_room = p.prediction_buffer * turnSweep(T);
  S.slots.clear();
  std::size_t agents_kept = 0;
  for (const Neighbour& n : S.found) {
    bool neighbour = true;
    if (n.kind == Neighbour::Kind::Agent) {
      const Agent& B = (*d.snap.agents)[static_cast<std::size_t>(n.index)];
      const double reach = my_reach + std::abs(B.state.v) * horizon + 0.5;
      neighbour = agents_kept < static_cast<std::size_t>(p.k_max) && n.gap <= range;
      if (!neighbour && agents_kept < static_cast<std::size_t>(p.k_max) && p.range_approach) {
        const Vec2 away = normalized(footprintCentreOf(d.snap.typeOf(B), B.state) - d.centre);
        const double closing =
            std::max(0.0, -B.state.v * dot(unitFromAngle(B.state.theta), away));
        neighbour = n.gap <= range + p.reaction_time * closing;
      }
      if (!neighbour && n.gap > reach) continue;  // can neither matter nor reach the agent
      if (neighbour) ++agents_kept;
    }
    Slot s;
    s.neighbour = neighbour;
    s.obstacle = n.kind == Neighbour::Kind::Obstacle;
    s.index = n.index;
    s.gap = n.gap;
    s.buffer_now = own_room;
    if (s.obstacle) {
      s.margin = p.margin_other;
      s.weight = 1.0;
    } else {
      const Agent& B = (*d.snap.agents)[static_cast<std::size_t>(n.index)];
      s.type = &d.snap.typeOf(B);
      s.state = B.state;
      const bool vehicles = !d.ped && s.type->motion == MotionModel::Car;
      s.margin = vehicles ? p.margin_vehicle : p.margin_other;
      double now = 0.0, at_tau = 0.0;
      predictionBuffer(*s.type, s.state, d.tau, now, at_tau);
      s.buffer_now += p.prediction_buffer * now;
      s.buffer_tau = p.prediction_buffer * at_tau;
      s.weight = 1.0 + T.type_code - s.type->type_code;
      if (p.clamp_type_weight) s.weight = std::max(0.0, s.weight);
    }
    S.slots.push_back(s);
  }
}

// Check times of the filter: the world's integration steps over tau, then every check_step up
// to H_c = max(tau, horizon).
void checkTimes(Decider& d, Neighbourhood& nb) {
  Scratch& S = d.S;
  S.times.clear();
  for (int k = 1; k <= d.n_sub; ++k) S.times.push_back(d.dt_sub * k);
  for (int j = 1;; ++j) {
    const double t = d.tau + d.p.check_step * j;
    if (t > nb.horizon + 1e-9) break;
    S.times.push_back(t);
  }
  if (S.times.back() < nb.horizon - 1e-9) S.times.push_back(nb.horizon);
  nb.nt = S.times.size();
  nb.k_tau = static_cast<std::size_t>(d.n_sub - 1);
  nb.stride = nb.nt + 1;
}

// Slot s's shape now is future_fast[s * stride] (its shape at check k will be at 1 + k). An
// agent already inside a neighbour's buffer zone is not asked to jump out of it at once, only not
// to get closer (5 mm slack): the buffer is capped at the current excess over the margin.
// Otherwise standing still is the only candidate that passes, and it passes forever.
void separationsNow(Decider& d, const Neighbourhood& nb) {
  Scratch& S = d.S;
  const std::size_t n_slots = S.slots.size();
  if (S.future_fast.size() < n_slots * nb.stride) S.future_fast.resize(n_slots * nb.stride);
  for (std::size_t k = 0; k < n_slots; ++k) {
    const Slot& sl = S.slots[k];
    if (sl.obstacle) continue;
    const std::size_t j = static_cast<std::size_t>(sl.index);
    placeFast((*d.templates)[static_cast<std::size_t>((*d.snap.agents)[j].type_index)],
              poseOf(sl.state), S.future_fast[k * nb.stride]);
  }
  placeFast(*d.my_template, poseOf(d.s0), S.me_now);
  for (std::size_t k = 0; k < n_slots; ++k) {
    Slot& sl = S.slots[k];
    const double full = sl.margin + sl.buffer_now + sl.buffer_tau;
    const FastShape& other = sl.obstacle ? (*d.ofast)[static_cast<std::size_t>(sl.index)]
                                         : S.future_fast[k * nb.stride];
    const double sep_now = sl.obstacle
                               ? fastPolygonSeparation(S.me_now, other, d.polygon(sl), full)
                               : fastSeparation(S.me_now, other, full);
    sl.buffer_cap = std::max(0.0, sep_now - sl.margin - 0.005);
    sl.sep_now = sep_now;
  }
}

}  // namespace

// The range grows with the stopping distance plus the body length.
double neighbourRange(const Decider& d) {
  return std::max(typeRange(d.p, d.T),
                  stoppingDistance(d.s0.v, d.p.reaction_time, kGravity, d.p.mu) + d.T.length());
}

Neighbourhood findNeighbourhood(Decider& d) {
  Neighbourhood nb;
  nb.range = neighbourRange(d);
  nb.horizon = std::max(d.tau, d.p.horizon);
  gatherSlots(d, nb);
  if (d.p.predict_braking) addBrakingCopies(d);
  nb.n_slots = d.S.slots.size();
  checkTimes(d, nb);
  separationsNow(d, nb);
  return nb;
}

// [choice, beyond the paper] predict_braking: every moving agent is also checked as braking
// at its type's rate (a filter-only copy of its slot), so a sample must be safe whether the
// neighbour holds its controls or brakes. The fallback ranks samples against braking
// neighbours; without this, the filter before it never considers that case.
void addBrakingCopies(Decider& d) {
  std::vector<Slot>& slots = d.S.slots;
  const std::size_t original = slots.size();
  for (std::size_t k = 0; k < original; ++k) {
    const Slot& sl = slots[k];
    if (sl.obstacle || sl.state.v == 0.0) continue;
    Slot b = sl;
    b.neighbour = false;
    b.braking = true;
    slots.push_back(b);
  }
}

}  // namespace arvo::autorvo

// Survival of a campaign flown with the controller's fault reaction
// (rotorguard-campaign --fault-reaction on|paired): per condition and
// severity bin, with the reaction and without, how many flights landed,
// crashed or were still flying at the end; the times from the fault's onset
// to the live detector's alarm, to the controller's reaction and to the
// touchdown; and what alarms cost the nominal flights (a reaction on a
// healthy vehicle, a flight lost). The plant's touchdown judgement is the
// referee: a flight survives unless it crashed (impact beyond its vehicle
// file's crash speed or tilt).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate {

// One flight, as the recording tells it.
struct SurvivalFlight {
  std::uint32_t flight = 0;
  int condition = 0;           // 0 hover .. 5 failure (the first fault's)
  int rotor = 0;
  double severity = 0;
  double onset_s = kUndefined;  // NaN: nominal
  bool hover_mission = false;   // the campaign's mission kind (tag mission=hover)
  int reaction = -1;            // 1 the controller reacted to the detector, 0 its twin without, -1 not said
  std::uint32_t twin_of = 0;    // paired: the reacting flight this one repeats without the reaction
  bool crashed = false;
  bool landed = false;          // touched down under control after the onset (nominal: after take-off)
  double end_s = kUndefined;
  double impact_speed = 0;
  double alarm_s = kUndefined;     // the first live alarm at or after the onset (nominal: any)
  double reaction_s = kUndefined;  // the first reaction at or after the onset (nominal: any)
  double touchdown_s = kUndefined; // the landing after the onset (nominal: after the first reaction)
  // The altitude given up from the onset to 1 s after the reaction (its
  // lowest point then; a landing reaction's commanded descent, 0.7 m/s,
  // included) [m]; NaN without a reaction or states.
  double altitude_lost = kUndefined;
  // Three rotors at full speed over the weight (payload included), from the
  // flight's recorded vehicle file: below about 1.2 a quad that lost a
  // rotor falls while the spin builds up whatever its controller does. NaN:
  // not recorded.
  double three_rotor_margin = kUndefined;
  bool alarm_before_onset = false;     // a live alarm before the fault began
  bool reaction_before_onset = false;  // a reaction before the fault began (a false alarm acted on)
};

struct SurvivalCell {
  std::size_t flights = 0, crashed = 0, landed = 0;
  double survival() const noexcept { return flights ? 1.0 - double(crashed) / double(flights) : kUndefined; }
};

struct TimeStats {
  std::size_t n = 0;
  double median = kUndefined, p95 = kUndefined, max = kUndefined;
};

// Bins of SurvivalFlight::three_rotor_margin: < 1.1, 1.1-1.2, 1.2-1.3, >= 1.3.
inline constexpr int kMarginBins = 4;
int margin_bin(double three_rotor_margin);  // -1 for NaN
const char* margin_bin_name(int bin);

struct SurvivalMetrics {
  bool paired = false;  // both reaction on and off flights
  // [0] without the reaction, [1] with it; by condition and severity bin
  // (severity_bin), and by condition alone.
  std::array<std::array<std::array<SurvivalCell, kSeverityBins>, 6>, 2> by_severity{};
  std::array<std::array<SurvivalCell, 6>, 2> by_condition{};
  // The floors' groups: a complete failure in a hover mission, abrupt of
  // severity >= 0.3; [0] without, [1] with.
  std::array<SurvivalCell, 2> failure_in_hover{}, abrupt_from_30{};
  // A complete failure by the three other rotors' thrust over the weight
  // (margin_bin), all missions and hover missions; [0] without, [1] with.
  std::array<std::array<SurvivalCell, kMarginBins>, 2> failure_by_margin{}, failure_in_hover_by_margin{};
  // With the reaction, by condition: onset -> live alarm, -> reaction, -> touchdown [s].
  std::array<TimeStats, 6> to_alarm{}, to_reaction{}, to_touchdown{};
  std::array<TimeStats, 6> altitude_lost{};  // [m], not s
  // Nominal flights with the reaction: how many, how many a reaction acted
  // on (a false alarm), how many crashed; fault flights reacted to before
  // their onset.
  std::size_t nominal = 0, nominal_reacted = 0, nominal_crashed = 0;
  std::size_t reacted_before_onset = 0;
  // Fault flights that crashed before their fault began (a gain switch's
  // oscillation, turbulence): not counted in survival; [0] without, [1] with.
  std::array<std::size_t, 2> ended_before_onset{};
  // Paired twins whose outcome differs: saved by the reaction (the twin
  // crashed, it did not), lost by it (it crashed, the twin did not); only
  // where the reacting flight reacted. Twins that differ although it never
  // reacted (the two fly in different plants, whose integrators step
  // differently: a flight on the edge of a crash can go either way) are
  // counted apart.
  std::size_t saved = 0, lost = 0, differ_unreacted = 0;
};

// Throws std::invalid_argument when no flight says its reaction (not a
// fault-reaction campaign).
SurvivalMetrics compute_survival(const std::vector<SurvivalFlight>& flights);
std::string survival_text(const SurvivalMetrics& m);
std::string survival_html(const SurvivalMetrics& m);
// Adds "survival" to an existing metrics.json.
void add_survival_json(const SurvivalMetrics& m, const std::string& path);

}  // namespace rotorguard::evaluate

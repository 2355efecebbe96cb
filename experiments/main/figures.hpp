#pragma once
// The paper's Fig. 5 for any sweep: the data (figure.csv), a built-in SVG (figure.svg) and its
// PNG (figure.png, by rsvg-convert), and per-episode overlays of all arms' paths on one map
// (overlays/, like the figure's upper row). experiments/figures/plot.py draws the same
// figures with matplotlib from figure.csv, summary.json and overlays/*.json.
#include <string>
#include <vector>

#include "experiment.hpp"
#include "stats.hpp"

namespace stwp::experiments {

/// The colour of the arm at index i of --generators (figures, overlays and success.svg).
const char* ArmColor(int i);

/// The episodes of one (group, obstacle count, speed, generator), pooled over the group's
/// cells with that count and speed.
struct FigureRow {
  std::string group, generator, speed_label;
  int num_obstacles = 0;
  double speed = 0.0;
  int episodes = 0, successes = 0, collisions_total = 0;
  Interval success_ci;        ///< Wilson, 95 %
  MeanEstimate collisions;    ///< per episode, Student-t 95 %
  MeanEstimate path_length;   ///< over the episodes that reached the goal [m]
  MeanEstimate time_to_goal;  ///< over the episodes that reached the goal [s]
};
/// The rows in order of (group as first seen, obstacle count, speed, generator order).
std::vector<FigureRow> FigureRows(const ExperimentConfig& config, const ExperimentResult& result);
/// figure.csv: a header line and one line per row; undefined numbers are empty fields.
std::string FigureCsv(const std::vector<FigureRow>& rows);
/// figure.svg: one panel per metric (success, collisions, path length, time to goal) over
/// the obstacle speed, a line per generator with 95 % interval bars, one row of panels per
/// (group, obstacle count).
std::string FigureSvg(const ExperimentConfig& config, const std::vector<FigureRow>& rows);
/// Writes figure.csv, figure.svg and figure.png into config.out. Without rsvg-convert on the
/// PATH the PNG is skipped with a note on stderr.
void WriteFigures(const ExperimentConfig& config, const ExperimentResult& result);

/// traces/<TraceFileName stem>.json: the robot's path (points at least 5 cm apart, in mm),
/// the collisions and the outcome of a traced record. "" when the record has no trace.
std::string TraceDataJson(const EpisodeRecord& record);
/// After a traced record's data was written: when every generator's trace data of the
/// record's (cell, episode) is in traces/, draws overlays/<label>_c<cell>_e<episode>.svg (all
/// arms' paths over the record's map, collisions marked) and writes the same as .json (with
/// the map's blocked cells as rectangles) for plot.py. Built from the files only, so any
/// arm finishing last gives the same bytes.
void WriteOverlayWhenComplete(const ExperimentConfig& config, const EpisodeRecord& record);

}  // namespace stwp::experiments

#pragma once
// Traceable, resumable, shardable output of the main experiment: one record file per
// finished episode (records/), a manifest per output directory, and the merge of shard
// directories into one report. See docs/experiments.md, "Sweeps at scale".
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "experiment.hpp"

namespace stwp::experiments {

/// FNV-1a, 64 bit, continuing from `h`.
std::uint64_t Fnv1a64(std::string_view data, std::uint64_t h = 0xcbf29ce484222325ULL);
/// 16 lower-case hex digits.
std::string Hex64(std::uint64_t x);
/// FNV-1a-64 of a file's bytes as hex. Throws InputError when it cannot be read.
std::string HashFile(const std::filesystem::path& path);
/// Writes `text` to a temporary file next to `path` and renames it over `path`, so that a
/// reader (or a run killed at any moment) sees either the old file or the whole new one.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

/// A task's identity in the sweep: (cell, episode, generator).
struct TaskKey {
  int cell = 0, episode = 0;
  std::string generator;
  bool operator<(const TaskKey& o) const {
    return std::tie(cell, episode, generator) < std::tie(o.cell, o.episode, o.generator);
  }
};
/// records/ file name of a task: c<cell>_e<episode>_<generator>.jsonl.
std::string RecordFileName(const TaskKey& key);

/// The episodes.jsonl line of a record (no newline): the stored line of a loaded record, else
/// the metrics without timings plus the cell's fields.
std::string EpisodeLine(const EpisodeRecord& record);
/// The timings.jsonl line of a record (no newline).
std::string TimingsLine(const EpisodeRecord& record);
/// A record (without map and trace) from its two lines; keeps the lines verbatim. Throws
/// InputError naming `source` and the field for malformed lines.
EpisodeRecord RecordFromLines(const std::string& episode_line, const std::string& timings_line,
                              const std::string& source);

/// A record file's text: the episodes.jsonl line, the timings.jsonl line, and a trailer line
/// {"record": "stwp-record-1", "identity": <run identity hash>, "checksum": FNV-1a-64 of the
/// two lines}.
std::string RecordFileText(const EpisodeRecord& record, const std::string& identity_hash);
/// Reads and verifies a record file: complete, checksum right, identity as expected and the
/// task the file name says. False with the reason in *why otherwise (a partial or corrupt
/// file is to be re-run).
bool ReadRecordFile(const std::filesystem::path& path, const std::string& identity_hash,
                    EpisodeRecord* record, std::string* why);

/// Every option that decides the episodes' results, by its dotted name (the table of
/// options.hpp: ExperimentConfig, SimOptions and PlannerSettings with every module's options),
/// after defaults. jobs, out, shards, traces and the test hooks are not in it (RunSettingsJson).
nlohmann::json EffectiveConfigJson(const ExperimentConfig& config);
/// The inverse of EffectiveConfigJson (run settings at their defaults). Throws InputError
/// naming `source` and the field.
ExperimentConfig ConfigFromJson(const nlohmann::json& j, const std::string& source);
/// The settings that do not change any result: jobs, out, shard, traces.
nlohmann::json RunSettingsJson(const ExperimentConfig& config);

/// What a sweep consists of: its cells' labels (in order), episodes per cell and generators.
nlohmann::json SweepJson(const ExperimentConfig& config, const std::vector<std::string>& cell_labels);
/// The tasks a sweep description lists, in canonical order (cell, episode, generator order).
std::vector<TaskKey> SweepTasks(const nlohmann::json& sweep);

/// The part of a manifest that resume and merge compare: stwp version and commit, build,
/// effective configuration, input files with their hashes, the sweep.
nlohmann::json RunIdentity(const ExperimentConfig& config, const std::vector<std::string>& cell_labels);
/// FNV-1a-64 of the identity's JSON text.
std::string IdentityHash(const nlohmann::json& identity);
/// The first place where a and b differ ("configuration.episodes: 2 vs 3"), "" if equal.
std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b,
                            const std::string& path = "");
/// Throws InputError(file, "<prefix>.<first differing field>", "<a> vs <b>", reason) when a
/// and b differ.
void ThrowOnDifference(const std::string& file, const std::string& prefix,
                       const nlohmann::json& a, const nlohmann::json& b, const std::string& reason);
/// A full manifest: identity, its hash, run settings, host, start time.
nlohmann::json MakeManifest(const nlohmann::json& identity, const ExperimentConfig& config);
/// Reads <dir>/manifest.json; throws InputError when it is missing or malformed.
nlohmann::json ReadManifest(const std::filesystem::path& dir);
/// Local time as ISO 8601 with offset.
std::string NowIso8601();

/// The valid records in <dir>/records, by task. Invalid files are reported on stderr and
/// left out (counted in *invalid when given).
std::map<TaskKey, EpisodeRecord> LoadRecords(const std::filesystem::path& dir,
                                             const std::string& identity_hash,
                                             int* invalid = nullptr);
/// The records in canonical task order (the order of SweepTasks), as a result for WriteReport.
ExperimentResult OrderedResult(const std::map<TaskKey, EpisodeRecord>& records,
                               const std::vector<TaskKey>& order);

/// Builds the report of a run directory from its records (the shard's tasks only): the path
/// a run takes after its episodes, and a restarted run gives the same bytes. Throws
/// std::runtime_error listing missing episodes.
ExperimentResult ReportFromRecords(const ExperimentConfig& config);

struct MergeOptions {
  std::vector<std::string> dirs;  ///< run directories (shards) holding manifest.json + records/
  std::string out;                ///< where the merged report goes
  bool allow_partial = false;     ///< write the report although episodes are missing
  bool IsValid(std::string* error) const;
};
struct MergeResult {
  ExperimentConfig config;
  ExperimentResult result;
  std::size_t expected = 0;
  std::vector<TaskKey> missing;
};
/// Merges shard directories: refuses mixed identities (InputError naming the field), refuses
/// missing episodes unless allow_partial, writes the report, records/ and manifest.json to out.
MergeResult MergeRuns(const MergeOptions& options);

}  // namespace stwp::experiments

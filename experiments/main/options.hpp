#pragma once
// Every option of the main experiment by name: one table of (name, type, doc, getter,
// setter) over ExperimentConfig, SimOptions and PlannerSettings with every module option
// struct they hold. The manifest's configuration is written from it (records.cpp) and
// --set NAME=VALUE / --config FILE.yaml|.json set options through it, so the two cannot
// drift. Precedence: defaults < --config file < the flags and --set (in command-line
// order, --set after the flags). See docs/experiments.md, "Options by name".
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiment.hpp"

namespace stwp::experiments {

/// Bad input to the named options (unknown name, malformed value, a value IsValid rejects,
/// an unreadable config file): stwp-experiment exits with 2.
class OptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A value as given: one text, or a list of texts (a JSON / YAML sequence). A list option
/// given one text splits it at commas ("5,10,20"); "" is the empty list.
struct OptionValue {
  bool is_list = false;
  std::string text;
  std::vector<std::string> items;
};

struct NamedOption {
  std::string name;  ///< dotted path, e.g. "planners.st_wp.ceres.max_iterations"
  std::string type;  ///< "double", "int", "bool", "string", "list of double", "enum: a|b", ...
  std::string doc;
  /// In the manifest's configuration (decides results); false for jobs, out, traces_per_cell.
  bool identity = true;
  std::function<nlohmann::json()> get;
  /// Parses and stores the value; false with the reason in *why for a malformed one.
  std::function<bool(const OptionValue&, std::string* why)> set;
  /// A retired key (OptionTable::AddRetired): read where present, never written or required.
  bool retired = false;
};

/// The named options of one configuration (the getters and setters point into *config,
/// which must outlive the table).
class OptionTable {
 public:
  explicit OptionTable(ExperimentConfig* config);
  const std::vector<NamedOption>& options() const { return options_; }
  /// nullptr for an unknown name.
  const NamedOption* Find(const std::string& name) const;
  /// Up to `count` known names closest to `name` (edit distance), closest first.
  std::vector<std::string> Nearest(const std::string& name, std::size_t count = 3) const;

  // One Add per field type.
  void Add(const std::string& name, double* p, const std::string& doc);
  void Add(const std::string& name, int* p, const std::string& doc);
  void Add(const std::string& name, std::int64_t* p, const std::string& doc);
  void Add(const std::string& name, std::uint64_t* p, const std::string& doc);
  void Add(const std::string& name, bool* p, const std::string& doc);
  void Add(const std::string& name, std::string* p, const std::string& doc);
  void Add(const std::string& name, std::vector<double>* p, const std::string& doc);
  void Add(const std::string& name, std::vector<int>* p, const std::string& doc);
  /// Points as "x:y" items ("1:0,-1:3.5"); [x, y] pairs in a JSON / YAML file.
  void Add(const std::string& name, std::vector<Vec2>* p, const std::string& doc);
  void Add(const std::string& name, std::vector<std::string>* p, const std::string& doc);
  void Add(const std::string& name, std::optional<double>* p, const std::string& doc);
  void Add(const std::string& name, std::optional<bool>* p, const std::string& doc);
  // Enum fields, by the names their ToString gives.
  void Add(const std::string& name, EndpointPolicy* p, const std::string& doc);
  void Add(const std::string& name, SmootherLinearSolver* p, const std::string& doc);
  void Add(const std::string& name, backend::CeresBlockLayout* p, const std::string& doc);
  void Add(const std::string& name, backend::StaticCollisionModel* p, const std::string& doc);
  /// A key that no longer sets anything but is still read (older manifests and config files
  /// hold it): the value `accepted` (what it always was unless changed) is accepted and
  /// ignored, any other value is an error that says `rule`. Not in the manifest.
  void AddRetired(const std::string& name, double accepted, const std::string& rule);

 private:
  void Push(NamedOption option);
  std::vector<NamedOption> options_;
};

/// A JSON leaf as the setters take it: a string, number, bool or null as text, an array as a
/// list of such texts (a pair [x, y] in it as the point "x:y"). False for anything else.
bool ValueFromJson(const nlohmann::json& j, OptionValue* v);

/// The options of the manifest (identity == true) as nested JSON ("sim.physics_dt" ->
/// {"sim": {"physics_dt": ...}}); non-finite numbers as the strings "inf", "-inf", "nan".
nlohmann::json NamedOptionsJson(const ExperimentConfig& config);
/// Sets the options of a nested (or dotted-key) JSON object. `source` names the file in
/// errors. Unknown names, malformed values and groups given a value throw OptionError.
/// With require_all, every identity option must be present (a manifest's configuration).
void ApplyOptionsJson(const nlohmann::json& j, const std::string& source, bool require_all,
                      ExperimentConfig* config);
/// Reads FILE.json / FILE.yaml / FILE.yml and applies it (ApplyOptionsJson), then validates
/// the configuration. Throws OptionError naming the file.
void ApplyConfigFile(const std::string& path, ExperimentConfig* config);
/// Applies "NAME=VALUE" settings in order, then validates the configuration (IsValid); a
/// rejection names the --set whose option the message is about. Throws OptionError.
void ApplySets(const std::vector<std::string>& sets, ExperimentConfig* config);
/// The --config argument of a command line ("--config F" or "--config=F"), "" when none:
/// the file is applied before the flags are parsed, so that the flags override it.
std::string ConfigFileArgument(int argc, const char* const* argv);
/// The table as text (--list-options): name, type, current value, doc, one per line.
std::string DescribeOptions(const ExperimentConfig& config);

}  // namespace stwp::experiments

#include "stwp/core/map_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "stwp/core/image.hpp"

namespace stwp {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------
// YAML field readers: each names the file, the field and the offending value.
// ---------------------------------------------------------------------------------------

std::string Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  std::ostringstream os;
  os << YAML::Dump(node);
  std::string s = os.str();
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s;
}

const YAML::Node Require(const YAML::Node& root, const std::string& file,
                         const std::string& field) {
  const YAML::Node node = root[field];
  if (!node.IsDefined()) throw InputError(file, field, "", "missing required field");
  return node;
}

double ReadNumber(const YAML::Node& node, const std::string& file, const std::string& field) {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
    throw InputError(file, field, Describe(node), "mistyped: expected a number");
  }
  if (!std::isfinite(value)) {
    throw InputError(file, field, Describe(node), "must be a finite number");
  }
  return value;
}

std::string ReadString(const YAML::Node& node, const std::string& file, const std::string& field) {
  if (!node.IsScalar() || node.Scalar().empty()) {
    throw InputError(file, field, Describe(node), "mistyped: expected a non-empty string");
  }
  return node.Scalar();
}

bool ReadFlag(const YAML::Node& node, const std::string& file, const std::string& field) {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "0" || s == "false" || s == "False" || s == "FALSE") return false;
    if (s == "1" || s == "true" || s == "True" || s == "TRUE") return true;
  }
  throw InputError(file, field, Describe(node), "mistyped: expected 0, 1, true or false");
}

std::string Shortest(double x) {
  // Shortest decimal that reads back to exactly x.
  for (int precision = 6; precision <= 17; ++precision) {
    std::ostringstream os;
    os.precision(precision);
    os << x;
    if (std::stod(os.str()) == x) return os.str();
  }
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

enum class Mode { kTrinary, kScale, kRaw };

}  // namespace

OccupancyGrid LoadRosMap(const std::string& yaml_path, RosMapMetadata* metadata) {
  const std::string& file = yaml_path;
  if (!fs::is_regular_file(yaml_path)) {
    throw InputError(file, "yaml", "", "cannot open map YAML (missing or not a file)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw InputError(file, "yaml", "", std::string("malformed YAML: ") + e.what());
  }
  if (!root.IsMap()) {
    throw InputError(file, "yaml", Describe(root), "expected a mapping of map_server fields");
  }
  static const std::set<std::string> kKnown = {"image",           "resolution",  "origin", "negate",
                                               "occupied_thresh", "free_thresh", "mode"};
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Describe(kv.first);
    if (!kKnown.count(key)) {
      throw InputError(file, key, Describe(kv.second),
                       "unknown field (expected image, resolution, origin, negate, "
                       "occupied_thresh, free_thresh, mode)");
    }
  }

  RosMapMetadata meta;
  meta.image = ReadString(Require(root, file, "image"), file, "image");
  meta.resolution = ReadNumber(Require(root, file, "resolution"), file, "resolution");
  if (meta.resolution <= 0.0) {
    throw InputError(file, "resolution", FormatNumber(meta.resolution), "must be > 0");
  }
  const YAML::Node origin = Require(root, file, "origin");
  if (!origin.IsSequence() || origin.size() != 3) {
    throw InputError(file, "origin", Describe(origin), "mistyped: expected [x, y, yaw]");
  }
  meta.origin =
      Vec2(ReadNumber(origin[0], file, "origin[0]"), ReadNumber(origin[1], file, "origin[1]"));
  meta.origin_yaw = ReadNumber(origin[2], file, "origin[2]");
  if (meta.origin_yaw != 0.0) {
    throw InputError(file, "origin[2]", FormatNumber(meta.origin_yaw),
                     "rotated maps are not supported (yaw must be 0)");
  }
  meta.negate = ReadFlag(Require(root, file, "negate"), file, "negate");
  meta.occupied_thresh =
      ReadNumber(Require(root, file, "occupied_thresh"), file, "occupied_thresh");
  meta.free_thresh = ReadNumber(Require(root, file, "free_thresh"), file, "free_thresh");
  if (meta.occupied_thresh < 0.0 || meta.occupied_thresh > 1.0) {
    throw InputError(file, "occupied_thresh", FormatNumber(meta.occupied_thresh),
                     "must be in [0, 1]");
  }
  if (meta.free_thresh < 0.0 || meta.free_thresh > 1.0) {
    throw InputError(file, "free_thresh", FormatNumber(meta.free_thresh), "must be in [0, 1]");
  }
  if (meta.free_thresh >= meta.occupied_thresh) {
    throw InputError(file, "free_thresh", FormatNumber(meta.free_thresh),
                     "must be < occupied_thresh = " + FormatNumber(meta.occupied_thresh));
  }
  Mode mode = Mode::kTrinary;
  if (root["mode"].IsDefined()) {
    meta.mode = ReadString(root["mode"], file, "mode");
    if (meta.mode == "trinary") {
      mode = Mode::kTrinary;
    } else if (meta.mode == "scale") {
      mode = Mode::kScale;
    } else if (meta.mode == "raw") {
      mode = Mode::kRaw;
    } else {
      throw InputError(file, "mode", "'" + meta.mode + "'", "expected trinary, scale or raw");
    }
  }

  fs::path image_path(meta.image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  GrayImage image;
  try {
    image = ReadImage(image_path.string());
  } catch (const InputError& e) {
    throw InputError(file, "image", "'" + meta.image + "'", e.what());
  }
  if (image.width <= 0 || image.height <= 0) {
    throw InputError(file, "image", "'" + meta.image + "'", "empty map (no pixels)");
  }

  OccupancyGrid grid(image.width, image.height, meta.resolution, meta.origin, Cell::kUnknown);
  const bool has_alpha = !image.alpha.empty();
  for (int r = 0; r < image.height; ++r) {
    const int iy = image.height - 1 - r;  // image row 0 is the top
    for (int ix = 0; ix < image.width; ++ix) {
      const std::size_t i = static_cast<std::size_t>(r) * image.width + ix;
      const int v = image.pixels[i];
      double p = 0.0;
      bool unknown = false;
      if (mode == Mode::kRaw) {
        // Pixel values are occupancy percentages; above 100 means "no information".
        unknown = v > 100;
        p = v / 100.0;
      } else {
        p = meta.negate ? v / 255.0 : (255 - v) / 255.0;
        unknown = mode == Mode::kScale && has_alpha && image.alpha[i] == 0;
      }
      Cell c = Cell::kUnknown;
      if (!unknown) {
        if (p > meta.occupied_thresh) {
          c = Cell::kOccupied;
        } else if (p < meta.free_thresh) {
          c = Cell::kFree;
        }
      }
      grid.set(ix, iy, c);
    }
  }
  if (metadata) *metadata = meta;
  return grid;
}

void SaveRosMap(const OccupancyGrid& grid, const std::string& yaml_path) {
  if (grid.empty()) throw InputError(yaml_path, "grid", "", "cannot save an empty map");
  const fs::path yaml(yaml_path);
  const fs::path pgm = fs::path(yaml).replace_extension(".pgm");
  GrayImage image;
  image.width = grid.width();
  image.height = grid.height();
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (int r = 0; r < image.height; ++r) {
    const int iy = image.height - 1 - r;
    for (int ix = 0; ix < image.width; ++ix) {
      // map_saver's trinary values: free 254, occupied 0, unknown 205.
      const Cell c = grid.at(ix, iy);
      image.pixels[static_cast<std::size_t>(r) * image.width + ix] = c == Cell::kFree       ? 254
                                                                     : c == Cell::kOccupied ? 0
                                                                                            : 205;
    }
  }
  WritePgm(image, pgm.string());
  std::ofstream out(yaml_path);
  if (!out) throw InputError(yaml_path, "yaml", "", "cannot open file for writing");
  out << "image: " << pgm.filename().string() << "\n"
      << "mode: trinary\n"
      << "resolution: " << Shortest(grid.resolution()) << "\n"
      << "origin: [" << Shortest(grid.origin().x()) << ", " << Shortest(grid.origin().y())
      << ", 0.0]\n"
      << "negate: 0\n"
      << "occupied_thresh: 0.65\n"
      << "free_thresh: 0.196\n";
  if (!out) throw InputError(yaml_path, "yaml", "", "write failed");
}

// -----------------------------------------------------------------------------------------
// MovingAI
// -----------------------------------------------------------------------------------------

namespace {

bool NextLine(std::istream& in, std::string* line, int* line_no) {
  if (!std::getline(in, *line)) return false;
  ++*line_no;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

std::string LineField(int line_no, const std::string& field) {
  return "line " + std::to_string(line_no) + ": " + field;
}

int ParseHeaderInt(const std::string& line, const std::string& key, const std::string& file,
                   int line_no) {
  std::istringstream is(line);
  std::string k, rest;
  long long v = 0;
  if (!(is >> k) || k != key || !(is >> v) || (is >> rest)) {
    throw InputError(file, LineField(line_no, key), "'" + line + "'",
                     "expected '" + key + " <positive integer>'");
  }
  if (v <= 0 || v > (1 << 16)) {
    throw InputError(file, LineField(line_no, key), std::to_string(v), "must be in [1, 65536]");
  }
  return static_cast<int>(v);
}

}  // namespace

OccupancyGrid LoadMovingAiMap(const std::string& path, double resolution, const Vec2& origin) {
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw InputError(path, "resolution", FormatNumber(resolution), "must be finite and > 0");
  }
  std::ifstream in(path);
  if (!in) throw InputError(path, "map", "", "cannot open file (missing or unreadable)");
  std::string line;
  int line_no = 0;
  if (!NextLine(in, &line, &line_no)) throw InputError(path, "type", "", "empty file");
  {
    std::istringstream is(line);
    std::string k, type;
    if (!(is >> k >> type) || k != "type") {
      throw InputError(path, LineField(line_no, "type"), "'" + line + "'",
                       "expected 'type octile'");
    }
    if (type != "octile") {
      throw InputError(path, LineField(line_no, "type"), "'" + type + "'",
                       "unsupported map type (expected octile)");
    }
  }
  if (!NextLine(in, &line, &line_no)) throw InputError(path, "height", "", "missing header");
  const int height = ParseHeaderInt(line, "height", path, line_no);
  if (!NextLine(in, &line, &line_no)) throw InputError(path, "width", "", "missing header");
  const int width = ParseHeaderInt(line, "width", path, line_no);
  if (!NextLine(in, &line, &line_no) || line != "map") {
    throw InputError(path, LineField(line_no, "map"), "'" + line + "'", "expected 'map'");
  }
  // The rows are read and checked before the grid is allocated, so a header declaring a
  // huge map costs no more memory than the file itself.
  std::vector<std::string> rows;
  for (int r = 0; r < height; ++r) {
    if (!NextLine(in, &line, &line_no)) {
      throw InputError(path, "map rows", std::to_string(r),
                       "truncated: expected " + std::to_string(height) + " rows");
    }
    if (static_cast<int>(line.size()) != width) {
      throw InputError(path, LineField(line_no, "map row"),
                       std::to_string(line.size()) + " characters",
                       "expected width = " + std::to_string(width));
    }
    rows.push_back(line);
  }
  while (NextLine(in, &line, &line_no)) {
    if (line.find_first_not_of(" \t") != std::string::npos) {
      throw InputError(path, LineField(line_no, "map"), "'" + line.substr(0, 40) + "'",
                       "extra row after the " + std::to_string(height) + " declared");
    }
  }
  OccupancyGrid grid(width, height, resolution, origin, Cell::kOccupied);
  for (int r = 0; r < height; ++r) {
    const int iy = height - 1 - r;  // file row 0 is the top
    const std::string& row = rows[static_cast<std::size_t>(r)];
    for (int ix = 0; ix < width; ++ix) {
      const char c = row[static_cast<std::size_t>(ix)];
      if (c == '.' || c == 'G' || c == 'S') grid.set(ix, iy, Cell::kFree);
    }
  }
  return grid;
}

std::vector<MovingAiScenEntry> LoadMovingAiScen(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "scen", "", "cannot open file (missing or unreadable)");
  std::string line;
  int line_no = 0;
  if (!NextLine(in, &line, &line_no)) throw InputError(path, "version", "", "empty file");
  {
    std::istringstream is(line);
    std::string k, version, rest;
    if (!(is >> k >> version) || k != "version" || (is >> rest)) {
      throw InputError(path, LineField(line_no, "version"), "'" + line + "'",
                       "expected 'version 1'");
    }
    if (version != "1" && version != "1.0") {
      throw InputError(path, LineField(line_no, "version"), "'" + version + "'",
                       "unsupported version (expected 1)");
    }
  }
  std::vector<MovingAiScenEntry> entries;
  while (NextLine(in, &line, &line_no)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::istringstream is(line);
    MovingAiScenEntry e;
    std::string opt, rest;
    if (!(is >> e.bucket >> e.map >> e.width >> e.height >> e.start_x >> e.start_y >> e.goal_x >>
          e.goal_y >> opt) ||
        (is >> rest)) {
      throw InputError(path, LineField(line_no, "entry"), "'" + line + "'",
                       "expected 9 fields: bucket map width height sx sy gx gy length");
    }
    std::size_t used = 0;
    try {
      e.optimal_length = std::stod(opt, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != opt.size() || !std::isfinite(e.optimal_length) || e.optimal_length < 0.0) {
      throw InputError(path, LineField(line_no, "optimal_length"), "'" + opt + "'",
                       "must be a finite number >= 0");
    }
    if (e.width <= 0 || e.height <= 0) {
      throw InputError(path, LineField(line_no, "width/height"),
                       std::to_string(e.width) + "x" + std::to_string(e.height), "must be > 0");
    }
    const auto check = [&](int v, int limit, const char* field) {
      if (v < 0 || v >= limit) {
        throw InputError(path, LineField(line_no, field), std::to_string(v),
                         "outside the map [0, " + std::to_string(limit) + ")");
      }
    };
    check(e.start_x, e.width, "start_x");
    check(e.start_y, e.height, "start_y");
    check(e.goal_x, e.width, "goal_x");
    check(e.goal_y, e.height, "goal_y");
    entries.push_back(e);
  }
  return entries;
}

}  // namespace stwp

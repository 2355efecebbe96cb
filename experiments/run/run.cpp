#include "run.hpp"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "records.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/sim/svg.hpp"

extern char** environ;

namespace stwp::experiments {
namespace fs = std::filesystem;

bool RunOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "RunOptions::");
  if (cell < 0) return fail("cell", cell, ">= 0");
  if (episode < 0) return fail("episode", episode, ">= 0");
  if (out.empty()) return fail("out", "\"\"", "a directory");
  if (animation_format != "gif" && animation_format != "mp4")
    return fail("animation_format", animation_format, "gif or mp4");
  if (frame_every < 1) return fail("frame_every", frame_every, ">= 1");
  if (!(fps > 0.0 && fps <= 100.0)) return fail("fps", fps, "in (0, 100]");
  if (jobs < 1 || jobs > 64) return fail("jobs", jobs, "in [1, 64]");
  if (!(frame_width_px >= 64.0 && frame_width_px <= 4000.0))
    return fail("frame_width_px", frame_width_px, "in [64, 4000]");
  return NestedValid(config, "RunOptions", "config", error);
}

namespace {

std::string Fixed(double x, int digits) {
  if (!std::isfinite(x)) return "";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void WriteText(const fs::path& path, const std::string& text, std::vector<std::string>* files) {
  WriteFileAtomically(path, text);
  files->push_back(path.string());
}

/// Starts argv[0] (a full path) with the arguments; its process id, or -1.
pid_t StartProgram(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  return pid;
}

/// Waits for a started program; throws std::runtime_error naming the command unless it exits
/// with 0.
void WaitOrThrow(pid_t pid, const std::vector<std::string>& argv) {
  int status = 0, rc = -1;
  if (pid > 0 && waitpid(pid, &status, 0) == pid) {
    rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  }
  if (rc != 0) {
    std::string cmd;
    for (std::size_t i = 0; i < argv.size() && i < 8; ++i) cmd += (i ? " " : "") + argv[i];
    if (argv.size() > 8) cmd += " ...";
    throw std::runtime_error("stwp-run: `" + cmd + "` failed with exit status " +
                             std::to_string(rc));
  }
}

void RunOrThrow(const std::vector<std::string>& argv) { WaitOrThrow(StartProgram(argv), argv); }

/// Frames as SVG, then PNG (rsvg-convert), then one GIF (ImageMagick) or MP4 (ffmpeg).
int WriteAnimation(const RunOptions& o, const EpisodeRecord& r, const std::vector<std::string>& tools,
                   const fs::path& target) {
  const EpisodeTrace& tr = r.result.trace;
  const std::vector<int> frames = AnimationFrames(tr, o.config.sim.physics_dt, o.frame_every);
  const fs::path dir = fs::path(o.out) / "frames";
  fs::remove_all(dir);
  fs::create_directories(dir);
  EpisodeSvgOptions svg;
  svg.width_px = o.frame_width_px;
  svg.title = r.generator + " + " + o.config.local + ": " + r.scenario;
  std::vector<std::string> pngs;
  // Up to o.jobs rsvg-convert processes at a time, each waited for in the order started.
  std::deque<std::pair<pid_t, std::vector<std::string>>> running;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu", i);
    const fs::path svg_path = dir / (std::string(name) + ".svg");
    const fs::path png_path = dir / (std::string(name) + ".png");
    WriteFileAtomically(svg_path, RenderEpisodeFrameSvg(tr, r.map->raw, frames[i], svg));
    if (static_cast<int>(running.size()) >= o.jobs) {
      WaitOrThrow(running.front().first, running.front().second);
      running.pop_front();
    }
    std::vector<std::string> argv = {tools[0], "--background-color=white", "-o", png_path.string(),
                                     svg_path.string()};
    const pid_t pid = StartProgram(argv);
    running.emplace_back(pid, std::move(argv));
    pngs.push_back(png_path.string());
  }
  for (; !running.empty(); running.pop_front())
    WaitOrThrow(running.front().first, running.front().second);
  if (o.animation_format == "gif") {
    // GIF delays are in 1/100 s.
    const long delay = std::max(1L, std::lround(100.0 / o.fps));
    std::vector<std::string> argv = {tools[1], "-delay", std::to_string(delay), "-loop", "0"};
    argv.insert(argv.end(), pngs.begin(), pngs.end());
    // 64 colours without dithering: a fifth of the time of ImageMagick's default quantisation
    // (measured), and enough for flat-coloured drawings.
    argv.insert(argv.end(), {"+dither", "-colors", "64", target.string()});
    RunOrThrow(argv);
  } else {
    RunOrThrow({tools[1], "-y", "-loglevel", "error", "-framerate", Fixed(o.fps, 3), "-i",
                (dir / "frame_%05d.png").string(), "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2",
                "-pix_fmt", "yuv420p", target.string()});
  }
  if (!o.keep_frames) fs::remove_all(dir);
  return static_cast<int>(frames.size());
}

}  // namespace

std::string TraceCsv(const EpisodeTrace& tr) {
  std::ostringstream out;
  out << "frame,time,x,y,yaw,vx,vy,speed,omega,subgoal_x,subgoal_y,obstacles_in_range,"
         "gen_time,gen_ok,gen_subgoal_changed,gen_global_replanned,gen_mid_replanned,"
         "gen_wall_clock_caps,gen_reason,gen_ms,gen_global_ms,gen_frontend_ms,gen_backend_ms,"
         "local_time,local_ms,local_note";
  for (int i = 0; i < tr.num_obstacles(); ++i) out << ",o" << i << "_x,o" << i << "_y";
  out << "\n";
  const bool velocity = tr.robot_velocity.size() == tr.time.size();
  const bool omega = tr.robot_omega.size() == tr.time.size();
  std::size_t g = 0, l = 0;  // calls at or before the frame: [0, g) and [0, l)
  for (int f = 0; f < tr.num_frames(); ++f) {
    const double t = tr.time[f];
    while (g < tr.generator_calls.size() && tr.generator_calls[g].time <= t + 1e-9) ++g;
    while (l < tr.local_calls.size() && tr.local_calls[l].time <= t + 1e-9) ++l;
    const Vec2& p = tr.robot_xy[f];
    int in_range = 0;
    for (int i = 0; i < tr.num_obstacles(); ++i)
      in_range += (tr.ObstacleAt(f, i) - p).norm() <= tr.sensing_range ? 1 : 0;
    out << f << "," << Fixed(t, 3) << "," << Fixed(p.x(), 4) << "," << Fixed(p.y(), 4) << ","
        << Fixed(tr.robot_yaw[f], 4) << ","
        << (velocity ? Fixed(tr.robot_velocity[f].x(), 4) + "," + Fixed(tr.robot_velocity[f].y(), 4)
                     : std::string(","))
        << "," << Fixed(tr.robot_speed[f], 4) << "," << (omega ? Fixed(tr.robot_omega[f], 4) : "")
        << "," << Fixed(tr.subgoal[f].x(), 4) << "," << Fixed(tr.subgoal[f].y(), 4) << ","
        << in_range << ",";
    if (g > 0) {
      const GeneratorCall& c = tr.generator_calls[g - 1];
      out << Fixed(c.time, 3) << "," << c.ok << "," << c.subgoal_changed << ","
          << c.global_replanned << "," << c.mid_replanned << "," << c.wall_clock_caps << ","
          << CsvField(c.reason) << "," << Fixed(1e3 * c.planning_time_s, 3) << ","
          << Fixed(1e3 * c.global_time_s, 3) << "," << Fixed(1e3 * c.frontend_time_s, 3) << ","
          << Fixed(1e3 * c.backend_time_s, 3) << ",";
    } else {
      out << ",,,,,,,,,,,";
    }
    if (l > 0) {
      const LocalCall& c = tr.local_calls[l - 1];
      out << Fixed(c.time, 3) << "," << Fixed(1e3 * c.wall_time_s, 3) << "," << CsvField(c.note);
    } else {
      out << ",,";
    }
    for (int i = 0; i < tr.num_obstacles(); ++i) {
      const Vec2& q = tr.ObstacleAt(f, i);
      out << "," << Fixed(q.x(), 4) << "," << Fixed(q.y(), 4);
    }
    out << "\n";
  }
  return out.str();
}

std::vector<int> AnimationFrames(const EpisodeTrace& tr, double physics_dt, int frame_every) {
  std::vector<int> frames;
  const double period = physics_dt * std::max(frame_every, 1);
  double next = 0.0;
  for (int f = 0; f < tr.num_frames(); ++f) {
    if (tr.time[f] >= next - 1e-9) {
      frames.push_back(f);
      next = (std::floor(tr.time[f] / period + 1e-9) + 1.0) * period;
    }
  }
  if (tr.num_frames() > 0 && frames.back() != tr.num_frames() - 1)
    frames.push_back(tr.num_frames() - 1);
  return frames;
}

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return "";
}

std::vector<std::string> AnimationTools(const std::string& format) {
  const auto need = [](const std::string& name, const std::string& package) {
    const std::string found = FindOnPath(name);
    if (found.empty()) {
      throw MissingToolError("stwp-run: --animate needs `" + name + "` on PATH (Debian package " +
                             package + ": apt-get install --no-install-recommends " + package +
                             ")");
    }
    return found;
  };
  std::vector<std::string> tools = {need("rsvg-convert", "librsvg2-bin")};
  if (format == "mp4") {
    tools.push_back(need("ffmpeg", "ffmpeg"));
  } else {
    tools.push_back(need("convert", "imagemagick"));
  }
  return tools;
}

RunOutput RunOne(const RunOptions& options) {
  ValidateOrThrow(options, "<flags>", "options");
  std::vector<std::string> tools;
  if (options.animate) tools = AnimationTools(options.animation_format);
  ExperimentConfig config = options.config;
  config.generators = {options.generator};
  Scenario scenario;
  RunOutput output;
  EpisodeRecord& r = output.record;
  r = SweepEpisode(config, options.cell, options.episode, options.generator, &scenario);
  SimOptions sim = config.sim;
  sim.record_trace = true;
  auto generator = MakeGenerator(options.generator, config.planners, EffectiveRobot(scenario, sim));
  auto local = MakeLocalPlanner(config.local, config.planners);
  r.result = RunEpisode(scenario, r.map, generator.get(), local.get(), sim, scenario.seed);

  const fs::path out(options.out);
  fs::create_directories(out);
  std::vector<std::string>& files = output.files;
  WriteText(out / "metrics.json", EpisodeLine(r) + "\n", &files);
  WriteText(out / "timings.json", TimingsLine(r) + "\n", &files);
  WriteText(out / "trace.json", TraceToJson(r.result.trace) + "\n", &files);
  WriteText(out / "trace.csv", TraceCsv(r.result.trace), &files);
  WriteText(out / "episode.svg", TraceSvg(config, r), &files);
  if (options.animate) {
    const Stopwatch watch;
    const fs::path target = out / ("episode." + options.animation_format);
    output.animation_frames = WriteAnimation(options, r, tools, target);
    output.animation_time_s = watch.Seconds();
    files.push_back(target.string());
    if (options.keep_frames) files.push_back((out / "frames").string() + "/");
  }
  return output;
}

}  // namespace stwp::experiments

// The report's statistics against published and hand-computed values, and the figure /
// paired-comparison writers on a small synthetic result (experiments/main: stats.cpp,
// figures.cpp, report.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "experiment_files.hpp"
#include "figures.hpp"
#include "stats.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp::experiments {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::ReadFile;

TEST(ReportStatistics, WilsonMatchesNewcombesExamples) {
  // Newcombe, R. G. (1998). Two-sided confidence intervals for the single proportion:
  // comparison of seven methods. Statistics in Medicine 17, 857-872: the worked examples
  // 81/263, 15/148 and 0/20, Wilson score method (without continuity correction).
  const Interval a = WilsonInterval(81, 263), b = WilsonInterval(15, 148),
                 c = WilsonInterval(0, 20);
  EXPECT_NEAR(a.low, 0.2553, 5e-5);
  EXPECT_NEAR(a.high, 0.3662, 5e-5);
  EXPECT_NEAR(b.low, 0.0624, 5e-5);
  EXPECT_NEAR(b.high, 0.1605, 5e-5);
  EXPECT_EQ(c.low, 0.0);
  EXPECT_NEAR(c.high, 0.1611, 5e-5);
}

TEST(ReportStatistics, StudentTMatchesTheTable) {
  // Two-sided 95 % critical values t(0.975, df) of the table in the NIST/SEMATECH
  // e-Handbook of Statistical Methods, section 1.3.6.7.2 (three decimals).
  const std::vector<std::pair<double, double>> table = {
      {1, 12.706}, {2, 4.303}, {4, 2.776}, {5, 2.571}, {10, 2.228}, {30, 2.042}, {100, 1.984}};
  for (const auto& [df, t] : table) EXPECT_NEAR(StudentTQuantile(0.975, df), t, 5e-4) << df;
  EXPECT_NEAR(StudentTQuantile(0.025, 10), -2.228, 5e-4);
  EXPECT_DOUBLE_EQ(StudentTCdf(0.0, 7), 0.5);
  // df = 1 is the Cauchy distribution: F(t) = 1/2 + atan(t) / pi.
  for (double t : {-3.0, -0.5, 0.7, 4.0})
    EXPECT_NEAR(StudentTCdf(t, 1), 0.5 + std::atan(t) / 3.14159265358979323846, 1e-12) << t;
  // I_x(1, 1) = x; I_x(a, 1) = x^a.
  EXPECT_NEAR(RegularizedIncompleteBeta(0.3, 1, 1), 0.3, 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(0.6, 3, 1), 0.216, 1e-14);
}

TEST(ReportStatistics, MeanIntervalByHand) {
  // {1, 2, 3, 4, 5}: mean 3, s^2 = 2.5, so mean ± t(0.975, 4) sqrt(2.5 / 5) with
  // t(0.975, 4) = 2.776445 (the table above): 3 ± 1.963243.
  const MeanEstimate m = MeanWithInterval({1, 2, 3, 4, 5});
  EXPECT_EQ(m.n, 5);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.ci.low, 3.0 - 1.963243, 2e-6);
  EXPECT_NEAR(m.ci.high, 3.0 + 1.963243, 2e-6);
  const MeanEstimate one = MeanWithInterval({4.0});
  EXPECT_DOUBLE_EQ(one.mean, 4.0);
  EXPECT_TRUE(std::isnan(one.ci.low) && std::isnan(one.ci.high));
  EXPECT_TRUE(std::isnan(MeanWithInterval({}).mean));
}

TEST(ReportStatistics, McNemarExactByHand) {
  // Binomial(8, 1/2): P(X <= 1) = (1 + 8) / 256, two-sided 18 / 256.
  EXPECT_NEAR(McNemarExactP(1, 7), 18.0 / 256.0, 1e-12);
  EXPECT_NEAR(McNemarExactP(7, 1), 18.0 / 256.0, 1e-12);
  // Binomial(22, 1/2): P(X <= 6) = (1 + 22 + 231 + 1540 + 7315 + 26334 + 74613) / 2^22.
  EXPECT_NEAR(McNemarExactP(6, 16), 2.0 * 110056.0 / 4194304.0, 1e-12);
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_EQ(McNemarExactP(5, 5), 1.0);
  EXPECT_NEAR(McNemarExactP(0, 10), 2.0 / 1024.0, 1e-12);
}

TEST(ReportStatistics, PairedIntervalMatchesThePublishedExample) {
  // Fagerland, Lydersen & Laake (2017), Statistical Analysis of Contingency Tables, ch. 8:
  // complete response before / after consolidation therapy (Cavo et al. 2012), the table
  // (59, 6 | 16, 80); Newcombe's square-and-add interval (Newcombe 1998, method 10):
  // estimate -0.0621, 95 % CI -0.1186 to -0.0046. Their exact McNemar test gives P = 0.052.
  PairedCounts k;
  k.both = 59;
  k.a_only = 6;
  k.b_only = 16;
  k.neither = 80;
  const PairedComparison c = ComparePaired(k);
  EXPECT_NEAR(c.difference, -0.0621, 5e-5);
  EXPECT_NEAR(c.ci.low, -0.1186, 5e-5);
  EXPECT_NEAR(c.ci.high, -0.0046, 5e-5);
  EXPECT_NEAR(c.p_value, 0.052, 5e-4);
  // Swapping the arms mirrors everything.
  std::swap(k.a_only, k.b_only);
  const PairedComparison m = ComparePaired(k);
  EXPECT_NEAR(m.ci.low, -c.ci.high, 1e-12);
  EXPECT_NEAR(m.ci.high, -c.ci.low, 1e-12);
  EXPECT_EQ(m.p_value, c.p_value);
  // Identical arms: difference 0 inside a non-degenerate interval, p = 1.
  PairedCounts same;
  for (int i = 0; i < 10; ++i) same.Add(i % 3 != 0, i % 3 != 0);
  const PairedComparison s = ComparePaired(same);
  EXPECT_EQ(s.difference, 0.0);
  EXPECT_LT(s.ci.low, 0.0);
  EXPECT_GT(s.ci.high, 0.0);
  EXPECT_EQ(s.p_value, 1.0);
  EXPECT_TRUE(std::isnan(ComparePaired(PairedCounts{}).ci.low));
}

/// A synthetic result: 2 obstacle counts x 2 speeds x 4 episodes x {st-wp, sh-wp}. st-wp
/// succeeds in every episode but episode 3 of the (10, 0.5) cell; sh-wp in the even
/// episodes; collisions = episode index for sh-wp, 0 for st-wp.
ExperimentResult Synthetic() {
  ExperimentResult result;
  int cell = 0;
  for (int n : {5, 10}) {
    for (double v : {0.3, 0.5}) {
      for (int e = 0; e < 4; ++e) {
        for (const std::string g : {"st-wp", "sh-wp"}) {
          EpisodeRecord r;
          r.cell = cell;
          r.episode = e;
          r.generator = g;
          r.group = "office";
          r.num_obstacles = n;
          r.obstacles_placed = n;
          r.speed = v;
          r.speed_label = FormatNumber(v);
          r.label = "office_n" + std::to_string(n) + "_v" + FormatNumber(v);
          r.scenario = r.label + "_e" + std::to_string(e);
          const bool st = g == "st-wp";
          const bool success = st ? !(n == 10 && v == 0.5 && e == 3) : e % 2 == 0;
          r.result.success = success;
          r.result.reached_goal = success;
          r.result.status = success ? EpisodeStatus::kSuccess : EpisodeStatus::kTimeout;
          r.result.collisions = st ? 0 : e;
          r.result.path_length = 20.0 + e;
          if (success) r.result.time_to_goal = 30.0 + 2.0 * e;
          r.result.generator = g;
          r.result.scenario = r.scenario;
          result.records.push_back(r);
        }
      }
      ++cell;
    }
  }
  return result;
}

std::vector<std::vector<std::string>> CsvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream ls(line);
    while (std::getline(ls, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    rows.push_back(fields);
  }
  return rows;
}

TEST(ReportFigures, CsvSvgPngAndPairedComparisonsOfASyntheticResult) {
  const fs::path out = FreshDir("stwp_report_figures");
  ExperimentConfig config;
  config.generators = {"st-wp", "sh-wp"};
  config.out = out.string();
  const ExperimentResult result = Synthetic();
  WriteReport(config, result);

  const auto rows = CsvRows(ReadFile(out / "figure.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 * 2 * 2);
  const std::vector<std::string>& header = rows[0];
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  for (std::size_t i = 1; i < rows.size(); ++i) ASSERT_EQ(rows[i].size(), header.size()) << i;
  // Row order: (obstacles, speed, generator order); the sh-wp row of (5, 0.3) is row 2.
  const auto& sh = rows[2];
  EXPECT_EQ(sh[col("generator")], "sh-wp");
  EXPECT_EQ(sh[col("num_obstacles")], "5");
  EXPECT_EQ(sh[col("speed")], "0.3");
  EXPECT_EQ(sh[col("episodes")], "4");
  EXPECT_EQ(sh[col("successes")], "2");
  const Interval w = WilsonInterval(2, 4);
  EXPECT_NEAR(std::stod(sh[col("success_low")]), w.low, 1e-6);
  EXPECT_NEAR(std::stod(sh[col("success_high")]), w.high, 1e-6);
  // Collisions 0, 1, 2, 3: mean 1.5, s^2 = 5/3, t(0.975, 3) = 3.182446.
  EXPECT_EQ(sh[col("collisions_total")], "6");
  EXPECT_NEAR(std::stod(sh[col("collisions_mean")]), 1.5, 1e-9);
  EXPECT_NEAR(std::stod(sh[col("collisions_high")]), 1.5 + 3.182446 * std::sqrt(5.0 / 3.0 / 4.0),
              1e-5);
  // Path length and time to goal over the two that reached the goal (episodes 0 and 2).
  EXPECT_EQ(sh[col("path_length_n")], "2");
  EXPECT_NEAR(std::stod(sh[col("path_length_mean")]), 21.0, 1e-9);
  EXPECT_NEAR(std::stod(sh[col("time_to_goal_mean")]), 32.0, 1e-9);
  // st-wp never collides: a zero-width interval; (10, 0.5) has 3 of 4.
  EXPECT_EQ(rows[1][col("collisions_low")], "0");
  EXPECT_EQ(rows[7][col("generator")], "st-wp");
  EXPECT_EQ(rows[7][col("successes")], "3");

  const std::string svg = ReadFile(out / "figure.svg");
  std::size_t panels = 0, lines = 0;
  for (std::size_t p = 0;
       (p = svg.find("fill=\"none\" stroke=\"#888888\"", p)) != std::string::npos; ++p)
    ++panels;
  for (std::size_t p = 0; (p = svg.find("<polyline", p)) != std::string::npos; ++p) ++lines;
  EXPECT_EQ(panels, 2u * 4u) << "a row of four panels per obstacle count";
  EXPECT_EQ(lines, 2u * 4u * 2u) << "a line per generator in every panel";
  EXPECT_NE(svg.find(">office, 10 obstacles</text>"), std::string::npos);
  EXPECT_NE(svg.find(">(d) time to goal (reached) [s]</text>"), std::string::npos);
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") == 0) {
    EXPECT_EQ(ReadFile(out / "figure.png").substr(0, 4), "\x89PNG");
  } else {
    std::printf("rsvg-convert not on the PATH: figure.png not checked\n");
  }

  // Paired: st-wp vs sh-wp on the same (cell, episode). Pooled: st-wp succeeds in 15 of 16,
  // sh-wp in 8 (the even episodes, where st-wp also succeeds): a_only 7, b_only 0.
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  ASSERT_TRUE(summary.contains("paired"));
  int pooled = 0, per_cell = 0;
  for (const auto& p : summary["paired"]) {
    EXPECT_EQ(p["a"], "st-wp");
    EXPECT_EQ(p["b"], "sh-wp");
    if (p["cell"].is_null()) {
      ++pooled;
      EXPECT_EQ(p["pairs"], 16);
      EXPECT_EQ(p["a_success_b_fail"], 7);
      EXPECT_EQ(p["a_fail_b_success"], 0);
      EXPECT_EQ(p["both_success"], 8);
      EXPECT_EQ(p["both_fail"], 1);
      EXPECT_NEAR(p["difference"].get<double>(), 7.0 / 16.0, 1e-12);
      EXPECT_DOUBLE_EQ(p["mcnemar_exact_p"].get<double>(), McNemarExactP(7, 0));
      EXPECT_LT(p["difference_ci95"][0].get<double>(), 7.0 / 16.0);
      EXPECT_GT(p["difference_ci95"][0].get<double>(), 0.0) << "st-wp is better, with 95 %";
    } else {
      ++per_cell;
      EXPECT_EQ(p["pairs"], 4);
      EXPECT_EQ(p["a_fail_b_success"], 0);
    }
  }
  EXPECT_EQ(pooled, 1);
  EXPECT_EQ(per_cell, 4);
  const std::string md = ReadFile(out / "summary.md");
  EXPECT_NE(md.find("| st-wp | sh-wp | office | **pooled** | 16 | 7 | 0 | 44 pp"),
            std::string::npos)
      << md;
}

TEST(ReportFigures, OverlayOnceEveryArmOfTheEpisodeIsTraced) {
  const fs::path out = FreshDir("stwp_report_overlay");
  ExperimentConfig config;
  config.generators = {"st-wp", "sh-wp"};
  config.out = out.string();
  const auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  auto traced = [&](const std::string& g, double dy) {
    EpisodeRecord r;
    r.cell = 1;
    r.episode = 0;
    r.generator = g;
    r.label = "office_n5_v0.5";
    r.scenario = "office_n5_v0.5_e0";
    r.map = map;
    EpisodeTrace& t = r.result.trace;
    t.start = OfficeStart();
    t.goal = OfficeGoal();
    for (int i = 0; i <= 10; ++i) {
      t.time.push_back(0.5 * i);
      t.robot_xy.push_back(t.start + (t.goal - t.start) * (i / 10.0) + Vec2(0.0, dy * (i % 2)));
      t.robot_yaw.push_back(0.0);
      t.robot_speed.push_back(1.0);
      t.subgoal.push_back(t.goal);
    }
    CollisionEvent c;
    c.position = t.robot_xy[5];
    c.time = 2.5;
    c.source = CollisionSource::kObstacle;
    if (g == "sh-wp") r.result.collision_events.push_back(c);
    r.result.collisions = static_cast<int>(r.result.collision_events.size());
    return r;
  };
  const fs::path overlay = out / "overlays" / "office_n5_v0.5_c1_e0.svg";
  WriteTrace(config, traced("st-wp", 0.0));
  EXPECT_FALSE(fs::exists(overlay)) << "drawn before sh-wp's trace is there";
  WriteTrace(config, traced("sh-wp", 0.2));
  ASSERT_TRUE(fs::exists(overlay));
  const std::string first = ReadFile(overlay);
  EXPECT_NE(first.find(ArmColor(0)), std::string::npos);
  EXPECT_NE(first.find(ArmColor(1)), std::string::npos);
  const nlohmann::json j =
      nlohmann::json::parse(ReadFile(out / "overlays" / "office_n5_v0.5_c1_e0.json"));
  ASSERT_EQ(j["arms"].size(), 2u);
  EXPECT_EQ(j["arms"][1]["collision_events"].size(), 1u);
  EXPECT_GT(j["blocked"].size(), 10u) << "the office's walls";
  // Whichever arm comes last, the same bytes.
  WriteTrace(config, traced("st-wp", 0.0));
  EXPECT_EQ(ReadFile(overlay), first);
}

}  // namespace
}  // namespace stwp::experiments

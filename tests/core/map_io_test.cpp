#include "stwp/core/map_io.hpp"

#include <gtest/gtest.h>

#include "shared_data.hpp"
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "memory_cap.hpp"
#include "stwp/core/image.hpp"

namespace stwp {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test under the system temp dir.
class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("stwp_map_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }
  // A 4x3 P5 image: top row black (occupied), middle gray 205 (unknown), bottom white.
  std::string WriteSmallPgm(const std::string& name) const {
    std::string pgm = "P5\n4 3\n255\n";
    pgm += std::string(4, '\0') + std::string(4, static_cast<char>(205)) +
           std::string(4, static_cast<char>(254));
    return Write(name, pgm);
  }
  static std::string Yaml(const std::string& extra_or_override = "") {
    return "image: small.pgm\nresolution: 0.1\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n"
           "occupied_thresh: 0.65\nfree_thresh: 0.196\n" +
           extra_or_override;
  }
  // Expects LoadRosMap to throw an InputError whose message names `field` and `value`.
  void ExpectBad(const std::string& yaml_text, const std::string& field, const std::string& value) {
    const std::string path = Write("bad.yaml", yaml_text);
    try {
      LoadRosMap(path);
      ADD_FAILURE() << "no error for:\n" << yaml_text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("'" + field + "'"), std::string::npos) << what;
      EXPECT_NE(what.find(value), std::string::npos) << what;
    }
  }

  fs::path dir_;
};

TEST_F(MapIoTest, LoadsSmallMapWithFlippedRows) {
  WriteSmallPgm("small.pgm");
  RosMapMetadata meta;
  const OccupancyGrid g = LoadRosMap(Write("m.yaml", Yaml()), &meta);
  EXPECT_EQ(g.width(), 4);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.resolution(), 0.1);
  EXPECT_EQ(g.origin(), Vec2(1.0, -2.0));
  for (int ix = 0; ix < 4; ++ix) {
    EXPECT_EQ(g.at(ix, 2), Cell::kOccupied);  // image top row -> highest y
    EXPECT_EQ(g.at(ix, 1), Cell::kUnknown);
    EXPECT_EQ(g.at(ix, 0), Cell::kFree);
  }
  // origin is the bottom-left pixel's corner.
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(1.05, -1.95)));
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(1.05, -1.75)));
  EXPECT_EQ(meta.image, "small.pgm");
  EXPECT_EQ(meta.mode, "trinary");
}

TEST_F(MapIoTest, NegateAndThresholds) {
  // P2 with maxval 100 and comments: values 0, 30, 50, 100 -> scaled to 0, 77, 128, 255.
  Write("small.pgm", "P2\n# comment\n4 1\n# another\n100\n0 30 50\n100\n");
  OccupancyGrid g = LoadRosMap(Write("m.yaml", Yaml()));
  EXPECT_EQ(g.at(0, 0), Cell::kOccupied);  // p = 1
  EXPECT_EQ(g.at(1, 0), Cell::kOccupied);  // p = 0.698
  EXPECT_EQ(g.at(2, 0), Cell::kUnknown);   // p = 0.498
  EXPECT_EQ(g.at(3, 0), Cell::kFree);      // p = 0
  std::string negated = Yaml();
  negated.replace(negated.find("negate: 0"), 9, "negate: 1");
  g = LoadRosMap(Write("n.yaml", negated));
  EXPECT_EQ(g.at(0, 0), Cell::kFree);
  EXPECT_EQ(g.at(1, 0), Cell::kUnknown);  // p = 0.302
  EXPECT_EQ(g.at(2, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(3, 0), Cell::kOccupied);
}

TEST_F(MapIoTest, ImagePathRelativeToYamlAndAbsolute) {
  fs::create_directories(dir_ / "maps" / "img");
  WriteSmallPgm("maps/img/small.pgm");
  std::string y = Yaml();
  y.replace(y.find("small.pgm"), 9, "img/small.pgm");
  EXPECT_EQ(LoadRosMap(Write("maps/m.yaml", y)).height(), 3);
  y = Yaml();
  y.replace(y.find("small.pgm"), 9, Path("maps/img/small.pgm"));
  EXPECT_EQ(LoadRosMap(Write("abs.yaml", y)).height(), 3);
}

TEST_F(MapIoTest, ModesScaleAndRaw) {
  // Gray+alpha would need PNG; scale mode on a PGM classifies like trinary.
  Write("small.pgm", "P2\n3 1\n255\n0 128 254\n");
  OccupancyGrid g = LoadRosMap(Write("s.yaml", Yaml("mode: scale\n")));
  EXPECT_EQ(g.at(0, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(1, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(2, 0), Cell::kFree);
  // Raw: pixel values are percentages; > 100 is no information.
  Write("small.pgm", "P2\n4 1\n255\n0 50 100 255\n");
  g = LoadRosMap(Write("r.yaml", Yaml("mode: raw\n")));
  EXPECT_EQ(g.at(0, 0), Cell::kFree);
  EXPECT_EQ(g.at(1, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(2, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(3, 0), Cell::kUnknown);
}

TEST_F(MapIoTest, SaveLoadRoundTrip) {
  OccupancyGrid g(37, 23, 0.05, Vec2(-3.3, 1.7));
  g.FillCircle(Vec2(-2.5, 2.2), 0.3);
  g.FillPolygon({Vec2(-1.9, 1.8), Vec2(-1.6, 1.8), Vec2(-1.7, 2.6)}, Cell::kUnknown);
  const std::string path = Path("sub dir/round trip.yaml");
  fs::create_directories(dir_ / "sub dir");
  SaveRosMap(g, path);
  EXPECT_TRUE(fs::exists(dir_ / "sub dir" / "round trip.pgm"));
  const OccupancyGrid back = LoadRosMap(path);
  EXPECT_EQ(back.width(), g.width());
  EXPECT_EQ(back.height(), g.height());
  EXPECT_EQ(back.resolution(), g.resolution());
  EXPECT_EQ(back.origin(), g.origin());
  EXPECT_EQ(back.cells(), g.cells());
  EXPECT_THROW(SaveRosMap(OccupancyGrid(), Path("empty.yaml")), InputError);
}

TEST_F(MapIoTest, BadYamlFields) {
  WriteSmallPgm("small.pgm");
  const std::string base = Yaml();
  auto without = [&](const std::string& key) {
    std::string y = base;
    const std::size_t a = y.find(key + ":");
    if (a == std::string::npos) return y;
    y.erase(a, y.find('\n', a) - a + 1);
    return y;
  };
  auto with = [&](const std::string& key, const std::string& value) {
    std::string y = without(key);
    return y + key + ": " + value + "\n";
  };
  for (const char* key :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    SCOPED_TRACE(key);
    ExpectBad(without(key), key, "missing");
  }
  ExpectBad(base + "colour: blue\n", "colour", "blue");
  ExpectBad(with("resolution", "fine"), "resolution", "fine");
  ExpectBad(with("resolution", "[0.1]"), "resolution", "0.1");
  ExpectBad(with("resolution", "0"), "resolution", "0");
  ExpectBad(with("resolution", "-0.05"), "resolution", "-0.05");
  ExpectBad(with("resolution", ".nan"), "resolution", ".nan");
  ExpectBad(with("resolution", ".inf"), "resolution", ".inf");
  ExpectBad(with("origin", "[1.0, 2.0]"), "origin", "1");
  ExpectBad(with("origin", "3.0"), "origin", "3.0");
  ExpectBad(with("origin", "[1.0, .nan, 0.0]"), "origin[1]", ".nan");
  ExpectBad(with("origin", "[-.inf, 0.0, 0.0]"), "origin[0]", "-.inf");
  ExpectBad(with("origin", "[x, 0.0, 0.0]"), "origin[0]", "x");
  ExpectBad(with("origin", "[0.0, 0.0, 0.5]"), "origin[2]", "0.5");
  ExpectBad(with("negate", "maybe"), "negate", "maybe");
  ExpectBad(with("negate", "2"), "negate", "2");
  ExpectBad(with("occupied_thresh", "1.5"), "occupied_thresh", "1.5");
  ExpectBad(with("occupied_thresh", "-0.1"), "occupied_thresh", "-0.1");
  ExpectBad(with("free_thresh", "-0.2"), "free_thresh", "-0.2");
  ExpectBad(with("free_thresh", "1.2"), "free_thresh", "1.2");
  ExpectBad(with("free_thresh", "0.7"), "free_thresh", "0.7");    // free >= occupied
  ExpectBad(with("free_thresh", "0.65"), "free_thresh", "0.65");  // equal
  ExpectBad(with("free_thresh", "high"), "free_thresh", "high");
  ExpectBad(with("mode", "fancy"), "mode", "fancy");
  ExpectBad(with("image", "[a, b]"), "image", "a");
  ExpectBad("", "yaml", "null");
  ExpectBad("- 1\n- 2\n", "yaml", "1");
  ExpectBad("image: [unclosed\n", "yaml", "");
  try {
    LoadRosMap(Path("does_not_exist.yaml"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos);
  }
}

TEST_F(MapIoTest, BadImages) {
  const std::string y = Yaml();
  // Missing image file.
  ExpectBad(y, "image", "small.pgm");
  // Truncated P5 raster, truncated P2, truncated PNG, not an image, empty, zero size.
  Write("small.pgm", "P5\n4 3\n255\n\x01\x02");  // 2 of 12 bytes
  ExpectBad(y, "image", "truncated");
  Write("small.pgm", "P2\n4 3\n255\n1 2 3");
  ExpectBad(y, "image", "truncated");
  Write("small.pgm", "P5\n4");
  ExpectBad(y, "image", "truncated");
  Write("small.pgm", std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16));
  ExpectBad(y, "image", "PNG");
  Write("small.pgm", "hello, I am text");
  ExpectBad(y, "image", "not a PGM");
  Write("small.pgm", "");
  ExpectBad(y, "image", "empty");
  Write("small.pgm", "P5\n0 0\n255\n");
  ExpectBad(y, "image", "empty");
  Write("small.pgm", "P2\n2 1\n10\n3 11\n");  // pixel above maxval
  ExpectBad(y, "image", "maxval");
  Write("small.pgm", "P2\n2 1\n70000\n3 11\n");
  ExpectBad(y, "image", "70000");
  // The error names the image file itself too.
  try {
    LoadRosMap(Path("bad.yaml"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(Path("small.pgm")), std::string::npos) << e.what();
  }
}

TEST(MapIoRealMapTest, LoadsArenaMap1) {
  const std::string path = std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/map.yaml";
  if (!fs::exists(path)) STWP_REQUIRE_SHARED_DATA(path);
  RosMapMetadata meta;
  const OccupancyGrid g = LoadRosMap(path, &meta);
  EXPECT_EQ(g.width(), 666);
  EXPECT_EQ(g.height(), 521);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_EQ(g.origin(), Vec2(-6.0, -6.0));
  EXPECT_FALSE(meta.negate);
  // The map is framed by walls: the four corners are occupied.
  EXPECT_EQ(g.at(0, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(665, 520), Cell::kOccupied);
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(-5.9, -5.9)));
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(27.2, 20.0)));
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(-5.0, 0.0)));  // left wall band
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(26.0, 5.0)));  // right wall band
  // A box in the upper left; its mirror image about the map's middle row is free, which
  // catches a loader that forgets to flip rows.
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(5.0, 15.0)));
  EXPECT_FALSE(g.IsBlockedWorld(Vec2(5.0, -0.95)));
  for (const Vec2& p : {Vec2(0.0, 0.0), Vec2(2.0, 2.0), Vec2(10.0, 5.0), Vec2(15.0, 15.0),
                        Vec2(-2.0, 10.0), Vec2(20.0, -2.0)}) {
    EXPECT_FALSE(g.IsBlockedWorld(p)) << p.transpose();
  }
  // Every pixel classified per docs/core-maps.md#ros-map_server-yaml-loadrosmap: p = (255 - v) /
  // 255 against the thresholds.
  const GrayImage image =
      ReadImage(std::string(STWP_SHARED_DATA_DIR) + "/arena/map1/" + meta.image);
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const double p = (255 - image.pixels[r * image.width + c]) / 255.0;
      const Cell expected = p > 0.65 ? Cell::kOccupied : p < 0.196 ? Cell::kFree : Cell::kUnknown;
      ASSERT_EQ(g.at(c, image.height - 1 - r), expected) << r << "," << c;
    }
  }
}

// -----------------------------------------------------------------------------------------
// MovingAI
// -----------------------------------------------------------------------------------------

TEST_F(MapIoTest, MovingAiMap) {
  const std::string path = Write("tiny.map",
                                 "type octile\nheight 3\nwidth 5\nmap\n"
                                 "..@T.\r\n"
                                 "G.OW.\n"
                                 "S....\n");
  const OccupancyGrid g = LoadMovingAiMap(path, 0.5, Vec2(1.0, 1.0));
  EXPECT_EQ(g.width(), 5);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.resolution(), 0.5);
  // File row 0 is the top (iy = 2).
  EXPECT_EQ(g.at(0, 2), Cell::kFree);
  EXPECT_EQ(g.at(2, 2), Cell::kOccupied);
  EXPECT_EQ(g.at(3, 2), Cell::kOccupied);  // trees count as blocked
  EXPECT_EQ(g.at(0, 1), Cell::kFree);      // G
  EXPECT_EQ(g.at(2, 1), Cell::kOccupied);
  EXPECT_EQ(g.at(3, 1), Cell::kOccupied);
  EXPECT_EQ(g.at(0, 0), Cell::kFree);  // S
  EXPECT_EQ(g.CountBlocked(), 4);
  EXPECT_TRUE(g.IsBlockedWorld(Vec2(2.25, 2.25)));
}

TEST_F(MapIoTest, MovingAiMapErrors) {
  auto expect_bad = [&](const std::string& text, const std::string& needle) {
    const std::string path = Write("bad.map", text);
    try {
      LoadMovingAiMap(path);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_bad("", "empty");
  expect_bad("type tile\nheight 1\nwidth 1\nmap\n.\n", "tile");
  expect_bad("type octile\nheight x\nwidth 1\nmap\n.\n", "height");
  expect_bad("type octile\nheight 0\nwidth 1\nmap\n", "height");
  expect_bad("type octile\nheight 1\nwidth -2\nmap\n.\n", "width");
  expect_bad("type octile\nheight 1\nwidth 2\nmaps\n..\n", "map");
  expect_bad("type octile\nheight 2\nwidth 2\nmap\n..\n", "truncated");
  expect_bad("type octile\nheight 2\nwidth 2\nmap\n..\n...\n", "line 6");
  expect_bad("type octile\nheight 1\nwidth 2\nmap\n..\n@@\n", "extra");
  EXPECT_THROW(LoadMovingAiMap(Path("nope.map")), InputError);
  const std::string ok = Write("ok.map", "type octile\nheight 1\nwidth 1\nmap\n.\n");
  EXPECT_THROW(LoadMovingAiMap(ok, 0.0), InputError);
}

// A header declaring a huge map is checked against the rows before the grid is allocated
// (found by fuzzing: a 40-byte file made the reader allocate 4 GiB before noticing that the
// rows were missing).
TEST_F(MapIoTest, MovingAiHugeHeaderWithoutRowsDoesNotAllocate) {
  const std::string path = Write("huge.map", "type octile\nheight 65536\nwidth 65536\nmap\n..\n");
  EXPECT_EQ(testing_support::RunWithMemoryCap(32u << 20, [&] { LoadMovingAiMap(path); }),
            testing_support::kInputError);
  const std::string what = testing_support::InputErrorMessage([&] { LoadMovingAiMap(path); });
  EXPECT_NE(what.find("expected width = 65536"), std::string::npos) << what;
}

// The map_server reader passes the image limits on with the YAML file and field named.
TEST_F(MapIoTest, HugeImageHeaderNamesYamlAndImage) {
  Write("huge.pgm", "P5 65536 65536 255\n");
  const std::string yaml = Write("m.yaml", "image: huge.pgm\nresolution: 0.1\n"
                                           "origin: [0, 0, 0]\nnegate: 0\n"
                                           "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_EQ(testing_support::RunWithMemoryCap(32u << 20, [&] { LoadRosMap(yaml); }),
            testing_support::kInputError);
  const std::string what = testing_support::InputErrorMessage([&] { LoadRosMap(yaml); });
  EXPECT_NE(what.find(yaml), std::string::npos) << what;
  EXPECT_NE(what.find("'image'"), std::string::npos) << what;
  EXPECT_NE(what.find("65536x65536"), std::string::npos) << what;
}

TEST_F(MapIoTest, MovingAiScen) {
  const std::string path = Write("tiny.map.scen",
                                 "version 1\n"
                                 "0\ttiny.map\t5\t3\t0\t2\t4\t0\t4.82842712\n"
                                 "\n"
                                 "1\ttiny.map\t5\t3\t1\t1\t4\t2\t3.41421356\n");
  const auto entries = LoadMovingAiScen(path);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].bucket, 0);
  EXPECT_EQ(entries[0].map, "tiny.map");
  EXPECT_EQ(entries[0].width, 5);
  EXPECT_EQ(entries[0].height, 3);
  EXPECT_EQ(entries[0].start_x, 0);
  EXPECT_EQ(entries[0].start_y, 2);
  EXPECT_EQ(entries[0].goal_x, 4);
  EXPECT_EQ(entries[0].goal_y, 0);
  EXPECT_DOUBLE_EQ(entries[0].optimal_length, 4.82842712);
  EXPECT_EQ(entries[1].bucket, 1);
  EXPECT_DOUBLE_EQ(entries[1].optimal_length, 3.41421356);

  auto expect_bad = [&](const std::string& text, const std::string& needle) {
    const std::string bad = Write("bad.scen", text);
    try {
      LoadMovingAiScen(bad);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_bad("", "empty");
  expect_bad("version 2\n", "version");
  expect_bad("0 a.map 5 3 0 2 4 0 1.0\n", "version");
  expect_bad("version 1\n0 a.map 5 3 0 2 4\n", "line 2");
  expect_bad("version 1\n0 a.map 5 3 0 2 4 0 abc\n", "abc");
  expect_bad("version 1\n0 a.map 5 3 0 2 4 0 nan\n", "nan");
  expect_bad("version 1\n0 a.map 5 3 7 2 4 0 1.0\n", "start_x");
  expect_bad("version 1\n0 a.map 5 3 0 2 4 3 1.0\n", "goal_y");
  expect_bad("version 1\n0 a.map 0 3 0 2 4 3 1.0\n", "width");
  expect_bad("version 1\n0 a.map 5 3 0 2 4 0 1.0 extra\n", "9 fields");
}

}  // namespace
}  // namespace stwp

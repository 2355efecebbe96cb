#include "stwp/local/value_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "stwp/core/random.hpp"
#include "stwp/core/types.hpp"
#include "stwp/local/cadrl.hpp"

namespace stwp {
namespace {

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937_64& rng, double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = UniformReal(rng, -scale, scale);
  }
  return m;
}

ValueNetwork RandomNetwork(const std::vector<int>& shape, std::uint64_t seed) {
  ValueNetwork net(shape, kCadrlFeatureSet);
  net.InitializeRandom(seed);
  std::mt19937_64 rng = MakeRng(seed, 1, "bias");
  // Non-zero biases and a non-trivial normalisation so every term of the gradient matters.
  Eigen::VectorXd p = net.Parameters();
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += UniformReal(rng, -0.05, 0.05);
  net.SetParameters(p);
  net.SetInputNormalization(
      RandomMatrix(shape.front(), 1, rng, 0.5).col(0),
      (RandomMatrix(shape.front(), 1, rng, 0.5).array() + 1.0).matrix().col(0));
  return net;
}

std::string TempPath(const std::string& name) {
  return std::string(::testing::TempDir()) + "/stwp_value_network_" + name;
}

std::vector<char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Expects Load(path) to throw an InputError whose message names the file and contains `what`.
void ExpectLoadError(const std::string& path, const std::string& what, int expected_inputs = 0) {
  try {
    ValueNetwork::Load(path, expected_inputs, 0);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(ValueNetwork, GradientMatchesCentralFiniteDifferences) {
  // Small network: every parameter checked.
  std::mt19937_64 rng = MakeRng(1, 0, "fd");
  for (const std::vector<int>& shape :
       {std::vector<int>{14, 9, 7, 5, 1}, ValueNetwork::DefaultShape(kCadrlFeatures)}) {
    const ValueNetwork net = RandomNetwork(shape, 4);
    const Eigen::MatrixXd x = RandomMatrix(shape.front(), 6, rng, 2.0);
    const Eigen::RowVectorXd y = RandomMatrix(1, 6, rng, 1.0).row(0);
    NetworkGradient g;
    net.Loss(x, y, &g);
    const Eigen::VectorXd analytic = net.Flatten(g);
    const Eigen::VectorXd p0 = net.Parameters();
    ASSERT_EQ(analytic.size(), p0.size());
    ValueNetwork probe = net;
    const double h = 1e-6;
    // All parameters of the small net; every 37th of the default one (~750 of 27.6k).
    const Eigen::Index stride = shape[1] == 9 ? 1 : 37;
    int checked = 0;
    for (Eigen::Index i = 0; i < p0.size(); i += stride) {
      Eigen::VectorXd p = p0;
      p(i) += h;
      probe.SetParameters(p);
      const double up = probe.Loss(x, y, nullptr);
      p(i) = p0(i) - h;
      probe.SetParameters(p);
      const double down = probe.Loss(x, y, nullptr);
      const double numeric = (up - down) / (2.0 * h);
      EXPECT_NEAR(analytic(i), numeric, 1e-6 + 1e-5 * std::abs(numeric)) << "parameter " << i;
      ++checked;
    }
    EXPECT_GT(checked, 200);
  }
}

TEST(ValueNetwork, BatchSingleAndSinglePrecisionEvaluationsAgree) {
  const ValueNetwork net = RandomNetwork(ValueNetwork::DefaultShape(kCadrlFeatures), 9);
  std::mt19937_64 rng = MakeRng(2, 0, "eval");
  const Eigen::MatrixXd x = RandomMatrix(kCadrlFeatures, 20, rng, 3.0);
  const Eigen::RowVectorXd batch = net.Evaluate(x);
  const Eigen::RowVectorXf fast = net.EvaluateFast(x.cast<float>());
  for (int i = 0; i < 20; ++i) {
    // Matrix-matrix and matrix-vector products may round differently.
    EXPECT_NEAR(batch(i), net.Evaluate(Eigen::VectorXd(x.col(i))), 1e-12);
    EXPECT_NEAR(fast(i), batch(i), 1e-4 * (1.0 + std::abs(batch(i))));
  }
}

TEST(ValueNetwork, AdamFitsASmoothFunction) {
  ValueNetwork net({3, 32, 32, 1}, 1);
  net.InitializeRandom(5);
  std::mt19937_64 rng = MakeRng(3, 0, "fit");
  const Eigen::MatrixXd x = RandomMatrix(3, 256, rng, 1.0);
  Eigen::RowVectorXd y(256);
  for (int i = 0; i < 256; ++i) y(i) = std::sin(x(0, i)) + 0.5 * x(1, i) * x(2, i);
  AdamOptimizer adam(net, AdamOptions());
  const double before = net.Loss(x, y, nullptr);
  NetworkGradient g;
  for (int step = 0; step < 1500; ++step) {
    net.Loss(x, y, &g);
    adam.Step(g, &net);
  }
  const double after = net.Loss(x, y, nullptr);
  EXPECT_LT(after, 0.05 * before) << before << " -> " << after;
}

TEST(ValueNetwork, SaveLoadRoundTripIsExact) {
  const ValueNetwork net = RandomNetwork(ValueNetwork::DefaultShape(kCadrlFeatures), 11);
  const std::string path = TempPath("roundtrip.bin");
  net.Save(path);
  const ValueNetwork back = ValueNetwork::Load(path, kCadrlFeatures, kCadrlFeatureSet);
  EXPECT_EQ(back.sizes(), net.sizes());
  EXPECT_EQ(back.feature_set(), net.feature_set());
  EXPECT_TRUE((back.Parameters().array() == net.Parameters().array()).all());
  EXPECT_TRUE((back.input_mean().array() == net.input_mean().array()).all());
  EXPECT_TRUE((back.input_scale().array() == net.input_scale().array()).all());
  std::remove(path.c_str());
}

TEST(ValueNetwork, DamagedFilesAreClearErrors) {
  const ValueNetwork net = RandomNetwork({14, 6, 4, 1}, 12);
  const std::string good = TempPath("good.bin");
  net.Save(good);
  const std::vector<char> bytes = ReadBytes(good);
  ASSERT_GT(bytes.size(), 100u);

  ExpectLoadError(TempPath("does_not_exist.bin"), "cannot open");

  const std::string corrupt = TempPath("corrupt.bin");
  std::vector<char> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  WriteBytes(corrupt, flipped);
  ExpectLoadError(corrupt, "corrupt");

  const std::string truncated = TempPath("truncated.bin");
  for (std::size_t keep :
       {std::size_t{4}, std::size_t{12}, std::size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    WriteBytes(truncated, std::vector<char>(bytes.begin(), bytes.begin() + keep));
    try {
      ValueNetwork::Load(truncated);
      ADD_FAILURE() << "no error when truncated to " << keep << " bytes";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(truncated), std::string::npos) << msg;
      // Cut inside the magic it is not recognisable at all; later it is "truncated".
      if (keep >= 8) {
        EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
      }
    }
  }

  const std::string magic = TempPath("magic.bin");
  std::vector<char> bad_magic = bytes;
  bad_magic[0] = 'X';
  WriteBytes(magic, bad_magic);
  ExpectLoadError(magic, "STWPVNET");

  const std::string version = TempPath("version.bin");
  std::vector<char> bad_version = bytes;
  bad_version[8] = 7;
  WriteBytes(version, bad_version);
  ExpectLoadError(version, "version");

  const std::string extra = TempPath("extra.bin");
  std::vector<char> longer = bytes;
  longer.insert(longer.end() - 8, 16, '\0');
  WriteBytes(extra, longer);
  ExpectLoadError(extra, "wrong shape");

  // A well-formed file of another input size is the wrong shape for CADRL.
  const std::string shape = TempPath("shape.bin");
  ValueNetwork other({10, 6, 1}, kCadrlFeatureSet);
  other.Save(shape);
  ExpectLoadError(shape, "wrong shape", kCadrlFeatures);
  EXPECT_THROW(CadrlPlanner{shape}, InputError);
  EXPECT_THROW(CadrlPlanner{corrupt}, InputError);

  // Non-finite weights are rejected even with a valid hash.
  const std::string nan = TempPath("nan.bin");
  ValueNetwork with_nan = net;
  Eigen::VectorXd p = with_nan.Parameters();
  p(3) = std::numeric_limits<double>::quiet_NaN();
  with_nan.SetParameters(p);
  with_nan.Save(nan);
  ExpectLoadError(nan, "non-finite");

  for (const std::string& f : {good, corrupt, truncated, magic, version, extra, shape, nan}) {
    std::remove(f.c_str());
  }
}

TEST(ValueNetwork, BadShapesAreRejected) {
  EXPECT_THROW(ValueNetwork({14}, 1), InputError);
  EXPECT_THROW(ValueNetwork({14, 0, 1}, 1), InputError);
  EXPECT_THROW(ValueNetwork({14, 8, 2}, 1), InputError);
  ValueNetwork net({14, 8, 1}, 1);
  EXPECT_THROW(net.SetParameters(Eigen::VectorXd::Zero(3)), InputError);
}

}  // namespace
}  // namespace stwp

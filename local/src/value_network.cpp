#include "stwp/local/value_network.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "stwp/core/random.hpp"
#include "stwp/core/types.hpp"
#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

constexpr char kMagic[8] = {'S', 'T', 'W', 'P', 'V', 'N', 'E', 'T'};
constexpr std::uint32_t kVersion = 1;
constexpr int kMaxLayerSize = 4096;
constexpr std::uint32_t kMaxLayers = 32;
constexpr std::uint64_t kMaxFileBytes = 256ull << 20;

std::uint64_t Fnv1a(const unsigned char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

// Little-endian byte writer/reader. The reader checks every read against the buffer end.
class ByteWriter {
 public:
  void Raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    bytes_.insert(bytes_.end(), c, c + n);
  }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void F64(double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, sizeof v);
    U64(v);
  }
  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class ByteReader {
 public:
  ByteReader(const std::vector<unsigned char>& b, std::size_t end, const std::string& file)
      : b_(b), end_(end), file_(file) {}
  void Need(std::size_t n, const char* field) const {
    if (end_ - pos_ < n) {
      throw InputError(file_, field, "",
                       "file is truncated: needs " + std::to_string(n) + " more bytes at offset " +
                           std::to_string(pos_) + ", has " + std::to_string(end_ - pos_));
    }
  }
  std::uint32_t U32(const char* field) {
    Need(4, field);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint64_t U64(const char* field) {
    Need(8, field);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b_[pos_ + i]) << (8 * i);
    pos_ += 8;
    return v;
  }
  double F64(const char* field) {
    const std::uint64_t v = U64(field);
    double d;
    std::memcpy(&d, &v, sizeof d);
    if (!std::isfinite(d)) throw InputError(file_, field, FormatNumber(d), "non-finite value");
    return d;
  }
  std::size_t pos() const { return pos_; }
  void Skip(std::size_t n) { pos_ += n; }

 private:
  const std::vector<unsigned char>& b_;
  std::size_t end_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

}  // namespace

void NetworkGradient::SetZero() {
  for (auto& w : weights) w.setZero();
  for (auto& b : biases) b.setZero();
}

std::vector<int> ValueNetwork::DefaultShape(int inputs) { return {inputs, 150, 100, 100, 1}; }

ValueNetwork::ValueNetwork(const std::vector<int>& sizes, std::uint32_t feature_set)
    : sizes_(sizes), feature_set_(feature_set) {
  if (sizes.size() < 2) {
    throw InputError("<network>", "sizes", std::to_string(sizes.size()),
                     "a network needs at least an input and an output size");
  }
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (sizes[i] < 1 || sizes[i] > kMaxLayerSize) {
      throw InputError("<network>", "sizes[" + std::to_string(i) + "]", std::to_string(sizes[i]),
                       "layer size must be in [1, " + std::to_string(kMaxLayerSize) + "]");
    }
  }
  if (sizes.back() != 1) {
    throw InputError("<network>", "sizes[last]", std::to_string(sizes.back()),
                     "the value network has one output");
  }
  mean_ = Eigen::VectorXd::Zero(sizes.front());
  scale_ = Eigen::VectorXd::Ones(sizes.front());
  for (std::size_t k = 1; k < sizes.size(); ++k) {
    weights_.push_back(Eigen::MatrixXd::Zero(sizes[k], sizes[k - 1]));
    biases_.push_back(Eigen::VectorXd::Zero(sizes[k]));
  }
  RefreshFloatCopy();
}

void ValueNetwork::InitializeRandom(std::uint64_t seed) {
  std::mt19937_64 rng = MakeRng(seed, 0, "value-network-init");
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    const double limit = std::sqrt(6.0 / static_cast<double>(weights_[k].cols()));
    for (Eigen::Index i = 0; i < weights_[k].rows(); ++i) {
      for (Eigen::Index j = 0; j < weights_[k].cols(); ++j) {
        weights_[k](i, j) = UniformReal(rng, -limit, limit);
      }
    }
    biases_[k].setZero();
  }
  RefreshFloatCopy();
}

void ValueNetwork::SetInputNormalization(const Eigen::VectorXd& mean,
                                         const Eigen::VectorXd& scale) {
  if (mean.size() != input_size() || scale.size() != input_size() || !mean.allFinite() ||
      !scale.allFinite()) {
    throw InputError("<network>", "input normalization", "",
                     "mean and scale need " + std::to_string(input_size()) + " finite entries");
  }
  mean_ = mean;
  scale_ = scale;
  RefreshFloatCopy();
}

std::size_t ValueNetwork::num_parameters() const {
  std::size_t n = 0;
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    n += static_cast<std::size_t>(weights_[k].size() + biases_[k].size());
  }
  return n;
}

void ValueNetwork::RefreshFloatCopy() {
  weights_f_.clear();
  biases_f_.clear();
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    weights_f_.push_back(weights_[k].cast<float>());
    biases_f_.push_back(biases_[k].cast<float>());
  }
  mean_f_ = mean_.cast<float>();
  scale_f_ = scale_.cast<float>();
}

Eigen::RowVectorXd ValueNetwork::Evaluate(const Eigen::MatrixXd& inputs) const {
  Eigen::MatrixXd a = (inputs.colwise() - mean_).array().colwise() * scale_.array();
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    Eigen::MatrixXd z = (weights_[k] * a).colwise() + biases_[k];
    if (k + 1 < weights_.size()) z = z.cwiseMax(0.0);
    a.swap(z);
  }
  return a.row(0);
}

double ValueNetwork::Evaluate(const Eigen::VectorXd& input) const {
  return Evaluate(Eigen::MatrixXd(input))(0);
}

Eigen::RowVectorXf ValueNetwork::EvaluateFast(const Eigen::MatrixXf& inputs) const {
  Eigen::MatrixXf a = (inputs.colwise() - mean_f_).array().colwise() * scale_f_.array();
  for (std::size_t k = 0; k < weights_f_.size(); ++k) {
    Eigen::MatrixXf z = (weights_f_[k] * a).colwise() + biases_f_[k];
    if (k + 1 < weights_f_.size()) z = z.cwiseMax(0.0f);
    a.swap(z);
  }
  return a.row(0);
}

double ValueNetwork::Loss(const Eigen::MatrixXd& inputs, const Eigen::RowVectorXd& targets,
                          NetworkGradient* gradient) const {
  const std::size_t layers = weights_.size();
  const double n = static_cast<double>(inputs.cols());
  std::vector<Eigen::MatrixXd> act(layers + 1);  // act[0] = normalised input
  act[0] = (inputs.colwise() - mean_).array().colwise() * scale_.array();
  for (std::size_t k = 0; k < layers; ++k) {
    act[k + 1] = (weights_[k] * act[k]).colwise() + biases_[k];
    if (k + 1 < layers) act[k + 1] = act[k + 1].cwiseMax(0.0);
  }
  const Eigen::RowVectorXd residual = act[layers].row(0) - targets;
  const double loss = residual.squaredNorm() / n;
  if (gradient == nullptr) return loss;
  *gradient = ZeroGradient();
  Eigen::MatrixXd delta = (2.0 / n) * residual;  // dL/dz of the output layer
  for (std::size_t k = layers; k-- > 0;) {
    gradient->weights[k] = delta * act[k].transpose();
    gradient->biases[k] = delta.rowwise().sum();
    if (k == 0) break;
    Eigen::MatrixXd back = weights_[k].transpose() * delta;
    // ReLU: act[k] > 0 exactly where its pre-activation was positive.
    delta = (act[k].array() > 0.0).select(back, 0.0);
  }
  return loss;
}

NetworkGradient ValueNetwork::ZeroGradient() const {
  NetworkGradient g;
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    g.weights.push_back(Eigen::MatrixXd::Zero(weights_[k].rows(), weights_[k].cols()));
    g.biases.push_back(Eigen::VectorXd::Zero(biases_[k].size()));
  }
  return g;
}

Eigen::VectorXd ValueNetwork::Flatten(const NetworkGradient& g) const {
  Eigen::VectorXd out(static_cast<Eigen::Index>(num_parameters()));
  Eigen::Index at = 0;
  for (std::size_t k = 0; k < g.weights.size(); ++k) {
    for (Eigen::Index i = 0; i < g.weights[k].rows(); ++i) {
      for (Eigen::Index j = 0; j < g.weights[k].cols(); ++j) out(at++) = g.weights[k](i, j);
    }
    for (Eigen::Index i = 0; i < g.biases[k].size(); ++i) out(at++) = g.biases[k](i);
  }
  return out;
}

Eigen::VectorXd ValueNetwork::Parameters() const {
  NetworkGradient g;
  g.weights = weights_;
  g.biases = biases_;
  return Flatten(g);
}

void ValueNetwork::SetParameters(const Eigen::VectorXd& p) {
  if (p.size() != static_cast<Eigen::Index>(num_parameters())) {
    throw InputError("<network>", "parameters", std::to_string(p.size()),
                     "expected " + std::to_string(num_parameters()) + " parameters");
  }
  Eigen::Index at = 0;
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    for (Eigen::Index i = 0; i < weights_[k].rows(); ++i) {
      for (Eigen::Index j = 0; j < weights_[k].cols(); ++j) weights_[k](i, j) = p(at++);
    }
    for (Eigen::Index i = 0; i < biases_[k].size(); ++i) biases_[k](i) = p(at++);
  }
  RefreshFloatCopy();
}

void ValueNetwork::Apply(const NetworkGradient& delta, double scale) {
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    weights_[k] += scale * delta.weights[k];
    biases_[k] += scale * delta.biases[k];
  }
  RefreshFloatCopy();
}

void ValueNetwork::Save(const std::string& path) const {
  if (empty()) throw InputError(path, "network", "", "cannot save an empty network");
  ByteWriter w;
  w.Raw(kMagic, sizeof kMagic);
  w.U32(kVersion);
  w.U32(feature_set_);
  w.U32(static_cast<std::uint32_t>(sizes_.size()));
  for (int s : sizes_) w.U32(static_cast<std::uint32_t>(s));
  for (Eigen::Index i = 0; i < mean_.size(); ++i) w.F64(mean_(i));
  for (Eigen::Index i = 0; i < scale_.size(); ++i) w.F64(scale_(i));
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    for (Eigen::Index i = 0; i < weights_[k].rows(); ++i) {
      for (Eigen::Index j = 0; j < weights_[k].cols(); ++j) w.F64(weights_[k](i, j));
    }
    for (Eigen::Index i = 0; i < biases_[k].size(); ++i) w.F64(biases_[k](i));
  }
  w.U64(Fnv1a(w.bytes().data(), w.bytes().size()));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "file", "", "cannot open for writing");
  out.write(reinterpret_cast<const char*>(w.bytes().data()),
            static_cast<std::streamsize>(w.bytes().size()));
  if (!out) throw InputError(path, "file", "", "write failed");
}

ValueNetwork ValueNetwork::Load(const std::string& path, int expected_inputs,
                                std::uint32_t expected_feature_set) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "file", "", "cannot open the weight file");
  in.seekg(0, std::ios::end);
  const std::streamoff file_size = in.tellg();
  if (file_size < 0 || static_cast<std::uint64_t>(file_size) > kMaxFileBytes) {
    throw InputError(path, "file", std::to_string(file_size), "not a plausible weight file size");
  }
  in.seekg(0, std::ios::beg);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(file_size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw InputError(path, "file", "", "read failed");

  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError(path, "magic", "", "not an stwp value-network file (expected 'STWPVNET')");
  }
  if (bytes.size() < sizeof kMagic + 8) {
    throw InputError(path, "header", "", "file is truncated inside the header");
  }
  // The hash covers everything before the last 8 bytes.
  const std::size_t body = bytes.size() - 8;
  ByteReader r(bytes, body, path);
  r.Skip(sizeof kMagic);
  const std::uint32_t version = r.U32("version");
  if (version != kVersion) {
    throw InputError(path, "version", std::to_string(version),
                     "unsupported version (this build reads " + std::to_string(kVersion) + ")");
  }
  const std::uint32_t feature_set = r.U32("feature_set");
  if (expected_feature_set != 0 && feature_set != expected_feature_set) {
    throw InputError(path, "feature_set", std::to_string(feature_set),
                     "the network was trained for another joint-state layout (expected " +
                         std::to_string(expected_feature_set) + ")");
  }
  const std::uint32_t num_sizes = r.U32("num_layer_sizes");
  if (num_sizes < 2 || num_sizes > kMaxLayers) {
    throw InputError(path, "num_layer_sizes", std::to_string(num_sizes),
                     "must be in [2, " + std::to_string(kMaxLayers) + "]");
  }
  std::vector<int> sizes;
  std::uint64_t params = 0;
  for (std::uint32_t i = 0; i < num_sizes; ++i) {
    const std::string field = "sizes[" + std::to_string(i) + "]";
    const std::uint32_t s = r.U32(field.c_str());
    if (s < 1 || s > static_cast<std::uint32_t>(kMaxLayerSize)) {
      throw InputError(path, field, std::to_string(s),
                       "layer size must be in [1, " + std::to_string(kMaxLayerSize) + "]");
    }
    if (i > 0)
      params += static_cast<std::uint64_t>(s) * (static_cast<std::uint64_t>(sizes.back()) + 1);
    sizes.push_back(static_cast<int>(s));
  }
  if (sizes.back() != 1) {
    throw InputError(path, "sizes[last]", std::to_string(sizes.back()),
                     "wrong shape: the value network has one output");
  }
  if (expected_inputs > 0 && sizes.front() != expected_inputs) {
    throw InputError(
        path, "sizes[0]", std::to_string(sizes.front()),
        "wrong shape: the joint state has " + std::to_string(expected_inputs) + " features");
  }
  const std::uint64_t expected_body =
      r.pos() + 8ull * (2ull * static_cast<std::uint64_t>(sizes.front()) + params);
  if (body < expected_body) {
    throw InputError(path, "weights", "",
                     "file is truncated: the header's layer shapes need " +
                         std::to_string(expected_body + 8) + " bytes, the file has " +
                         std::to_string(bytes.size()));
  }
  if (body > expected_body) {
    throw InputError(path, "weights", "",
                     "wrong shape: " + std::to_string(body - expected_body) +
                         " bytes more than the header's layer shapes need");
  }
  std::uint64_t stored_hash = 0;
  for (int i = 0; i < 8; ++i) stored_hash |= static_cast<std::uint64_t>(bytes[body + i]) << (8 * i);
  if (stored_hash != Fnv1a(bytes.data(), body)) {
    throw InputError(path, "hash", "", "file is corrupt: content hash does not match");
  }
  ValueNetwork net(sizes, feature_set);
  for (Eigen::Index i = 0; i < net.mean_.size(); ++i) net.mean_(i) = r.F64("input_mean");
  for (Eigen::Index i = 0; i < net.scale_.size(); ++i) net.scale_(i) = r.F64("input_scale");
  for (std::size_t k = 0; k < net.weights_.size(); ++k) {
    for (Eigen::Index i = 0; i < net.weights_[k].rows(); ++i) {
      for (Eigen::Index j = 0; j < net.weights_[k].cols(); ++j) net.weights_[k](i, j) = r.F64("W");
    }
    for (Eigen::Index i = 0; i < net.biases_[k].size(); ++i) net.biases_[k](i) = r.F64("b");
  }
  net.RefreshFloatCopy();
  return net;
}

bool AdamOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "AdamOptions::");
  if (!(learning_rate > 0.0 && std::isfinite(learning_rate))) {
    return fail("learning_rate", learning_rate, "finite and > 0");
  }
  if (!(beta1 >= 0.0 && beta1 < 1.0)) return fail("beta1", beta1, "in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0)) return fail("beta2", beta2, "in [0, 1)");
  if (!(epsilon > 0.0 && std::isfinite(epsilon))) return fail("epsilon", epsilon, "> 0");
  return true;
}

AdamOptimizer::AdamOptimizer(const ValueNetwork& network, AdamOptions options)
    : options_(options), m_(network.ZeroGradient()), v_(network.ZeroGradient()) {
  ValidateOrThrow(options_, "<options>", "AdamOptions");
}

void AdamOptimizer::Step(const NetworkGradient& g, ValueNetwork* network) {
  ++t_;
  const double b1 = options_.beta1, b2 = options_.beta2;
  const double c1 = 1.0 - std::pow(b1, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(b2, static_cast<double>(t_));
  const double lr = options_.learning_rate * std::sqrt(c2) / c1;
  NetworkGradient step = network->ZeroGradient();
  for (std::size_t k = 0; k < g.weights.size(); ++k) {
    m_.weights[k] = b1 * m_.weights[k] + (1.0 - b1) * g.weights[k];
    v_.weights[k] = b2 * v_.weights[k] + (1.0 - b2) * g.weights[k].cwiseAbs2();
    step.weights[k] = m_.weights[k].array() / (v_.weights[k].array().sqrt() + options_.epsilon);
    m_.biases[k] = b1 * m_.biases[k] + (1.0 - b1) * g.biases[k];
    v_.biases[k] = b2 * v_.biases[k] + (1.0 - b2) * g.biases[k].cwiseAbs2();
    step.biases[k] = m_.biases[k].array() / (v_.biases[k].array().sqrt() + options_.epsilon);
  }
  network->Apply(step, -lr);
}

}  // namespace stwp

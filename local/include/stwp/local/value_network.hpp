#pragma once
// The CADRL value network: a small fully connected ReLU network with a linear scalar output,
// inference and training in Eigen (no deep-learning framework).
//
// Weight file format (binary, little-endian; documented in docs/local.md):
//   char[8]  magic "STWPVNET"
//   uint32   version (= 1)
//   uint32   feature set id (which joint-state layout the inputs follow)
//   uint32   L, the number of layer sizes (>= 2; L - 1 weight layers)
//   uint32   sizes[L]            e.g. 14 150 100 100 1; sizes[L-1] must be 1
//   float64  input_mean[sizes[0]], input_scale[sizes[0]]   (x_n = (x - mean) * scale)
//   per layer k = 1..L-1: float64 W[sizes[k]][sizes[k-1]] (row-major), float64 b[sizes[k]]
//   uint64   FNV-1a hash of every preceding byte
// Nothing may follow the hash.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace stwp {

/// Gradient (or any per-parameter quantity) with the shapes of a ValueNetwork's layers.
struct NetworkGradient {
  std::vector<Eigen::MatrixXd> weights;
  std::vector<Eigen::VectorXd> biases;
  void SetZero();
};

class ValueNetwork {
 public:
  /// Default CADRL shape for `inputs` features: inputs-150-100-100-1.
  static std::vector<int> DefaultShape(int inputs);

  ValueNetwork() = default;
  /// Layer sizes from input to output (the last must be 1); weights start at zero.
  /// Throws InputError on fewer than two sizes, a size < 1, or an output size != 1.
  ValueNetwork(const std::vector<int>& sizes, std::uint32_t feature_set);

  /// He-uniform weights, zero biases, from a seeded generator.
  void InitializeRandom(std::uint64_t seed);
  /// Input normalisation x_n = (x - mean) .* scale (identity by default).
  void SetInputNormalization(const Eigen::VectorXd& mean, const Eigen::VectorXd& scale);
  const Eigen::VectorXd& input_mean() const { return mean_; }
  const Eigen::VectorXd& input_scale() const { return scale_; }

  int input_size() const { return sizes_.empty() ? 0 : sizes_.front(); }
  const std::vector<int>& sizes() const { return sizes_; }
  std::uint32_t feature_set() const { return feature_set_; }
  int num_layers() const { return static_cast<int>(weights_.size()); }
  std::size_t num_parameters() const;
  bool empty() const { return weights_.empty(); }

  /// Values of a batch: one sample per column of `inputs` (input_size() rows).
  Eigen::RowVectorXd Evaluate(const Eigen::MatrixXd& inputs) const;
  /// Value of one sample.
  double Evaluate(const Eigen::VectorXd& input) const;
  /// Same as Evaluate(batch) in single precision (the policy's hot path); within ~1e-5.
  Eigen::RowVectorXf EvaluateFast(const Eigen::MatrixXf& inputs) const;

  /// Mean squared error over the batch, sum_i (V(x_i) - y_i)^2 / N, and its gradient with
  /// respect to every weight and bias (backpropagation). `gradient` may be null.
  double Loss(const Eigen::MatrixXd& inputs, const Eigen::RowVectorXd& targets,
              NetworkGradient* gradient) const;

  /// All weights and biases flattened (layer by layer, W row-major then b), for tests.
  Eigen::VectorXd Parameters() const;
  void SetParameters(const Eigen::VectorXd& parameters);
  NetworkGradient ZeroGradient() const;
  /// Flattened like Parameters().
  Eigen::VectorXd Flatten(const NetworkGradient& gradient) const;

  /// Adds `scale * delta` to the parameters.
  void Apply(const NetworkGradient& delta, double scale);

  /// Writes the file format above; throws InputError when the file cannot be written.
  void Save(const std::string& path) const;
  /// Reads and validates a weight file. A missing, truncated, corrupt (hash), malformed or
  /// non-finite file throws InputError naming the file and the problem. When
  /// expected_inputs > 0 or expected_feature_set > 0 the file must match them.
  static ValueNetwork Load(const std::string& path, int expected_inputs = 0,
                           std::uint32_t expected_feature_set = 0);

 private:
  void RefreshFloatCopy();

  std::vector<int> sizes_;
  std::uint32_t feature_set_ = 0;
  Eigen::VectorXd mean_, scale_;
  std::vector<Eigen::MatrixXd> weights_;
  std::vector<Eigen::VectorXd> biases_;
  // Single-precision copies for EvaluateFast(), refreshed whenever parameters change.
  std::vector<Eigen::MatrixXf> weights_f_;
  std::vector<Eigen::VectorXf> biases_f_;
  Eigen::VectorXf mean_f_, scale_f_;
};

struct AdamOptions {
  double learning_rate = 1e-3;  ///< step size
  double beta1 = 0.9;           ///< first-moment decay
  double beta2 = 0.999;         ///< second-moment decay
  double epsilon = 1e-8;        ///< denominator guard
  bool IsValid(std::string* error) const;
};

/// Adam (Kingma and Ba 2015) over a ValueNetwork's parameters.
class AdamOptimizer {
 public:
  AdamOptimizer(const ValueNetwork& network, AdamOptions options);
  /// One update of `network` along -gradient.
  void Step(const NetworkGradient& gradient, ValueNetwork* network);
  void set_learning_rate(double lr) { options_.learning_rate = lr; }
  const AdamOptions& options() const { return options_; }
  std::int64_t steps() const { return t_; }

 private:
  AdamOptions options_;
  NetworkGradient m_, v_;
  std::int64_t t_ = 0;
};

}  // namespace stwp

#include "eq/plugin/torch/train.hpp"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "eq/plugin/torch/network.hpp"

namespace eq::plugin::torch_net {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kEvalBatch = 64;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// `order` shuffled in place by Fisher-Yates, from a splitmix64 stream of `seed`.
void shuffle(std::vector<std::int64_t>& order, std::uint64_t seed) {
  std::uint64_t state = seed;
  for (std::size_t i = order.size(); i > 1; --i) {
    state = splitmix64(state);
    const std::size_t j = static_cast<std::size_t>(state % i);
    std::swap(order[i - 1], order[j]);
  }
}

class Batches {
 public:
  Batches(const TorchTrainSpec& spec, const TorchTrainData& data)
      : m_spec(spec),
        m_per_image(data.per_image),
        m_inputs(
            torch::from_blob(const_cast<float*>(data.inputs),
                             {data.images * data.per_image, spec.channels, spec.height, spec.width},
                             torch::kFloat32)),
        m_orbit(group_order(spec)) {
    for (std::int64_t i = 0; i < data.images; ++i) {
      m_targets.push_back(data.targets ? data.targets[i] : 0);
      if (data.held_out && data.held_out[i])
        m_held_out.push_back(i);
      else
        m_train.push_back(i);
    }
  }

  const std::vector<std::int64_t>& train() const { return m_train; }
  const std::vector<std::int64_t>& held_out() const { return m_held_out; }

  // The logits (B, |G|) of the images `images` (indices into the data).
  at::Tensor logits(torch::jit::Module& module, const std::vector<std::int64_t>& images) const {
    std::vector<std::int64_t> items;
    for (const std::int64_t i : images) {
      for (int e = 0; e < m_per_image; ++e)
        items.push_back(i * m_per_image + e);
    }
    const at::Tensor x = m_inputs.index_select(0, torch::tensor(items, torch::kInt64));
    const at::Tensor out = module.forward({x}).toTensor();
    if (m_spec.kind == kTorchGroupNetwork)
      return out;
    namespace F = torch::nn::functional;
    const at::Tensor features = F::normalize(out, F::NormalizeFuncOptions().dim(1));
    const at::Tensor reference =
        F::normalize(module.attr("reference").toTensor(), F::NormalizeFuncOptions().dim(0));
    return (m_spec.logit_scale * torch::matmul(features, reference))
        .reshape({static_cast<std::int64_t>(images.size()), m_orbit});
  }

  at::Tensor targets(const std::vector<std::int64_t>& images) const {
    std::vector<std::int64_t> t;
    for (const std::int64_t i : images)
      t.push_back(m_targets[static_cast<std::size_t>(i)]);
    return torch::tensor(t, torch::kInt64);
  }

  // Images whose target logit is strictly the largest.
  static std::int64_t hits(const at::Tensor& logits, const at::Tensor& targets) {
    const at::Tensor l = logits.detach();
    const at::Tensor target = l.gather(1, targets.unsqueeze(1));
    const at::Tensor others = l.scatter(1, targets.unsqueeze(1), -INFINITY);
    return (target.squeeze(1) > std::get<0>(others.max(1))).sum().item<std::int64_t>();
  }

  // The identity rate of `images` in eval mode (NaN for none).
  double rate(torch::jit::Module& module, const std::vector<std::int64_t>& images) const {
    if (images.empty())
      return kNaN;
    torch::NoGradGuard no_grad;
    std::int64_t hit = 0;
    for (std::size_t first = 0; first < images.size(); first += kEvalBatch) {
      const std::vector<std::int64_t> part(
          images.begin() + static_cast<std::ptrdiff_t>(first),
          images.begin() +
              static_cast<std::ptrdiff_t>(std::min(images.size(), first + kEvalBatch)));
      hit += hits(logits(module, part), targets(part));
    }
    return double(hit) / double(images.size());
  }

 private:
  const TorchTrainSpec& m_spec;
  int m_per_image;
  at::Tensor m_inputs;
  std::int64_t m_orbit;
  std::vector<std::int64_t> m_targets;
  std::vector<std::int64_t> m_train;
  std::vector<std::int64_t> m_held_out;
};

std::vector<float> reference_of(torch::jit::Module& module, const TorchTrainSpec& spec) {
  if (spec.kind != kTorchReferenceNetwork)
    return {};
  const at::Tensor r = module.attr("reference").toTensor().detach().contiguous();
  return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
}

}  // namespace

std::string save_bytes(torch::jit::Module& module) {
  const bool training = module.is_training();
  module.eval();
  std::ostringstream out;
  module.save(out);
  module.train(training);
  return out.str();
}

Trained train(const TorchTrainSpec& spec, const TorchTrainData& data, TorchProgressFn progress,
              void* context) {
  check_spec(spec);
  if (data.inputs == nullptr || data.images < 1)
    throw std::invalid_argument("no training images");
  const int orbit = group_order(spec);
  if (data.per_image != (spec.kind == kTorchReferenceNetwork ? orbit : 1))
    throw std::invalid_argument("items per image " + std::to_string(data.per_image));
  for (std::int64_t i = 0; data.targets && i < data.images; ++i) {
    if (data.targets[i] < 0 || data.targets[i] >= orbit)
      throw std::invalid_argument("target " + std::to_string(data.targets[i]));
  }
  at::set_num_threads(spec.threads);
  torch::manual_seed(spec.seed);
  Trained out;
  out.module = build(spec);
  out.parameters = parameter_count(out.module);
  const Batches batches(spec, data);
  if (batches.train().empty())
    throw std::invalid_argument("every image is held out");

  std::vector<at::Tensor> parameters;
  for (const at::Tensor& p : out.module.parameters())
    parameters.push_back(p);
  torch::optim::AdamW optimizer(
      parameters, torch::optim::AdamWOptions(spec.learning_rate).weight_decay(spec.weight_decay));
  const auto train_count = static_cast<std::int64_t>(batches.train().size());
  const std::int64_t per_epoch = (train_count + spec.batch - 1) / spec.batch;
  const std::int64_t total = per_epoch * spec.epochs;
  const auto start = std::chrono::steady_clock::now();
  TorchTrainProgress report;
  report.epochs = spec.epochs;
  report.steps_total = total;
  report.loss = kNaN;
  report.train_identity_rate = kNaN;
  report.held_out_identity_rate = kNaN;
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto stop = [&](TorchTrainProgress& p) {
    p.seconds = seconds();
    return progress != nullptr && progress(context, &p) != 0;
  };

  std::int64_t step = 0;
  bool stopped = false;
  out.loss = kNaN;
  for (int epoch = 0; epoch < spec.epochs && !stopped; ++epoch) {
    out.module.train(true);
    std::vector<std::int64_t> order = batches.train();
    shuffle(order, splitmix64(spec.seed) ^ splitmix64(0x5eed0000ULL + std::uint64_t(epoch)));
    double loss_sum = 0;
    std::int64_t hit = 0;
    for (std::int64_t first = 0; first < train_count; first += spec.batch) {
      const std::vector<std::int64_t> part(
          order.begin() + first, order.begin() + std::min(train_count, first + spec.batch));
      const double lr = spec.learning_rate * 0.5 *
                        (1 + std::cos(std::numbers::pi * double(step) / double(total)));
      for (auto& group : optimizer.param_groups())
        static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      optimizer.zero_grad();
      const at::Tensor logits = batches.logits(out.module, part);
      const at::Tensor target = batches.targets(part);
      const at::Tensor loss = torch::nn::functional::cross_entropy(logits, target);
      const double value = loss.item<double>();
      if (!std::isfinite(value)) {
        out.status = kTorchTrainFailed;
        out.epochs_done = epoch;
        out.message = "the training loss is not a finite number (" + std::to_string(value) +
                      ") in epoch " + std::to_string(epoch + 1) + " of " +
                      std::to_string(spec.epochs) + ", step " +
                      std::to_string(first / spec.batch + 1) + " of " + std::to_string(per_epoch);
        return out;
      }
      hit += Batches::hits(logits, target);
      loss.backward();
      optimizer.step();
      loss_sum += value * double(part.size());
      ++step;
      report.steps_done = step;
      if (stop(report)) {
        stopped = true;
        break;
      }
    }
    if (stopped)
      break;
    out.epochs_done = epoch + 1;
    out.loss = loss_sum / double(train_count);
    report.epoch = epoch + 1;
    report.epoch_ended = 1;
    report.loss = out.loss;
    report.train_identity_rate = double(hit) / double(train_count);
    out.module.eval();
    report.held_out_identity_rate = batches.rate(out.module, batches.held_out());
    std::string checkpoint;
    std::vector<float> reference;
    if (spec.checkpoints) {
      checkpoint = save_bytes(out.module);
      reference = reference_of(out.module, spec);
      report.model = checkpoint.data();
      report.model_size = static_cast<std::int64_t>(checkpoint.size());
      report.reference = reference.empty() ? nullptr : reference.data();
    }
    stopped = stop(report);
    report.epoch_ended = 0;
    report.model = nullptr;
    report.model_size = 0;
    report.reference = nullptr;
  }
  if (stopped) {
    out.status = kTorchTrainStopped;
    return out;
  }
  out.module.eval();
  // A network of fields, not activations (0 epochs only: check_spec), has no identity rate.
  const bool rates = spec.kind != kTorchGroupNetwork || spec.pooled;
  out.train_identity_rate = rates ? batches.rate(out.module, batches.train()) : kNaN;
  out.held_out_identity_rate = rates ? batches.rate(out.module, batches.held_out()) : kNaN;
  out.bytes = save_bytes(out.module);
  out.reference = reference_of(out.module, spec);
  out.status = kTorchTrainDone;
  return out;
}

}  // namespace eq::plugin::torch_net

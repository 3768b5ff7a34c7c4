#include "eq/plugin/torch/network.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace eq::plugin::torch_net {
namespace {

constexpr double kRingSigma = 0.6;

// The elements of C_N or D_N in escnn's order, and their products (eq/group.hpp's rules,
// written again here: the plug-in links no eq-tools library).
struct Elements {
  int rotations;
  bool dihedral;

  int order() const { return dihedral ? 2 * rotations : rotations; }
  int turn(int e) const { return e % rotations; }
  bool mirror(int e) const { return e >= rotations; }
  int index(int turn, bool mirror) const { return (mirror ? rotations : 0) + turn; }
  // r^a f^m * r^b f^n = r^(a + (-1)^m b) f^(m xor n).
  int compose(int a, int b) const {
    const int n = rotations;
    const int t = ((turn(a) + (mirror(a) ? -turn(b) : turn(b))) % n + n) % n;
    return index(t, mirror(a) != mirror(b));
  }
  int inverse(int a) const {
    return mirror(a) ? a : index((rotations - turn(a)) % rotations, false);
  }
  // g_j^-1 g_m
  int relative(int j, int m) const { return compose(inverse(j), m); }
};

Elements elements_of(const TorchTrainSpec& spec) {
  return {spec.rotations, spec.dihedral != 0};
}

// How the filters of one quarter (or half, or whole) turn are turned further by the grid.
int grid_turns(int rotations) {
  return rotations % 4 == 0 ? 4 : rotations % 2 == 0 ? 2 : 1;
}

bool pixel_basis(const TorchTrainSpec& spec) {
  return 4 % spec.rotations == 0;  // C1 C2 C4, D1 D2 D4: every element permutes the grid
}

struct Ring {
  double radius;
  int frequency;
  bool sine;
};

std::vector<Ring> steerable_rings(int kernel) {
  std::vector<Ring> rings;
  const int outer = (kernel - 1) / 2;
  for (int radius = 0; radius <= outer; ++radius) {
    const int top = radius;
    for (int m = 0; m <= top; ++m) {
      rings.push_back({double(radius), m, false});
      if (m > 0)
        rings.push_back({double(radius), m, true});
    }
  }
  return rings;
}

// The basis, sampled at the `per_turn` turns of the first grid part: (functions, per_turn * k *
// k), row b holding function b at turn r in columns [r k k, (r + 1) k k).
at::Tensor basis_matrix(const TorchTrainSpec& spec, int& functions) {
  const int k = spec.kernel;
  const int parts = grid_turns(spec.rotations);
  const int per_turn = spec.rotations / parts;
  if (pixel_basis(spec)) {
    functions = k * k;
    return torch::eye(k * k, torch::kFloat32);
  }
  const std::vector<Ring> rings = steerable_rings(k);
  functions = static_cast<int>(rings.size());
  at::Tensor basis = torch::zeros({functions, per_turn * k * k}, torch::kFloat64);
  auto b = basis.accessor<double, 2>();
  const double centre = (k - 1) / 2.0;
  for (int f = 0; f < functions; ++f) {
    const Ring& ring = rings[static_cast<std::size_t>(f)];
    double norm = 0;
    for (int r = 0; r < per_turn; ++r) {
      const double theta = 2 * std::numbers::pi * r / spec.rotations;
      for (int y = 0; y < k; ++y) {
        for (int x = 0; x < k; ++x) {
          const double dx = x - centre, dy = y - centre;
          const double rho = std::hypot(dx, dy);
          if (rho > centre + 0.5)
            continue;
          // The angle as displayed (counter-clockwise from +x, y up); the function turned by
          // theta is the function at phi - theta.
          const double phi = std::atan2(-dy, dx);
          const double radial =
              std::exp(-(rho - ring.radius) * (rho - ring.radius) / (2 * kRingSigma * kRingSigma));
          const double angular = ring.frequency == 0 ? 1.0
                                 : ring.sine         ? std::sin(ring.frequency * (phi - theta))
                                                     : std::cos(ring.frequency * (phi - theta));
          b[f][(r * k + y) * k + x] = radial * angular;
        }
      }
      if (ring.frequency > 0) {
        // A function of frequency m > 0 sums to 0 on the continuous disk, not on the grid,
        // and its samples' sum changes with the turn: removed at every turn, so that no
        // element's filters respond more than another's to a flat input.
        double sum = 0;
        int inside = 0;
        for (int p = 0; p < k * k; ++p) {
          const double dx = p % k - centre, dy = p / k - centre;
          if (std::hypot(dx, dy) <= centre + 0.5) {
            sum += b[f][r * k * k + p];
            ++inside;
          }
        }
        for (int p = 0; p < k * k; ++p) {
          const double dx = p % k - centre, dy = p / k - centre;
          if (std::hypot(dx, dy) <= centre + 0.5)
            b[f][r * k * k + p] -= sum / inside;
        }
      }
      if (r == 0) {
        for (int p = 0; p < k * k; ++p)
          norm += b[f][p] * b[f][p];
      }
    }
    basis[f] /= std::sqrt(norm);
  }
  return basis.to(torch::kFloat32);
}

at::Tensor index_tensor(const std::vector<std::int64_t>& values) {
  return torch::tensor(values, torch::kInt64);
}

std::string shape(std::initializer_list<long> dims) {
  std::string s = "[";
  for (const long d : dims)
    s += (s.size() > 1 ? ", " : "") + std::to_string(d);
  return s + "]";
}

std::string pool_source() {
  return R"(
def pool(self, x: Tensor) -> Tensor:
    kh = 2
    ph = 0
    if x.size(2) % 2 == 1:
        kh = 3
        ph = 1
    kw = 2
    pw = 0
    if x.size(3) % 2 == 1:
        kw = 3
        pw = 1
    return torch.max_pool2d(x, [kh, kw], [2, 2], [ph, pw])
)";
}

// The feature map with every pixel outside the disk inscribed in it set to 0 (the pixels whose
// centre is farther than min(H, W) / 2 from ((W - 1) / 2, (H - 1) / 2), as eq-tools'
// --disk-mask).
std::string disk_source() {
  return R"(
def disk(self, x: Tensor) -> Tensor:
    h = x.size(2)
    w = x.size(3)
    ys = torch.arange(0.0, float(h)) - (h - 1) / 2.0
    xs = torch.arange(0.0, float(w)) - (w - 1) / 2.0
    r = min(h, w) / 2.0
    inside = ys.unsqueeze(1) * ys.unsqueeze(1) + xs.unsqueeze(0) * xs.unsqueeze(0) <= r * r
    return x * inside.to(x.dtype)
)";
}

std::string global_pool(const TorchTrainSpec& spec) {
  return spec.pool_max ? "torch.amax(x, [2, 3])" : "torch.mean(x, [2, 3])";
}

std::string group_source(const TorchTrainSpec& spec, int functions) {
  const Elements g = elements_of(spec);
  const long n = g.order(), k = spec.kernel, f = spec.width_per_layer, c = spec.channels;
  const int parts = grid_turns(spec.rotations);
  const long per_turn = spec.rotations / parts;
  const int pad = spec.kernel / 2;
  std::ostringstream s;
  s << "\ndef transforms(self, c: Tensor) -> Tensor:\n"
    << "    f = torch.matmul(c, self.basis).reshape(" << shape({-1, per_turn, k, k}) << ")\n"
    << "    t = torch.cat([f";
  for (int q = 1; q < parts; ++q)
    s << ", torch.rot90(f, " << q * (4 / parts) << ", [2, 3])";
  s << "], 1)\n";
  if (g.dihedral)
    s << "    t = torch.cat([t, torch.flip(t.index_select(1, self.mirror_index), [3])], 1)\n";
  s << "    return t\n";
  s << "\ndef lift_weight(self, c: Tensor) -> Tensor:\n"
    << "    t = self.transforms(c.reshape(" << shape({-1, functions}) << ")).reshape("
    << shape({f, c, n, k, k}) << ")\n"
    << "    return t.permute([0, 2, 1, 3, 4]).reshape(" << shape({f * n, c, k, k}) << ")\n";
  if (spec.layers > 1) {
    s << "\ndef group_weight(self, c: Tensor) -> Tensor:\n"
      << "    t = self.transforms(c.reshape(" << shape({-1, functions}) << ")).reshape("
      << shape({f, f, n * n, k, k}) << ")\n"
      << "    w = t.index_select(2, self.group_index).reshape(" << shape({f, f, n, n, k, k})
      << ")\n"
      << "    return w.permute([0, 2, 1, 3, 4, 5]).reshape(" << shape({f * n, f * n, k, k})
      << ")\n";
  }
  s << "\ndef output_weight(self) -> Tensor:\n"
    << "    u = self.u.index_select(1, self.relative_index).reshape(" << shape({f, n, n}) << ")\n"
    << "    return u.permute([1, 0, 2]).reshape(" << shape({n, f * n}) << ")\n";
  s << pool_source();
  // Groups with elements off the grid see the inscribed disk only, at every layer: the square's
  // corners and the zero padding around them turn only with the grid's quarter turns.
  const bool disk = !pixel_basis(spec);
  if (disk)
    s << disk_source();
  s << "\ndef forward(self, x: Tensor) -> Tensor:\n";
  if (disk)
    s << "    x = self.disk(x)\n";
  for (int l = 0; l < spec.layers; ++l) {
    const std::string weight =
        l == 0 ? "self.lift_weight(self.c0)" : "self.group_weight(self.c" + std::to_string(l) + ")";
    s << "    x = torch.relu(torch.conv2d(x, " << weight << ", self.b" << l << ".repeat_interleave("
      << n << "), [1, 1], [" << pad << ", " << pad << "]))\n";
    if (disk)
      s << "    x = self.disk(x)\n";
    if (l + 1 < spec.layers)
      s << "    x = self.pool(x)\n";
  }
  if (spec.pooled)
    s << "    return torch.matmul(" << global_pool(spec) << ", self.output_weight().t())\n";
  else
    s << "    return x\n";
  return s.str();
}

std::string reference_source(const TorchTrainSpec& spec) {
  const int pad = spec.kernel / 2;
  std::ostringstream s;
  s << pool_source();
  s << "\ndef forward(self, x: Tensor) -> Tensor:\n";
  for (int l = 0; l < spec.layers; ++l) {
    s << "    x = torch.relu(torch.conv2d(x, self.w" << l << ", self.b" << l << ", [1, 1], [" << pad
      << ", " << pad << "]))\n";
    if (l + 1 < spec.layers)
      s << "    x = self.pool(x)\n";
  }
  s << "    return torch.matmul(" << global_pool(spec) << ", self.wf.t()) + self.bf\n";
  return s.str();
}

at::Tensor parameter(at::Tensor values) {
  return values.set_requires_grad(true);
}

void build_group(torch::jit::Module& m, const TorchTrainSpec& spec) {
  const Elements g = elements_of(spec);
  const long n = g.order(), k = spec.kernel, f = spec.width_per_layer;
  int functions = 0;
  m.register_buffer("basis", basis_matrix(spec, functions));
  std::vector<std::int64_t> group_index, relative_index, mirror_index;
  for (int j = 0; j < n; ++j) {
    for (int e = 0; e < n; ++e) {
      group_index.push_back(g.relative(j, e) * n + j);
      relative_index.push_back(g.relative(j, e));
    }
  }
  for (int t = 0; t < spec.rotations; ++t)
    mirror_index.push_back((spec.rotations - t) % spec.rotations);  // r^t f = f r^-t
  m.register_buffer("group_index", index_tensor(group_index));
  m.register_buffer("relative_index", index_tensor(relative_index));
  if (g.dihedral)
    m.register_buffer("mirror_index", index_tensor(mirror_index));
  // He scaling of the expanded filters: a pixel's variance is about sigma^2 functions / k^2.
  const double per_function = std::sqrt(double(k * k) / functions);
  for (int l = 0; l < spec.layers; ++l) {
    const double fan_in = double(l == 0 ? spec.channels : f * n) * double(k * k);
    const double sigma = std::sqrt(2.0 / fan_in) * per_function;
    const at::Tensor c =
        l == 0 ? torch::randn({f, spec.channels, functions}) : torch::randn({f, f, n, functions});
    m.register_parameter("c" + std::to_string(l), parameter(c * sigma), false);
    m.register_parameter("b" + std::to_string(l), parameter(torch::zeros({f})), false);
  }
  m.register_parameter("u", parameter(torch::randn({f, n}) * std::sqrt(1.0 / double(f * n))),
                       false);
  m.define(group_source(spec, functions));
}

void build_reference(torch::jit::Module& m, const TorchTrainSpec& spec) {
  const long k = spec.kernel, c = spec.width_per_layer;
  for (int l = 0; l < spec.layers; ++l) {
    const long in = l == 0 ? spec.channels : c;
    const double sigma = std::sqrt(2.0 / double(in * k * k));
    m.register_parameter("w" + std::to_string(l), parameter(torch::randn({c, in, k, k}) * sigma),
                         false);
    m.register_parameter("b" + std::to_string(l), parameter(torch::zeros({c})), false);
  }
  m.register_parameter(
      "wf", parameter(torch::randn({spec.features, c}) * std::sqrt(1.0 / double(c))), false);
  m.register_parameter("bf", parameter(torch::zeros({spec.features})), false);
  m.register_parameter("reference", parameter(torch::randn({spec.features})), false);
  m.define(reference_source(spec));
}

}  // namespace

int group_order(const TorchTrainSpec& spec) {
  return elements_of(spec).order();
}

void check_spec(const TorchTrainSpec& spec) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok)
      throw std::invalid_argument(what);
  };
  require(spec.kind == kTorchGroupNetwork || spec.kind == kTorchReferenceNetwork,
          "unknown network kind " + std::to_string(spec.kind));
  require(spec.rotations >= 1 && spec.rotations <= 360,
          "rotations " + std::to_string(spec.rotations) + " (1 to 360)");
  require(spec.channels >= 1 && spec.channels <= 4,
          "input channels " + std::to_string(spec.channels) + " (1 to 4)");
  require(spec.height >= 1 && spec.width >= 1 && spec.height <= 4096 && spec.width <= 4096,
          "input size " + std::to_string(spec.width) + "x" + std::to_string(spec.height));
  require(spec.layers >= 1 && spec.layers <= 8,
          "layers " + std::to_string(spec.layers) + " (1 to 8)");
  require(spec.kernel >= 1 && spec.kernel <= 15 && spec.kernel % 2 == 1,
          "kernel " + std::to_string(spec.kernel) + " (odd, 1 to 15)");
  require(spec.width_per_layer >= 1 && spec.width_per_layer <= 512,
          "width " + std::to_string(spec.width_per_layer) + " (1 to 512)");
  require(spec.kind != kTorchReferenceNetwork || (spec.features >= 2 && spec.features <= 4096),
          "features " + std::to_string(spec.features) + " (2 to 4096)");
  require(spec.epochs >= 0 && spec.epochs <= 100000, "epochs " + std::to_string(spec.epochs));
  require(spec.batch >= 1 && spec.batch <= 65536, "batch " + std::to_string(spec.batch));
  require(std::isfinite(spec.learning_rate) && spec.learning_rate > 0,
          "learning rate " + std::to_string(spec.learning_rate));
  require(std::isfinite(spec.weight_decay) && spec.weight_decay >= 0,
          "weight decay " + std::to_string(spec.weight_decay));
  require(std::isfinite(spec.logit_scale) && spec.logit_scale > 0,
          "logit scale " + std::to_string(spec.logit_scale));
  require(spec.threads >= 1 && spec.threads <= 1024, "threads " + std::to_string(spec.threads));
  require(spec.pooled || spec.epochs == 0, "a network of unpooled fields is not trained");
}

std::string source(const TorchTrainSpec& spec) {
  int functions = 0;
  if (spec.kind == kTorchReferenceNetwork)
    return reference_source(spec);
  basis_matrix(spec, functions);
  return group_source(spec, functions);
}

torch::jit::Module build(const TorchTrainSpec& spec) {
  check_spec(spec);
  torch::jit::Module m(spec.kind == kTorchGroupNetwork ? "__torch__.eq_tools.GroupCNN"
                                                       : "__torch__.eq_tools.ReferenceCNN");
  // nn.Module's flag, which train() and eval() set and torch.jit.load's users read (a module
  // without it counts as being in training mode).
  m.register_attribute("training", c10::BoolType::get(), true);
  if (spec.kind == kTorchGroupNetwork)
    build_group(m, spec);
  else
    build_reference(m, spec);
  m.train(true);
  return m;
}

std::int64_t parameter_count(const torch::jit::Module& module) {
  std::int64_t n = 0;
  for (const at::Tensor& p : module.parameters())
    n += p.numel();
  return n;
}

}  // namespace eq::plugin::torch_net

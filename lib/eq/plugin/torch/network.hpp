#pragma once
// The networks eq_torch_train builds (eq/plugin/torch_abi.hpp), as TorchScript modules: the
// forward pass is TorchScript source compiled by libtorch (torch::jit::Module::define) over
// parameters and buffers registered on the module, so that the module trains from C++ and is
// saved by save() into an archive that torch.jit.load reads.
//
// The group network (kTorchGroupNetwork) for C_N or D_N, G = |G| elements in escnn's order
// (eq/group.hpp: r^k, then r^k f, mirror first):
//   filters    every filter is a linear combination of a basis of k x k functions; the filter
//              of element g is the base filter transformed by g. For C1, C2, C4, D1, D2, D4 the
//              basis is the pixel grid (free filters) and g acts exactly, by torch.rot90 and
//              torch.flip. Otherwise it is a steerable basis (Gaussian rings of radius 0 to
//              (k-1)/2, sigma 0.6, times cos and sin of m phi for m up to 1 + radius, masked to
//              the disk of radius (k-1)/2 + 0.5), sampled analytically at the turns of one
//              quarter (N divisible by 4), one half (N even) or one whole turn, and turned
//              further by quarter or half turns of the grid: the filters of the quarter turns
//              of C4k are exact turns of each other, those of the other elements are the
//              continuous basis turned and sampled.
//   layers     a lifting convolution (input channels to F regular fields, channel f G + j of
//              field f element j: field-major), then group convolutions of F fields to F
//              fields, whose filter from input element m to output element j is the base filter
//              of the relative element g_j^-1 g_m transformed by g_j; a bias per field; zero
//              padding k / 2; ReLU; after every layer but the last a 2 x 2 max pool of stride 2
//              along an even side and 3 x 3 of stride 2 with padding 1 along an odd one, both
//              symmetric about the centre, so that every layer commutes with the grid's quarter
//              turns and mirrors at any square size.
//   output     the mean (or max) over pixels, then a group-equivariant linear map of the F
//              fields to one regular field: a_j = sum_f sum_m u[f, g_j^-1 g_m] p[f, m]. With an
//              input I turned by g, a_j(g . I) = a_{g^-1 j}(I) exactly for the exact elements.
// The reference network (kTorchReferenceNetwork): convolutions of C channels with bias, ReLU
// and the same max pools, the mean over pixels and a linear map to the feature vector; the
// module also holds the reference vector (parameter "reference"), which the training learns.
// Initial weights: He-scaled normal draws from torch's generator (seeded by the caller).

#include <torch/script.h>

#include <cstdint>
#include <string>
#include <vector>

#include "eq/plugin/torch_abi.hpp"

namespace eq::plugin::torch_net {

// Throws std::invalid_argument naming the bad field of `spec`.
void check_spec(const TorchTrainSpec& spec);

// The group's order |G|.
int group_order(const TorchTrainSpec& spec);

// The module of `spec`, its parameters drawn from torch's default generator, in training mode.
torch::jit::Module build(const TorchTrainSpec& spec);

// The number of learned values of a module (its parameters, recursively).
std::int64_t parameter_count(const torch::jit::Module& module);

// The TorchScript source of the module's methods (for messages and tests).
std::string source(const TorchTrainSpec& spec);

}  // namespace eq::plugin::torch_net

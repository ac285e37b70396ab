#include "neuromod/nn/checked_load.h"

#include <sstream>

#include "neuromod/core/error.h"

namespace neuromod::nn {
namespace {

std::string Shape(c10::IntArrayRef sizes) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < sizes.size(); ++i) out << (i ? ", " : "") << sizes[i];
  out << "]";
  return out.str();
}

void CopyChecked(torch::serialize::InputArchive& archive, const std::string& key,
                 torch::Tensor& target, bool is_buffer, const std::string& what,
                 const std::string& path) {
  const torch::Tensor loaded = ReadTensorChecked(archive, key, is_buffer, what, nullptr);
  if (loaded.sizes() != target.sizes()) {
    throw RuntimeFailure(what + ": tensor '" + path + key + "' has shape " + Shape(loaded.sizes()) +
                         " in the checkpoint but " + Shape(target.sizes()) +
                         " in the network this configuration builds (the checkpoint was trained "
                         "with another network size)");
  }
  if (loaded.scalar_type() != target.scalar_type()) {
    throw RuntimeFailure(what + ": tensor '" + path + key + "' has dtype " +
                         std::string(c10::toString(loaded.scalar_type())) +
                         " in the checkpoint but " + c10::toString(target.scalar_type()) +
                         " in the network");
  }
  torch::NoGradGuard no_grad;
  target.copy_(loaded);
}

void Load(torch::nn::Module& module, torch::serialize::InputArchive& archive,
          const std::string& what, const std::string& path) {
  for (auto& p : module.named_parameters(/*recurse=*/false)) {
    CopyChecked(archive, p.key(), p.value(), false, what, path);
  }
  for (auto& b : module.named_buffers(/*recurse=*/false)) {
    CopyChecked(archive, b.key(), b.value(), true, what, path);
  }
  for (const auto& child : module.named_children()) {
    torch::serialize::InputArchive sub;
    bool found = false;
    try {
      found = archive.try_read(child.key(), sub);
    } catch (const c10::Error&) {
      found = false;
    }
    if (!found) {
      throw RuntimeFailure(what + ": submodule '" + path + child.key() +
                           "' is missing from the checkpoint (another network architecture)");
    }
    Load(*child.value(), sub, what, path + child.key() + ".");
  }
}

}  // namespace

torch::Tensor ReadTensorChecked(torch::serialize::InputArchive& archive, const std::string& key,
                                bool is_buffer, const std::string& what,
                                const std::vector<int64_t>* sizes) {
  torch::Tensor t;
  bool found = false;
  try {
    found = archive.try_read(key, t, is_buffer);
  } catch (const c10::Error&) {
    found = false;  // present, but a parameter where a buffer was expected or vice versa
  }
  if (!found || !t.defined()) {
    throw RuntimeFailure(what + ": tensor '" + key + "' is missing from the checkpoint");
  }
  if (sizes != nullptr && t.sizes() != c10::IntArrayRef(*sizes)) {
    throw RuntimeFailure(what + ": tensor '" + key + "' has shape " + Shape(t.sizes()) +
                         "; expected " + Shape(*sizes));
  }
  return t;
}

void LoadModuleChecked(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                       const std::string& what) {
  Load(module, archive, what, "");
}

}  // namespace neuromod::nn

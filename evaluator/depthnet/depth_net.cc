// The depth net's spec; see depth_net.h.
#include "evaluator/depthnet/depth_net.h"

#include <cmath>

#include "core/error.h"
#include "core/option_table.h"

namespace codedvo::depthnet {
namespace {

OptionTable<DepthNetSpec> SpecTable() {
  using O = DepthNetSpec;
  OptionTable<O> t;
  t.Include(
      UNetOptions::Table(), [](O& o) -> UNetOptions& { return o.unet; }, "unet.");
  t.Include(
      DepthLossOptions::Table(), [](O& o) -> DepthLossOptions& { return o.loss; }, "loss.");
  t.Add("learning_rate", &O::learning_rate, "Adam's step size", {"lr"});
  t.Add("seed", &O::seed, "Seed of the initial weights, the batch order and the flips");
  return t;
}

}  // namespace

void DepthNetSpec::Check() const {
  unet.Check();
  loss.Check();
  Ensure(std::isfinite(learning_rate) && learning_rate > 0,
         "depth net: learning_rate must be positive, got " + NumberText(learning_rate));
}

OptionTable<DepthNetSpec> DepthNetSpec::Table() {
  return SpecTable();
}

nlohmann::json DepthNetSpec::ToJson() const {
  return SpecTable().ToJson(*this);
}

DepthNetSpec DepthNetSpec::FromJson(const nlohmann::json& json, const std::string& context) {
  DepthNetSpec spec;
  SpecTable().ReadJson(json, context, &spec);
  spec.Check();
  return spec;
}

}  // namespace codedvo::depthnet

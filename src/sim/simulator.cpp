// Simulator: the configuration each method's navigator gets; the loop itself is in sim_loop.cpp.
#include "glassnav/sim/simulator.hpp"

#include "glassnav/error.hpp"
#include "sim_loop.hpp"

namespace glassnav {

struct Simulator::Impl {
  Scene scene;
  SimulatorConfig config;
  std::optional<Navigator> nav;
  std::optional<ContactBasedNavigator> cb;

  NavigatorConfig navigatorConfig() const {
    NavigatorConfig n = config.navigator;
    n.policy = config.method == SimMethod::Proposed ? config.policy : TouchPolicy::NoContact;
    n.planning.touch.target = defaultTouchTarget(n.policy);  // each method aims as it defines
    n.volumetric.bounds = {scene.bounds.min(), scene.bounds.max()};
    n.detector.max_depth = config.camera.max_range;
    n.detector.min_depth = config.camera.min_range;
    return n;
  }

  RunResult run(const SimProgressFn& progress);
};

Simulator::Simulator(Scene scene, SimulatorConfig config) : impl_(std::make_unique<Impl>()) {
  scene.validate();
  if (scene.goals.empty()) fail("Simulator: scene '", scene.name, "' has no goals");
  config.validate();
  impl_->scene = std::move(scene);
  impl_->config = std::move(config);
  impl_->navigatorConfig().validate();
}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

RunResult Simulator::run(const SimProgressFn& progress) {
  return impl_->run(progress);
}

const VolumetricMap& Simulator::volumetricMap() const {
  if (impl_->nav) return impl_->nav->volumetricMap();
  if (impl_->cb) return impl_->cb->volumetricMap();
  fail("Simulator::volumetricMap: no run yet");
}
const Scene& Simulator::scene() const {
  return impl_->scene;
}
const SimulatorConfig& Simulator::config() const {
  return impl_->config;
}

RunResult Simulator::Impl::run(const SimProgressFn& progress) {
  const NavigatorConfig nc = navigatorConfig();
  nav.reset();
  cb.reset();
  const PinholeIntrinsics& K = config.camera.intrinsics;
  if (config.method == SimMethod::ContactBased)
    cb.emplace(K, config.contactBased(nc));  // the navigator's FlightConfig block, with the scene's bounds
  else
    nav.emplace(K, nc);
  sim_detail::RunLoop loop(scene, config, nc, nav ? &*nav : nullptr, cb ? &*cb : nullptr);
  return loop.run(progress);
}

}  // namespace glassnav

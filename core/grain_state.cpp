#include "core/grain_state.hpp"

namespace jamlab::core {

void GrainState::erase(std::size_t i) {
  const bool shapes = has_shapes();  // before the loop: erasing the last grain empties the shape arrays
  for_each_grain_array(*this, [&](const GrainField& f, auto& v) {
    if (f.presence == Presence::Always || shapes) v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
  });
}

void GrainState::fill_sphere_shapes() {
  const std::size_t n = size();
  semi_axes.resize(n);
  exponent.assign(n, 2.0);
  principal_inertia.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    semi_axes[k] = {radius[k], radius[k], radius[k]};
    principal_inertia[k] = {inertia[k], inertia[k], inertia[k]};
  }
}

void GrainState::reserve(std::size_t n) {
  for_each_grain_array(*this, [&](const GrainField& f, auto& v) {
    if (f.presence == Presence::Always) v.reserve(n);
  });
}

}  // namespace jamlab::core

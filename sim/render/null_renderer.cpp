#include "sim/render/renderer.hpp"

namespace hexapod::render {

ImageView NullRenderer::Render(const Scene& scene, const Camera& camera, FrameSize size) {
  // The same checks as a real renderer, so code tested with this one fails the same way.
  ValidateFrameSize(size);
  camera.Validate();
  pixels_.resize(static_cast<std::size_t>(size.width) * size.height * 4);
  for (std::size_t i = 0; i < pixels_.size(); i += 4) {
    pixels_[i] = fill_.r;
    pixels_[i + 1] = fill_.g;
    pixels_[i + 2] = fill_.b;
    pixels_[i + 3] = fill_.a;
  }
  calls_.push_back({scene.t_s, scene.steps, camera.mode, size});
  return {pixels_.data(), size.width, size.height, true};
}

}  // namespace hexapod::render

#pragma once
// Inside the media plugin: GlRenderer's OSMesa implementation (media/gl_backend.cpp).
#include <memory>
#include <vector>

#include "render/gl/media_plugin.hpp"

namespace render {

std::unique_ptr<GlBackend> makeGlBackend(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                                         const GlRendererOptions& options);

}  // namespace render

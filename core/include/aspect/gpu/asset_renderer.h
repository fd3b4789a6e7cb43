#pragma once
// Draws an exported asset (asset::ImportedAsset) the way its viewers do, through OpenGL 3.3
// core: with the asset's shader (GLSL ES 3.00: desktop GL takes it with ARB_ES3_compatibility,
// as Mesa's does; where it does not, create() says so), as a viewer that knows the
// ASPECT_view_dependent_texture extension draws it, or with its base colour texture alone, as a
// plain glTF viewer does. `aspect render --asset` draws with it, so that an export is checked
// against the image representation it came from.
//
// Every call needs the GL context current that was current at create(); so does destruction.

#include <memory>

#include "aspect/asset/gltf_import.h"
#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"

namespace aspect::gpu {

enum class AssetLook {
  ViewDependent,  // the extension's shader
  BaseColour,     // the fallback texture, unlit
};

class AssetRenderer {
 public:
  // Fails with the GL's message when the asset's shader does not compile or its textures
  // exceed the context's limits.
  static Expected<std::unique_ptr<AssetRenderer>> create(const asset::ImportedAsset& asset);
  ~AssetRenderer();
  AssetRenderer(const AssetRenderer&) = delete;
  AssetRenderer& operator=(const AssetRenderer&) = delete;

  // Linear RGBA, alpha the coverage, each pixel the mean of supersampling^2 subpixels.
  Expected<io::ImageRGBA> render(const camera::Camera& camera, AssetLook look,
                                 int supersampling = 1);

 private:
  AssetRenderer() = default;
  struct Gl;
  std::unique_ptr<Gl> gl_;
};

}  // namespace aspect::gpu

#pragma once
// The renderer: draws a Scene into its colour target (MSAA resolved to RGBA8), which is read
// back for PNGs or blitted to a window's swapchain (window.hpp). One frame in flight.
//
//   auto renderer = Renderer::create({.width = 640, .height = 480});
//   ModelId id = *(*renderer)->add_model(model);
//   scene.characters.push_back({.model = id});
//   (*renderer)->draw(scene);              // optionally with an ImGui callback
//   RgbaImage image = *(*renderer)->read_back();
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "deixis/asset/model.hpp"
#include "deixis/core/error.hpp"
#include "deixis/render/gpu.hpp"
#include "deixis/render/image.hpp"
#include "deixis/render/scene.hpp"

namespace dx::render {

struct RendererOptions {
  GpuOptions gpu;
  uint32_t width = 640;
  uint32_t height = 480;
  bool msaa = true;             // 4x where the device has it
  bool ui = true;               // create the Dear ImGui context and Vulkan backend
  uint32_t shadow_size = 1024;  // shadow map texels per side; 0 disables shadows
  // Levels of detail (BuildLodsJob): the coarsest whose error is under lod_pixel_error pixels
  // on screen (or one shadow-map texel in the shadow pass). 0 always draws the full meshes.
  float lod_pixel_error = 0.5f;
  // Folder of the compiled *.spv; empty: env DEIXIS_SHADER_DIR, else shaders/ next to the
  // executable, else the build tree's shader folder.
  std::string shader_dir;
};

// A model as uploaded: the importer's data minus vertex and pixel arrays, plus what the
// renderer derived (rest-pose joint matrices, bounds).
struct ModelInfo {
  Model model;                            // skeleton, skins, instances, materials, animations
  std::vector<glm::mat4> rest_joint_model;
  glm::vec3 bounds_min{0.0f};             // rest pose, model space
  glm::vec3 bounds_max{0.0f};
  std::vector<std::string> warnings;      // fallbacks taken on upload (flat normals, grey texture, ...)
};

// Called between ImGui::NewFrame and ImGui::Render: build panels with ImGui calls.
using UiCallback = std::function<void()>;

// Extra work for a window frame: wait before drawing, record after the render pass,
// signal when done.
struct FrameHooks {
  VkSemaphore wait = VK_NULL_HANDLE;
  VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSemaphore signal = VK_NULL_HANDLE;
  std::function<void(VkCommandBuffer)> after;  // the colour target is in TRANSFER_SRC layout
};

// What the last draw() recorded.
struct FrameStats {
  uint32_t draws = 0;             // draw calls, both passes
  uint64_t triangles = 0;         // main pass
  uint64_t shadow_triangles = 0;  // shadow pass
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads meshes and textures. Fails on malformed meshes (message names the mesh);
  // recoverable gaps use the fallbacks listed in ModelInfo::warnings.
  Result<ModelId> add_model(const Model& model);
  const ModelInfo& model_info(ModelId id) const;

  // Recreates the colour/depth targets (window resize). Zero sizes are refused.
  Status resize(uint32_t width, uint32_t height);
  uint32_t width() const;
  uint32_t height() const;

  // Draws one frame. `ui` (optional) builds ImGui panels drawn over the scene.
  Status draw(const Scene& scene, const UiCallback* ui = nullptr, const FrameHooks* hooks = nullptr);
  // Waits for the last frame and copies the colour target to memory.
  Result<RgbaImage> read_back();
  // Waits until the GPU has finished the last frame (benchmarks time whole frames with it).
  Status wait();
  const FrameStats& last_frame_stats() const;

  // Set by the window target once ImGui_ImplGlfw is initialised: the platform backend then
  // provides display size, time and input; otherwise the renderer sets size and a 1/60 s step.
  void set_ui_platform(bool has_platform) { ui_platform_ = has_platform; }

  Gpu& gpu();
  VkImage color_image() const;
  VkSampleCountFlagBits samples() const;
  const std::string& device_name() const;

 private:
  Renderer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool ui_platform_ = false;
};

// Joint matrices of `model` at `time_s` of its first animation (or the one named like
// "idle", case-insensitive, when present); the rest pose when it has none.
std::vector<glm::mat4> animate(const ModelInfo& info, double time_s);
// Index of the animation `animate` plays, -1 for none.
int default_animation(const Model& model);

}  // namespace dx::render

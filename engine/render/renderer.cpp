#include "deixis/render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <imgui.h>
#include <imgui_impl_vulkan.h>

#include "deixis/anim/fk.hpp"
#include "deixis/render/skinning.hpp"
#include "deixis/render/ui_panels.hpp"

namespace dx::render {
namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
// 16 bits are plenty over the light frustum's depth and halve the shadow pass's memory traffic.
constexpr VkFormat kShadowFormat = VK_FORMAT_D16_UNORM;
// Per-draw flags (CPU side).
constexpr uint32_t kFlagSelected = 4;
// Fragment and vertex variants: specialization constant 0 of mesh.vert/mesh.frag (common.glsl).
constexpr uint32_t kVariantTextured = 1, kVariantGround = 2, kVariantSelected = 4, kVariantGlossy = 8,
                   kVariantVertexLit = 16, kVariantMask = 31;
// The pipeline cache key: a variant plus the double-sided (no culling) bit.
constexpr uint32_t kKeyDoubleSided = 32, kPipelineKeyMask = 63;
// Materials rougher than this get no specular highlight (it would be broad and faint).
constexpr float kGlossyRoughness = 0.8f;
// Primitives smaller than this are always drawn whole.
constexpr uint32_t kLodMinTriangles = 256;

// The coarsest level of `range` whose error is within `budget` (mesh units).
std::pair<uint32_t, uint32_t> pick_lod(const DrawRange& range, float budget) {
  std::pair<uint32_t, uint32_t> pick{range.first_index, range.index_count};
  for (const DrawLod& lod : range.lods)
    if (lod.error <= budget) pick = {lod.first_index, lod.index_count};
  return pick;
}

float max_scale(const glm::mat4& m) {
  return std::max({glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])), glm::length(glm::vec3(m[2])), 1e-6f});
}
constexpr VkBufferUsageFlags kStreamUsage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

enum class PipelineKind { Mesh, Shadow, Lines };
struct PipelineSpec {
  PipelineKind kind;
  uint32_t variant;
  bool double_sided;
};

struct FrameUniforms {
  glm::mat4 view_proj;
  glm::mat4 light_view_proj;
  glm::vec4 camera_pos;
  glm::vec4 key_dir;
  glm::vec4 key_color;
  glm::vec4 sky;
  glm::vec4 ground;
  glm::vec4 background;
  glm::vec4 params;
};

struct DrawConstants {
  glm::mat4 model;
  glm::vec4 color;
};

struct GpuModel {
  ModelInfo info;
  Buffer positions, attributes;  // vertex streams 0 and 1 (mesh_data.hpp), also read by skin.comp
  Buffer indices;
  std::vector<std::vector<DrawRange>> meshes;  // per Model::meshes entry
  struct VertexRange {
    uint32_t first = 0, count = 0;
  };
  std::vector<VertexRange> mesh_vertices;      // per Model::meshes entry: what skinning covers
  std::vector<GpuImage> textures;
  std::vector<VkDescriptorSet> material_sets;  // per material
  std::vector<uint32_t> material_keys;         // per material: kVariantTextured | kVariantGlossy | kKeyDoubleSided
};

glm::vec3 srgb_to_linear(glm::vec3 c) { return glm::pow(glm::max(c, glm::vec3(0.0f)), glm::vec3(2.2f)); }

std::string default_shader_dir() {
  if (const char* env = std::getenv("DEIXIS_SHADER_DIR"); env && *env) return env;
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const auto beside = self.parent_path() / "shaders";
    if (std::filesystem::exists(beside / "mesh.vert.spv")) return beside.string();
  }
  return DEIXIS_DEFAULT_SHADER_DIR;
}

// Reads a SPIR-V file and checks its header before the driver sees it: a driver may crash on
// garbage, and the user should hear which file is wrong.
Result<std::vector<uint32_t>> read_spirv(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) return make_error("shader {}: cannot open (missing? set --shader-dir or DEIXIS_SHADER_DIR)", path);
  const std::streamsize size = file.tellg();
  if (size < 20 || size % 4 != 0) return make_error("shader {}: not a SPIR-V module ({} bytes)", path, size);
  std::vector<uint32_t> words(size_t(size) / 4);
  file.seekg(0);
  file.read(reinterpret_cast<char*>(words.data()), size);
  if (words[0] != 0x07230203u) return make_error("shader {}: not a SPIR-V module (bad magic number)", path);
  if (words[3] == 0) return make_error("shader {}: not a valid SPIR-V module (id bound 0)", path);
  return words;
}

}  // namespace

struct Renderer::Impl {
  RendererOptions options;
  std::unique_ptr<Gpu> gpu;
  VkDevice device = VK_NULL_HANDLE;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  uint32_t width = 0, height = 0;

  // Targets.
  GpuImage color_msaa, depth, resolve, shadow;
  VkRenderPass main_pass = VK_NULL_HANDLE, shadow_pass = VK_NULL_HANDLE;
  VkFramebuffer framebuffer = VK_NULL_HANDLE, shadow_framebuffer = VK_NULL_HANDLE;

  // Pipelines and resources.
  VkDescriptorSetLayout frame_layout = VK_NULL_HANDLE, material_layout = VK_NULL_HANDLE;
  VkPipelineLayout mesh_layout = VK_NULL_HANDLE;
  VkShaderModule mesh_vert = VK_NULL_HANDLE, mesh_frag = VK_NULL_HANDLE, shadow_vert = VK_NULL_HANDLE,
                 line_vert = VK_NULL_HANDLE, line_frag = VK_NULL_HANDLE, skin_comp = VK_NULL_HANDLE;
  SkinningPass skinning;
  std::array<VkPipeline, kPipelineKeyMask + 1> mesh_pipelines{};  // by key, built on first use
  std::array<VkPipeline, 2> shadow_pipelines{};                  // [double-sided]
  VkPipeline line_pipeline = VK_NULL_HANDLE;
  VkPipeline bound_pipeline = VK_NULL_HANDLE;  // while recording
  FrameStats stats;                            // of the frame being recorded
  VkDescriptorPool pool = VK_NULL_HANDLE, ui_pool = VK_NULL_HANDLE;
  VkDescriptorSet default_material = VK_NULL_HANDLE;
  VkSampler texture_sampler = VK_NULL_HANDLE, shadow_sampler = VK_NULL_HANDLE;
  GpuImage white, grey;

  // Built-in shapes share one vertex/index buffer.
  Buffer shape_positions, shape_attributes, shape_indices;
  std::vector<DrawRange> shape_ranges;  // by Shape

  std::vector<std::unique_ptr<GpuModel>> models;

  // Two frames in flight: the CPU records (and the driver bins) frame N+1 while frame N
  // renders. Each slot owns what the CPU writes per frame; targets are shared, ordered by the
  // render passes' dependencies.
  struct FrameSlot {
    VkCommandBuffer commands = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    bool in_flight = false;
    Buffer uniforms, joints, lines;
    Buffer skinned;  // skin.comp output (PositionNormal), drawn as vertex stream 0
    VkDescriptorSet frame_set = VK_NULL_HANDLE;
  };
  static constexpr size_t kFramesInFlight = 2;
  std::array<FrameSlot, kFramesInFlight> slots;
  size_t next_slot = 0;
  bool ui_ready = false;

  ~Impl();
  Status init(const RendererOptions& options);
  Status create_passes();
  Status create_targets(uint32_t w, uint32_t h);
  void destroy_targets();
  Status create_pipelines();
  VkPipeline build_pipeline(const PipelineSpec& spec);
  VkPipeline mesh_pipeline(uint32_t key);
  void bind(VkCommandBuffer cmd, VkPipeline pipeline);
  void count_draw(uint32_t index_count, bool shadow_pass) {
    ++stats.draws;
    (shadow_pass ? stats.shadow_triangles : stats.triangles) += index_count / 3;
  }
  void bind_shape_streams(VkCommandBuffer cmd) const {
    const VkBuffer streams[2] = {shape_positions.buffer, shape_attributes.buffer};
    const VkDeviceSize offsets[2] = {0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, streams, offsets);
  }
  Result<VkShaderModule> load_shader(const std::string& name);
  Status create_resources();
  Status init_ui();
  Status upload_streams(GpuModel& model, const MeshData& data);
  Status ensure_capacity(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage);
  void write_frame_set(FrameSlot& slot);
  VkDescriptorSet make_material_set(VkImageView view);
  Status wait_slot(FrameSlot& slot);
  Status wait_all();
  glm::mat4 light_matrix(const Scene& scene) const;
  float lod_budget(const Scene& scene, const GpuModel& model, const glm::mat4& transform) const;
  void record_model(VkCommandBuffer cmd, const GpuModel& model, const glm::mat4& transform,
                    const std::vector<glm::mat4>& joint_model, const std::vector<int>& instance_output, VkBuffer skinned,
                    const glm::vec4* tint, uint32_t flags, bool shadow_pass, float lod_budget);
  void record_shape(VkCommandBuffer cmd, Shape shape, const glm::mat4& transform, const glm::vec4& color,
                    uint32_t variant, bool shadow_pass);
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererOptions& options) {
  std::unique_ptr<Renderer> renderer(new Renderer());
  if (Status status = renderer->impl_->init(options); !status) return status.error();
  return renderer;
}

Gpu& Renderer::gpu() { return *impl_->gpu; }
VkImage Renderer::color_image() const { return impl_->resolve.image; }
VkSampleCountFlagBits Renderer::samples() const { return impl_->samples; }
const std::string& Renderer::device_name() const { return impl_->gpu->device_name(); }
uint32_t Renderer::width() const { return impl_->width; }
uint32_t Renderer::height() const { return impl_->height; }
const ModelInfo& Renderer::model_info(ModelId id) const { return impl_->models.at(size_t(id))->info; }

Status Renderer::Impl::init(const RendererOptions& opts) {
  options = opts;
  if (options.width == 0 || options.height == 0)
    return make_error("renderer: size {}x{} is empty", options.width, options.height);
  if (options.shader_dir.empty()) options.shader_dir = default_shader_dir();
  auto created = Gpu::create(options.gpu);
  if (!created) return created.error();
  gpu = std::move(*created);
  device = gpu->device();
  samples = options.msaa ? gpu->max_msaa(VK_SAMPLE_COUNT_4_BIT) : VK_SAMPLE_COUNT_1_BIT;
  if (Status s = create_passes(); !s) return s;
  if (Status s = create_resources(); !s) return s;
  if (Status s = create_pipelines(); !s) return s;
  if (Status s = create_targets(options.width, options.height); !s) return s;
  if (options.ui)
    if (Status s = init_ui(); !s) return s;
  return {};
}

Renderer::Impl::~Impl() {
  if (!gpu) return;
  vkDeviceWaitIdle(device);
  if (ui_ready) {
    ImGui_ImplVulkan_Shutdown();
    ImGui::DestroyContext();
  }
  for (auto& model : models) {
    gpu->destroy(model->positions);
    gpu->destroy(model->attributes);
    gpu->destroy(model->indices);
    for (auto& texture : model->textures) gpu->destroy(texture);
  }
  destroy_targets();
  for (FrameSlot& slot : slots) {
    for (Buffer* b : {&slot.uniforms, &slot.joints, &slot.lines, &slot.skinned}) gpu->destroy(*b);
    if (slot.fence) vkDestroyFence(device, slot.fence, nullptr);
  }
  for (Buffer* b : {&shape_positions, &shape_attributes, &shape_indices}) gpu->destroy(*b);
  for (GpuImage* i : {&white, &grey, &shadow}) gpu->destroy(*i);
  if (shadow_framebuffer) vkDestroyFramebuffer(device, shadow_framebuffer, nullptr);
  for (VkPipeline p : mesh_pipelines)
    if (p) vkDestroyPipeline(device, p, nullptr);
  for (VkPipeline p : {shadow_pipelines[0], shadow_pipelines[1], line_pipeline})
    if (p) vkDestroyPipeline(device, p, nullptr);
  for (VkShaderModule m : {mesh_vert, mesh_frag, shadow_vert, line_vert, line_frag, skin_comp})
    if (m) vkDestroyShaderModule(device, m, nullptr);
  if (mesh_layout) vkDestroyPipelineLayout(device, mesh_layout, nullptr);
  for (VkDescriptorSetLayout l : {frame_layout, material_layout})
    if (l) vkDestroyDescriptorSetLayout(device, l, nullptr);
  for (VkDescriptorPool p : {pool, ui_pool})
    if (p) vkDestroyDescriptorPool(device, p, nullptr);
  for (VkSampler s : {texture_sampler, shadow_sampler})
    if (s) vkDestroySampler(device, s, nullptr);
  for (VkRenderPass p : {main_pass, shadow_pass})
    if (p) vkDestroyRenderPass(device, p, nullptr);
}

Status Renderer::Impl::create_passes() {
  const bool msaa = samples != VK_SAMPLE_COUNT_1_BIT;
  std::vector<VkAttachmentDescription> attachments;
  VkAttachmentDescription color{};
  color.format = kColorFormat;
  color.samples = samples;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  color.finalLayout = msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  attachments.push_back(color);
  VkAttachmentDescription depth_attachment = color;
  depth_attachment.format = kDepthFormat;
  depth_attachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth_attachment.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  attachments.push_back(depth_attachment);
  if (msaa) {
    VkAttachmentDescription resolve_attachment = color;
    resolve_attachment.samples = VK_SAMPLE_COUNT_1_BIT;
    resolve_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    resolve_attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    resolve_attachment.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    attachments.push_back(resolve_attachment);
  }
  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkAttachmentReference resolve_ref{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &color_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  if (msaa) subpass.pResolveAttachments = &resolve_ref;
  VkSubpassDependency dependencies[2]{};
  dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[0].dstSubpass = 0;
  dependencies[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                 VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  dependencies[0].srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                                  VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  dependencies[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
  dependencies[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  dependencies[1].srcSubpass = 0;
  dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependencies[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependencies[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dependencies[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = uint32_t(attachments.size());
  info.pAttachments = attachments.data();
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = dependencies;
  if (vkCreateRenderPass(device, &info, nullptr, &main_pass) != VK_SUCCESS)
    return make_error("vulkan: cannot create the main render pass");

  // Shadow pass: depth only, left readable by the main pass's fragment shader.
  VkAttachmentDescription shadow_attachment{};
  shadow_attachment.format = kShadowFormat;
  shadow_attachment.samples = VK_SAMPLE_COUNT_1_BIT;
  shadow_attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  shadow_attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  shadow_attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  shadow_attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  shadow_attachment.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  shadow_attachment.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
  VkAttachmentReference shadow_ref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription shadow_subpass{};
  shadow_subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  shadow_subpass.pDepthStencilAttachment = &shadow_ref;
  VkSubpassDependency shadow_deps[2]{};
  shadow_deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  shadow_deps[0].dstSubpass = 0;
  shadow_deps[0].srcStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  shadow_deps[0].srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
  shadow_deps[0].dstStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  shadow_deps[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  shadow_deps[1].srcSubpass = 0;
  shadow_deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  shadow_deps[1].srcStageMask = VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  shadow_deps[1].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  shadow_deps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  shadow_deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  VkRenderPassCreateInfo shadow_info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  shadow_info.attachmentCount = 1;
  shadow_info.pAttachments = &shadow_attachment;
  shadow_info.subpassCount = 1;
  shadow_info.pSubpasses = &shadow_subpass;
  shadow_info.dependencyCount = 2;
  shadow_info.pDependencies = shadow_deps;
  if (vkCreateRenderPass(device, &shadow_info, nullptr, &shadow_pass) != VK_SUCCESS)
    return make_error("vulkan: cannot create the shadow render pass");
  return {};
}

Status Renderer::Impl::create_targets(uint32_t w, uint32_t h) {
  width = w;
  height = h;
  const bool msaa = samples != VK_SAMPLE_COUNT_1_BIT;
  const VkImageUsageFlags resolve_usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  auto resolved = gpu->create_image(w, h, kColorFormat, resolve_usage, VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
  if (!resolved) return resolved.error();
  resolve = *resolved;
  if (msaa) {
    auto image = gpu->create_image(w, h, kColorFormat,
                                   VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT, samples,
                                   VK_IMAGE_ASPECT_COLOR_BIT);
    if (!image) return image.error();
    color_msaa = *image;
  }
  auto depth_image = gpu->create_image(w, h, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, samples,
                                       VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!depth_image) return depth_image.error();
  depth = *depth_image;
  std::vector<VkImageView> views = msaa ? std::vector<VkImageView>{color_msaa.view, depth.view, resolve.view}
                                        : std::vector<VkImageView>{resolve.view, depth.view};
  VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  info.renderPass = main_pass;
  info.attachmentCount = uint32_t(views.size());
  info.pAttachments = views.data();
  info.width = w;
  info.height = h;
  info.layers = 1;
  if (vkCreateFramebuffer(device, &info, nullptr, &framebuffer) != VK_SUCCESS)
    return make_error("vulkan: cannot create a {}x{} framebuffer", w, h);
  return {};
}

void Renderer::Impl::destroy_targets() {
  if (framebuffer) vkDestroyFramebuffer(device, framebuffer, nullptr);
  framebuffer = VK_NULL_HANDLE;
  gpu->destroy(color_msaa);
  gpu->destroy(depth);
  gpu->destroy(resolve);
}

Status Renderer::resize(uint32_t width, uint32_t height) {
  if (width == 0 || height == 0) return make_error("renderer: cannot resize to {}x{}", width, height);
  if (width == impl_->width && height == impl_->height) return {};
  if (Status s = impl_->wait_all(); !s) return s;
  vkDeviceWaitIdle(impl_->device);
  impl_->destroy_targets();
  return impl_->create_targets(width, height);
}

Result<VkShaderModule> Renderer::Impl::load_shader(const std::string& name) {
  const std::string path = (std::filesystem::path(options.shader_dir) / (name + ".spv")).string();
  auto words = read_spirv(path);
  if (!words) return words.error();
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = words->size() * 4;
  info.pCode = words->data();
  VkShaderModule module;
  if (vkCreateShaderModule(device, &info, nullptr, &module) != VK_SUCCESS)
    return make_error("shader {}: the driver rejected the module", path);
  return module;
}

Status Renderer::Impl::create_resources() {
  // Descriptor layouts: set 0 per frame (uniforms, joint matrices, shadow map), set 1 per material.
  // (Joint matrices go to skin.comp, not to the draws.)
  VkDescriptorSetLayoutBinding frame_bindings[2]{};
  frame_bindings[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  frame_bindings[1] = {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  layout_info.bindingCount = 2;
  layout_info.pBindings = frame_bindings;
  if (vkCreateDescriptorSetLayout(device, &layout_info, nullptr, &frame_layout) != VK_SUCCESS)
    return make_error("vulkan: cannot create descriptor layouts");
  VkDescriptorSetLayoutBinding material_binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  layout_info.bindingCount = 1;
  layout_info.pBindings = &material_binding;
  if (vkCreateDescriptorSetLayout(device, &layout_info, nullptr, &material_layout) != VK_SUCCESS)
    return make_error("vulkan: cannot create descriptor layouts");
  VkDescriptorSetLayout set_layouts[2] = {frame_layout, material_layout};
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(DrawConstants)};
  VkPipelineLayoutCreateInfo pipeline_layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pipeline_layout.setLayoutCount = 2;
  pipeline_layout.pSetLayouts = set_layouts;
  pipeline_layout.pushConstantRangeCount = 1;
  pipeline_layout.pPushConstantRanges = &push;
  if (vkCreatePipelineLayout(device, &pipeline_layout, nullptr, &mesh_layout) != VK_SUCCESS)
    return make_error("vulkan: cannot create the pipeline layout");

  VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 4},
                                   {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4},
                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1024}};
  VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool_info.maxSets = 1024;
  pool_info.poolSizeCount = 3;
  pool_info.pPoolSizes = sizes;
  if (vkCreateDescriptorPool(device, &pool_info, nullptr, &pool) != VK_SUCCESS)
    return make_error("vulkan: cannot create a descriptor pool");

  VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
  sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  sampler.maxLod = 0.0f;
  if (vkCreateSampler(device, &sampler, nullptr, &texture_sampler) != VK_SUCCESS)
    return make_error("vulkan: cannot create a sampler");
  sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
  sampler.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  sampler.compareEnable = VK_TRUE;
  sampler.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  if (vkCreateSampler(device, &sampler, nullptr, &shadow_sampler) != VK_SUCCESS)
    return make_error("vulkan: cannot create the shadow sampler");

  const uint8_t white_pixel[4] = {255, 255, 255, 255}, grey_pixel[4] = {128, 128, 128, 255};
  auto white_image = gpu->upload_texture(white_pixel, 1, 1);
  if (!white_image) return white_image.error();
  white = *white_image;
  auto grey_image = gpu->upload_texture(grey_pixel, 1, 1);
  if (!grey_image) return grey_image.error();
  grey = *grey_image;

  // Shadow map (1x1 white-cleared when shadows are off, so the shader path stays the same).
  const uint32_t shadow_size = std::max<uint32_t>(options.shadow_size, 1);
  auto shadow_image = gpu->create_image(shadow_size, shadow_size, kShadowFormat,
                                        VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                        VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  if (!shadow_image) return shadow_image.error();
  shadow = *shadow_image;
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = shadow_pass;
  fb.attachmentCount = 1;
  fb.pAttachments = &shadow.view;
  fb.width = fb.height = shadow_size;
  fb.layers = 1;
  if (vkCreateFramebuffer(device, &fb, nullptr, &shadow_framebuffer) != VK_SUCCESS)
    return make_error("vulkan: cannot create the shadow framebuffer");

  for (FrameSlot& slot : slots) {
    auto uniform_buffer = gpu->create_buffer(sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    if (!uniform_buffer) return uniform_buffer.error();
    slot.uniforms = *uniform_buffer;
    if (Status s = ensure_capacity(slot.joints, 256 * sizeof(glm::mat4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT); !s) return s;
    if (Status s = ensure_capacity(slot.lines, 4096 * sizeof(LineVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT); !s) return s;
    if (Status s = ensure_capacity(slot.skinned, 1024 * sizeof(PositionNormal), kStreamUsage); !s) return s;
    VkDescriptorSetAllocateInfo allocate{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    allocate.descriptorPool = pool;
    allocate.descriptorSetCount = 1;
    allocate.pSetLayouts = &frame_layout;
    if (vkAllocateDescriptorSets(device, &allocate, &slot.frame_set) != VK_SUCCESS)
      return make_error("vulkan: cannot allocate descriptor sets");
    write_frame_set(slot);
  }
  default_material = make_material_set(white.view);

  // Shapes.
  MeshData shapes;
  for (Shape shape : {Shape::Box, Shape::Sphere, Shape::Cylinder, Shape::Cone, Shape::Plane}) {
    MeshData one = make_shape(shape);
    DrawRange range{uint32_t(shapes.indices.size()), uint32_t(one.indices.size()), int32_t(shapes.vertices.size()), -1};
    shape_ranges.push_back(range);
    shapes.vertices.insert(shapes.vertices.end(), one.vertices.begin(), one.vertices.end());
    shapes.indices.insert(shapes.indices.end(), one.indices.begin(), one.indices.end());
  }
  const VertexStreams shape_streams = split_streams(shapes.vertices);
  auto positions = gpu->upload_buffer(shape_streams.positions.data(), shape_streams.positions.size() * sizeof(PositionNormal),
                                      VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!positions) return positions.error();
  shape_positions = *positions;
  auto attributes = gpu->upload_buffer(shape_streams.attributes.data(),
                                       shape_streams.attributes.size() * sizeof(VertexAttributes), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!attributes) return attributes.error();
  shape_attributes = *attributes;
  auto ib = gpu->upload_buffer(shapes.indices.data(), shapes.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  if (!ib) return ib.error();
  shape_indices = *ib;

  for (FrameSlot& slot : slots) {
    VkCommandBufferAllocateInfo command_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    command_info.commandPool = gpu->command_pool();
    command_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    command_info.commandBufferCount = 1;
    if (vkAllocateCommandBuffers(device, &command_info, &slot.commands) != VK_SUCCESS)
      return make_error("vulkan: cannot allocate the frame command buffer");
    VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (vkCreateFence(device, &fence_info, nullptr, &slot.fence) != VK_SUCCESS)
      return make_error("vulkan: cannot create a fence");
  }
  return {};
}

Status Renderer::Impl::ensure_capacity(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage) {
  if (buffer.buffer && buffer.size >= bytes) return {};
  VkDeviceSize size = std::max<VkDeviceSize>(bytes, buffer.size * 2);
  gpu->destroy(buffer);  // callers make sure the GPU no longer reads it (its slot was waited for)
  auto created = gpu->create_buffer(size, usage, true);
  if (!created) return created.error();
  buffer = *created;
  return {};
}

void Renderer::Impl::write_frame_set(FrameSlot& slot) {
  VkDescriptorBufferInfo uniform_info{slot.uniforms.buffer, 0, sizeof(FrameUniforms)};
  VkDescriptorImageInfo shadow_info{shadow_sampler, shadow.view, VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet writes[2]{};
  for (VkWriteDescriptorSet& write : writes) {
    write.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    write.dstSet = slot.frame_set;
    write.descriptorCount = 1;
  }
  writes[0].dstBinding = 0;
  writes[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  writes[0].pBufferInfo = &uniform_info;
  writes[1].dstBinding = 2;
  writes[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  writes[1].pImageInfo = &shadow_info;
  vkUpdateDescriptorSets(device, 2, writes, 0, nullptr);
}

VkDescriptorSet Renderer::Impl::make_material_set(VkImageView view) {
  VkDescriptorSetAllocateInfo allocate{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  allocate.descriptorPool = pool;
  allocate.descriptorSetCount = 1;
  allocate.pSetLayouts = &material_layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  if (vkAllocateDescriptorSets(device, &allocate, &set) != VK_SUCCESS) return default_material;
  VkDescriptorImageInfo image{texture_sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  write.dstSet = set;
  write.dstBinding = 0;
  write.descriptorCount = 1;
  write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  write.pImageInfo = &image;
  vkUpdateDescriptorSets(device, 1, &write, 0, nullptr);
  return set;
}

// The shaders' variant is a specialization constant (bits kVariant*), so each pipeline
// carries only the code it runs: CPU rasterisers such as lavapipe execute both sides of every
// branch, and the ground checker or selection glow would cost every pixel otherwise.
VkPipeline Renderer::Impl::build_pipeline(const PipelineSpec& spec) {
  // Stream 0: positions and normals (rigid, or skinned by skin.comp); stream 1: uv.
  const VkVertexInputBindingDescription mesh_bindings[2] = {{0, sizeof(PositionNormal), VK_VERTEX_INPUT_RATE_VERTEX},
                                                            {1, sizeof(VertexAttributes), VK_VERTEX_INPUT_RATE_VERTEX}};
  const VkVertexInputAttributeDescription mesh_attributes[3] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(PositionNormal, position)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(PositionNormal, normal)},
      {2, 1, VK_FORMAT_R32G32_SFLOAT, offsetof(VertexAttributes, uv)}};
  VkVertexInputBindingDescription line_binding{0, sizeof(LineVertex), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription line_attributes[2] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LineVertex, position)},
      {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(LineVertex, color)}};
  const bool lines = spec.kind == PipelineKind::Lines;
  const bool shadow = spec.kind == PipelineKind::Shadow;

  VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  // shadow.vert reads positions only.
  vertex_input.vertexBindingDescriptionCount = lines || shadow ? 1 : 2;
  vertex_input.pVertexBindingDescriptions = lines ? &line_binding : mesh_bindings;
  vertex_input.vertexAttributeDescriptionCount = lines ? 2 : shadow ? 1 : 3;
  vertex_input.pVertexAttributeDescriptions = lines ? line_attributes : mesh_attributes;
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = lines ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  // glTF: single-sided materials are back-face culled; double-sided ones are not, and the
  // fragment shader flips their back-face normals.
  raster.cullMode = spec.double_sided || lines ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  if (shadow) {  // depth bias against acne
    raster.depthBiasEnable = VK_TRUE;
    raster.depthBiasConstantFactor = 1.5f;
    raster.depthBiasSlopeFactor = 2.0f;
  }
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = shadow ? VK_SAMPLE_COUNT_1_BIT : samples;
  VkPipelineDepthStencilStateCreateInfo depth_state{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth_state.depthTestEnable = lines ? VK_FALSE : VK_TRUE;  // lines are drawn over the scene
  depth_state.depthWriteEnable = lines ? VK_FALSE : VK_TRUE;
  depth_state.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState blend_attachment{};
  blend_attachment.colorWriteMask = 0xF;
  if (lines) {
    blend_attachment.blendEnable = VK_TRUE;
    blend_attachment.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend_attachment.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend_attachment.colorBlendOp = VK_BLEND_OP_ADD;
    blend_attachment.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend_attachment.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend_attachment.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blend.attachmentCount = shadow ? 0 : 1;
  blend.pAttachments = &blend_attachment;
  VkDynamicState dynamic_states[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamic_states;

  const uint32_t variant = spec.variant;
  VkSpecializationMapEntry variant_entry{0, 0, sizeof(uint32_t)};
  VkSpecializationInfo specialization{1, &variant_entry, sizeof(variant), &variant};
  VkPipelineShaderStageCreateInfo stages[2]{};
  for (auto& stage : stages) {
    stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    stage.pName = "main";
  }
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = lines ? line_vert : shadow ? shadow_vert : mesh_vert;
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = lines ? line_frag : mesh_frag;
  if (!lines) stages[0].pSpecializationInfo = stages[1].pSpecializationInfo = &specialization;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = shadow ? 1 : 2;  // the shadow pass writes depth only
  info.pStages = stages;
  info.pVertexInputState = &vertex_input;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth_state;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = mesh_layout;
  info.renderPass = shadow ? shadow_pass : main_pass;
  VkPipeline pipeline = VK_NULL_HANDLE;
  if (vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline) != VK_SUCCESS) return VK_NULL_HANDLE;
  return pipeline;
}

Status Renderer::Impl::create_pipelines() {
  const std::pair<const char*, VkShaderModule*> modules[] = {
      {"mesh.vert", &mesh_vert}, {"mesh.frag", &mesh_frag}, {"shadow.vert", &shadow_vert},
      {"line.vert", &line_vert}, {"line.frag", &line_frag}, {"skin.comp", &skin_comp}};
  for (const auto& [name, module] : modules) {
    auto loaded = load_shader(name);
    if (!loaded) return loaded.error();
    *module = *loaded;
  }
  if (Status s = skinning.init(device, skin_comp); !s) return s;
  // The common variants up front (a first frame without hitches); the rest on first use.
  for (uint32_t key : {0u, kVariantVertexLit, kVariantSelected})
    if (!mesh_pipeline(key)) return make_error("vulkan: cannot create the mesh pipeline (variant {})", key);
  shadow_pipelines[0] = build_pipeline({PipelineKind::Shadow, 0, false});
  shadow_pipelines[1] = build_pipeline({PipelineKind::Shadow, 0, true});
  line_pipeline = build_pipeline({PipelineKind::Lines, 0, true});
  if (!shadow_pipelines[0] || !shadow_pipelines[1] || !line_pipeline)
    return make_error("vulkan: cannot create the shadow and line pipelines");
  return {};
}

VkPipeline Renderer::Impl::mesh_pipeline(uint32_t key) {
  VkPipeline& pipeline = mesh_pipelines[key & kPipelineKeyMask];
  if (!pipeline) pipeline = build_pipeline({PipelineKind::Mesh, key & kVariantMask, (key & kKeyDoubleSided) != 0});
  return pipeline;
}

void Renderer::Impl::bind(VkCommandBuffer cmd, VkPipeline pipeline) {
  if (pipeline == bound_pipeline || !pipeline) return;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  bound_pipeline = pipeline;
}

Status Renderer::Impl::init_ui() {
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool_info.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pool_info.maxSets = 16;
  pool_info.poolSizeCount = 1;
  pool_info.pPoolSizes = &size;
  if (vkCreateDescriptorPool(device, &pool_info, nullptr, &ui_pool) != VK_SUCCESS)
    return make_error("vulkan: cannot create the ImGui descriptor pool");
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the user's working directory
  io.DisplaySize = ImVec2(float(width), float(height));
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 4.0f;
  add_ui_fonts(float(height));  // the panels' font and a sharp caption font (ui_panels.hpp)
  ImGui_ImplVulkan_InitInfo init{};
  init.Instance = gpu->instance();
  init.PhysicalDevice = gpu->physical_device();
  init.Device = device;
  init.QueueFamily = gpu->queue_family();
  init.Queue = gpu->queue();
  init.DescriptorPool = ui_pool;
  init.Subpass = 0;
  init.MinImageCount = 2;
  init.ImageCount = 2;
  init.MSAASamples = samples;
  if (!ImGui_ImplVulkan_Init(&init, main_pass)) {
    ImGui::DestroyContext();
    return make_error("imgui: cannot initialise the Vulkan backend");
  }
  ui_ready = true;
  Status status = gpu->submit_now([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return status;
}

Status Renderer::Impl::upload_streams(GpuModel& model, const MeshData& data) {
  auto release = [&] {
    for (Buffer* b : {&model.positions, &model.attributes, &model.indices}) gpu->destroy(*b);
  };
  const VertexStreams streams = split_streams(data.vertices);
  auto positions = gpu->upload_buffer(streams.positions.data(), streams.positions.size() * sizeof(PositionNormal), kStreamUsage);
  if (!positions) return positions.error();
  model.positions = *positions;
  auto attributes =
      gpu->upload_buffer(streams.attributes.data(), streams.attributes.size() * sizeof(VertexAttributes), kStreamUsage);
  if (!attributes) {
    release();
    return attributes.error();
  }
  model.attributes = *attributes;
  auto indices = gpu->upload_buffer(data.indices.data(), data.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  if (!indices) {
    release();
    return indices.error();
  }
  model.indices = *indices;
  return {};
}

Result<ModelId> Renderer::add_model(const Model& model) {
  Impl& r = *impl_;
  auto gpu_model = std::make_unique<GpuModel>();
  ModelInfo& info = gpu_model->info;
  const std::string& file = model.source_path.empty() ? std::string("model") : model.source_path;

  // Meshes: each one's primitives appended to a model-wide buffer. A mesh used by a skinned
  // instance is checked against that skin's joint count.
  std::vector<size_t> mesh_joint_count(model.meshes.size(), 0);
  for (const auto& instance : model.instances)
    if (instance.mesh >= 0 && size_t(instance.mesh) < model.meshes.size() && instance.skin >= 0 &&
        size_t(instance.skin) < model.skins.size())
      mesh_joint_count[size_t(instance.mesh)] = model.skins[size_t(instance.skin)].joints.size();
  MeshData data;
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    std::vector<DrawRange> ranges;
    const uint32_t first_vertex = uint32_t(data.vertices.size());
    for (size_t p = 0; p < model.meshes[m].primitives.size(); ++p) {
      DrawRange range;
      AppendPrimitiveJob job;
      job.primitive = &model.meshes[m].primitives[p];
      job.skin_joint_count = mesh_joint_count[m];
      job.label = fmt::format("{}: mesh '{}' primitive {}", file, model.meshes[m].name, p);
      job.out = &data;
      job.out_range = &range;
      job.warnings = &info.warnings;
      if (Status s = job.Run(); !s) return s.error();
      if (range.index_count >= 3 * kLodMinTriangles) {
        BuildLodsJob lods;
        lods.data = &data;
        lods.range = &range;
        if (Status s = lods.Run(); !s) return make_error("{}: {}", job.label, s.message());
      }
      ranges.push_back(range);
    }
    gpu_model->meshes.push_back(std::move(ranges));
    gpu_model->mesh_vertices.push_back({first_vertex, uint32_t(data.vertices.size()) - first_vertex});
  }
  if (!data.vertices.empty()) {
    if (Status s = r.upload_streams(*gpu_model, data); !s) return s.error();
  }

  // Textures: an image that failed to decode becomes a grey texel (documented fallback).
  std::vector<VkImageView> views;
  for (const dx::Image& image : model.images) {
    const bool decoded = image.width > 0 && image.height > 0 &&
                         image.rgba.size() == size_t(image.width) * size_t(image.height) * 4;
    if (!decoded) {
      info.warnings.push_back(fmt::format("{}: image '{}' has no decoded pixels, using grey", file, image.name));
      views.push_back(r.grey.view);
      continue;
    }
    auto texture = r.gpu->upload_texture(image.rgba.data(), uint32_t(image.width), uint32_t(image.height));
    if (!texture) return texture.error();
    gpu_model->textures.push_back(*texture);
    views.push_back(texture->view);
  }
  for (const Material& material : model.materials) {
    const int t = material.base_color_texture;
    VkImageView view = (t >= 0 && size_t(t) < views.size()) ? views[size_t(t)] : r.white.view;
    gpu_model->material_sets.push_back(view == r.white.view ? r.default_material : r.make_material_set(view));
    gpu_model->material_keys.push_back((view == r.white.view ? 0u : kVariantTextured) |
                                       (material.roughness < kGlossyRoughness ? kVariantGlossy : 0u) |
                                       (material.double_sided ? kKeyDoubleSided : 0u));
  }

  // Keep everything but the bulk arrays.
  info.model = model;
  info.model.meshes.clear();
  for (dx::Image& image : info.model.images) image.rgba.clear();
  Pose rest = Pose::rest(model.skeleton);
  info.rest_joint_model = model_matrices(model.skeleton, rest);
  // Rest-pose bounds: positions are in the bind space of the skin (model space for glTF) or the
  // local space of the instance's joint.
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& instance : model.instances) {
    if (instance.mesh < 0 || size_t(instance.mesh) >= model.meshes.size()) continue;
    glm::mat4 m(1.0f);
    if (instance.skin < 0) {
      const glm::mat4 joint = (instance.joint >= 0 && size_t(instance.joint) < info.rest_joint_model.size())
                                  ? info.rest_joint_model[size_t(instance.joint)] : glm::mat4(1.0f);
      m = joint * instance.local;
    }
    for (const auto& primitive : model.meshes[size_t(instance.mesh)].primitives)
      for (const auto& p : primitive.positions) {
        const glm::vec3 w(m * glm::vec4(p, 1.0f));
        lo = glm::min(lo, w);
        hi = glm::max(hi, w);
      }
  }
  if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);
  info.bounds_min = lo;
  info.bounds_max = hi;
  r.models.push_back(std::move(gpu_model));
  return ModelId(r.models.size() - 1);
}

Status Renderer::Impl::wait_slot(FrameSlot& slot) {
  if (!slot.in_flight) return {};
  slot.in_flight = false;
  const VkResult result = vkWaitForFences(device, 1, &slot.fence, VK_TRUE, 10'000'000'000ull);
  if (result != VK_SUCCESS) return make_error("vulkan: frame on '{}' did not finish: {}", gpu->device_name(), vk_result_name(result));
  vkResetFences(device, 1, &slot.fence);
  return {};
}

Status Renderer::Impl::wait_all() {
  for (size_t i = 0; i < kFramesInFlight; ++i)  // oldest first
    if (Status s = wait_slot(slots[(next_slot + i) % kFramesInFlight]); !s) return s;
  return {};
}

Status Renderer::wait() { return impl_->wait_all(); }
const FrameStats& Renderer::last_frame_stats() const { return impl_->stats; }

// Orthographic light frustum around what is drawn, so the shadow map covers the scene tightly.
glm::mat4 Renderer::Impl::light_matrix(const Scene& scene) const {
  glm::vec3 lo(-1.0f, 0.0f, -1.0f), hi(1.0f, 2.0f, 1.0f);
  auto grow = [&](const glm::mat4& m, glm::vec3 a, glm::vec3 b) {
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 corner((i & 1) ? b.x : a.x, (i & 2) ? b.y : a.y, (i & 4) ? b.z : a.z);
      const glm::vec3 w(m * glm::vec4(corner, 1.0f));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  };
  for (const auto& c : scene.characters)
    if (c.visible && c.model >= 0 && size_t(c.model) < models.size())
      grow(c.transform, models[size_t(c.model)]->info.bounds_min - glm::vec3(0.3f), models[size_t(c.model)]->info.bounds_max + glm::vec3(0.3f));
  // Scenery (floor, walls) receives shadows but does not cast them: the frustum then covers
  // only what casts, which keeps the shadow map sharp and cheap to fill.
  for (const auto& o : scene.objects)
    if (o.visible && o.selectable) grow(o.transform, o.local_min, o.local_max);
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 0.5f);
  const glm::vec3 dir = glm::normalize(scene.lighting.key_direction);
  const glm::vec3 up = std::abs(dir.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  const glm::mat4 view = glm::lookAt(centre - dir * radius * 2.0f, centre, up);
  glm::mat4 projection = glm::ortho(-radius, radius, -radius, radius, 0.0f, radius * 4.0f);
  glm::mat4 to_vulkan(1.0f);
  to_vulkan[2][2] = 0.5f;
  to_vulkan[3][2] = 0.5f;
  return to_vulkan * projection * view;
}

// World-space error allowed for `model` this frame: lod_pixel_error pixels at the distance of
// its bounds' nearest point to the camera.
float Renderer::Impl::lod_budget(const Scene& scene, const GpuModel& model, const glm::mat4& transform) const {
  if (options.lod_pixel_error <= 0.0f) return 0.0f;
  const glm::vec3 centre(transform * glm::vec4(0.5f * (model.info.bounds_min + model.info.bounds_max), 1.0f));
  const float radius = 0.5f * glm::length(model.info.bounds_max - model.info.bounds_min) * max_scale(transform);
  const float distance = std::max(glm::length(scene.camera.position - centre) - radius, scene.camera.near_m);
  const float pixels_per_metre = float(height) / (2.0f * std::tan(glm::radians(scene.camera.fov_y_deg) * 0.5f) * distance);
  return options.lod_pixel_error / pixels_per_metre;
}

void Renderer::Impl::record_model(VkCommandBuffer cmd, const GpuModel& model, const glm::mat4& transform,
                                  const std::vector<glm::mat4>& joints, const std::vector<int>& instance_output,
                                  VkBuffer skinned, const glm::vec4* tint, uint32_t flags, bool shadow_pass,
                                  float lod_budget) {
  if (!model.positions.buffer) return;
  vkCmdBindIndexBuffer(cmd, model.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  const Model& m = model.info.model;
  for (size_t i = 0; i < m.instances.size(); ++i) {
    const MeshInstance& instance = m.instances[i];
    if (instance.mesh < 0 || size_t(instance.mesh) >= model.meshes.size()) continue;
    // Skinned instances draw skin.comp's output (already in model space); rigid ones their
    // own positions, placed by their joint.
    const int output = i < instance_output.size() ? instance_output[i] : -1;
    const VkBuffer streams[2] = {output >= 0 ? skinned : model.positions.buffer, model.attributes.buffer};
    const VkDeviceSize offsets[2] = {0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, streams, offsets);
    const int32_t rebase = output >= 0 ? output - int32_t(model.mesh_vertices[size_t(instance.mesh)].first) : 0;
    DrawConstants constants{};
    if (output >= 0) {
      constants.model = transform;
    } else {
      const glm::mat4 joint = (instance.joint >= 0 && size_t(instance.joint) < joints.size()) ? joints[size_t(instance.joint)] : glm::mat4(1.0f);
      constants.model = transform * joint * instance.local;
    }
    for (const DrawRange& range : model.meshes[size_t(instance.mesh)]) {
      VkDescriptorSet set = default_material;
      uint32_t key = 0;
      constants.color = glm::vec4(1.0f);
      if (range.material >= 0 && size_t(range.material) < m.materials.size()) {
        set = model.material_sets[size_t(range.material)];
        key = model.material_keys[size_t(range.material)];
        constants.color = m.materials[size_t(range.material)].base_color_factor;
      }
      if (tint) constants.color *= *tint;
      if (shadow_pass) {
        bind(cmd, shadow_pipelines[(key & kKeyDoubleSided) ? 1 : 0]);
      } else {
        bind(cmd, mesh_pipeline(key | ((flags & kFlagSelected) ? kVariantSelected : 0u)));
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, mesh_layout, 1, 1, &set, 0, nullptr);
      }
      vkCmdPushConstants(cmd, mesh_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(constants), &constants);
      // lod_budget is in world units; the levels' errors are in the mesh's.
      const auto [first, count] = pick_lod(range, lod_budget / max_scale(constants.model));
      vkCmdDrawIndexed(cmd, count, 1, first, range.vertex_offset + rebase, 0);
      count_draw(count, shadow_pass);
    }
  }
}

void Renderer::Impl::record_shape(VkCommandBuffer cmd, Shape shape, const glm::mat4& transform, const glm::vec4& color,
                                  uint32_t variant, bool shadow_pass) {
  bind(cmd, shadow_pass ? shadow_pipelines[0] : mesh_pipeline(variant));
  const DrawRange& range = shape_ranges[size_t(shape)];
  DrawConstants constants{transform, color};
  vkCmdPushConstants(cmd, mesh_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(constants), &constants);
  vkCmdDrawIndexed(cmd, range.index_count, 1, range.first_index, range.vertex_offset, 0);
  count_draw(range.index_count, shadow_pass);
}

Status Renderer::draw(const Scene& scene, const UiCallback* ui, const FrameHooks* hooks) {
  Impl& r = *impl_;
  Impl::FrameSlot& slot = r.slots[r.next_slot];
  if (Status s = r.wait_slot(slot); !s) return s;

  // Joint matrices of every skin of every drawn model: joint_model * inverse_bind.
  struct ModelDraw {
    const GpuModel* model;
    const std::vector<glm::mat4>* joint_model;  // rigid instances follow these joints too
    glm::mat4 transform;
    std::vector<int> skin_offsets;
    glm::vec4 tint;
    uint32_t flags;
    bool use_tint;
    std::vector<int> instance_output;  // per instance: its first vertex in slot.skinned, -1 rigid
  };
  std::vector<ModelDraw> draws;
  std::vector<glm::mat4> skin_matrices;
  std::vector<std::pair<const GpuModel*, SkinJob>> skin_jobs;
  uint32_t skinned_vertices = 0;
  auto add_draw = [&](ModelId id, const glm::mat4& transform, const std::vector<glm::mat4>* pose, const glm::vec4* tint,
                      uint32_t flags) {
    if (id < 0 || size_t(id) >= r.models.size()) return;
    const GpuModel& model = *r.models[size_t(id)];
    const auto& joint_model = (pose && !pose->empty()) ? *pose : model.info.rest_joint_model;
    ModelDraw d{&model, &joint_model, transform, {}, tint ? *tint : glm::vec4(1.0f), flags, tint != nullptr};
    for (const Skin& skin : model.info.model.skins) {
      d.skin_offsets.push_back(int(skin_matrices.size()));
      for (size_t k = 0; k < skin.joints.size(); ++k) {
        const int joint = skin.joints[k];
        const glm::mat4 jm = (joint >= 0 && size_t(joint) < joint_model.size()) ? joint_model[size_t(joint)] : glm::mat4(1.0f);
        skin_matrices.push_back(jm * (k < skin.inverse_bind.size() ? skin.inverse_bind[k] : glm::mat4(1.0f)));
      }
    }
    for (const MeshInstance& instance : model.info.model.instances) {
      const bool skinned = instance.skin >= 0 && size_t(instance.skin) < d.skin_offsets.size() && instance.mesh >= 0 &&
                           size_t(instance.mesh) < model.mesh_vertices.size();
      d.instance_output.push_back(skinned ? int(skinned_vertices) : -1);
      if (!skinned) continue;
      const auto& range = model.mesh_vertices[size_t(instance.mesh)];
      skin_jobs.push_back({&model, SkinJob{range.first, range.count, uint32_t(d.skin_offsets[size_t(instance.skin)]),
                                                   skinned_vertices}});
      skinned_vertices += range.count;
    }
    draws.push_back(std::move(d));
  };
  for (const auto& c : scene.characters)
    if (c.visible) add_draw(c.model, c.transform, &c.joint_model, nullptr, 0);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDraw& o = scene.objects[i];
    if (!o.visible || o.model < 0) continue;
    const glm::vec4 tint = o.color;
    add_draw(o.model, o.transform, nullptr, &tint, int(i) == scene.selected ? kFlagSelected : 0);
  }
  if (Status s = r.ensure_capacity(slot.joints, std::max<size_t>(skin_matrices.size(), 1) * sizeof(glm::mat4),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT); !s)
    return s;
  if (Status s = r.ensure_capacity(slot.skinned, std::max<size_t>(skinned_vertices, 1) * sizeof(PositionNormal), kStreamUsage); !s)
    return s;
  if (!skin_matrices.empty()) std::memcpy(slot.joints.mapped, skin_matrices.data(), skin_matrices.size() * sizeof(glm::mat4));

  // Debug lines of the enabled layers, plus the selected object's bounds.
  std::vector<LineVertex> line_vertices;
  for (size_t layer = 0; layer < DebugDraw::kLayers; ++layer)
    if (scene.debug.enabled[layer])
      line_vertices.insert(line_vertices.end(), scene.debug.lines[layer].begin(), scene.debug.lines[layer].end());
  if (scene.selected >= 0 && size_t(scene.selected) < scene.objects.size() && scene.debug.enabled[size_t(DebugLayer::Bounds)]) {
    const ObjectDraw& o = scene.objects[size_t(scene.selected)];
    DebugDraw box;
    const glm::vec3 size = o.local_max - o.local_min, centre = 0.5f * (o.local_max + o.local_min);
    box.box(o.transform * glm::translate(glm::mat4(1.0f), centre) * glm::scale(glm::mat4(1.0f), size * 1.04f),
            glm::vec4(1.0f, 0.8f, 0.2f, 1.0f));
    const auto& v = box.lines[size_t(DebugLayer::Bounds)];
    line_vertices.insert(line_vertices.end(), v.begin(), v.end());
  }
  if (Status s = r.ensure_capacity(slot.lines, std::max<size_t>(line_vertices.size(), 1) * sizeof(LineVertex),
                                   VK_BUFFER_USAGE_VERTEX_BUFFER_BIT); !s)
    return s;
  if (!line_vertices.empty()) std::memcpy(slot.lines.mapped, line_vertices.data(), line_vertices.size() * sizeof(LineVertex));

  // Frame uniforms.
  const Lighting& light = scene.lighting;
  FrameUniforms u{};
  u.view_proj = scene.camera.projection(float(r.width) / float(r.height)) * scene.camera.view();
  u.light_view_proj = r.light_matrix(scene);
  // One shadow-map texel, in world units (the light's projection is orthographic: its x row
  // scales by 1 / half-width).
  const float shadow_budget = r.options.lod_pixel_error <= 0.0f ? 0.0f
      : 2.0f / std::max(glm::length(glm::vec3(u.light_view_proj[0][0], u.light_view_proj[1][0], u.light_view_proj[2][0])), 1e-6f) /
            float(std::max<uint32_t>(r.options.shadow_size, 1));
  u.camera_pos = glm::vec4(scene.camera.position, 1.0f);
  u.key_dir = glm::vec4(glm::normalize(light.key_direction), 0.0f);
  // Lambertian BRDF albedo / pi, as glTF and Filament define light intensity.
  u.key_color = glm::vec4(light.key_color * light.key_intensity / kPi, 0.0f);
  u.sky = glm::vec4(light.sky_color * light.ambient_intensity, 0.0f);
  u.ground = glm::vec4(light.ground_color * light.ambient_intensity, 0.0f);
  u.background = glm::vec4(srgb_to_linear(light.background), 1.0f);  // the clear colour, linear
  u.params = glm::vec4(1.0f / float(std::max<uint32_t>(r.options.shadow_size, 1)), scene.ground_size * 0.5f, 0.0f, 0.0f);
  std::memcpy(slot.uniforms.mapped, &u, sizeof(u));

  // ImGui draw data is built before recording (it only touches CPU state).
  ImDrawData* ui_data = nullptr;
  if (ui && r.ui_ready) {
    ImGuiIO& io = ImGui::GetIO();
    if (!ui_platform_) {
      io.DisplaySize = ImVec2(float(r.width), float(r.height));
      io.DeltaTime = 1.0f / 60.0f;
    }
    ImGui_ImplVulkan_NewFrame();
    ImGui::NewFrame();
    (*ui)();
    ImGui::Render();
    ui_data = ImGui::GetDrawData();
  }

  VkCommandBuffer cmd = slot.commands;
  vkResetCommandBuffer(cmd, 0);
  r.bound_pipeline = VK_NULL_HANDLE;
  r.stats = {};
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(cmd, &begin);
  const VkDeviceSize zero = 0;

  // Skinning, once for both passes.
  if (!skin_jobs.empty()) {
    r.skinning.bind(cmd);
    for (const auto& [model, job] : skin_jobs)
      r.skinning.dispatch(cmd, {slot.joints.buffer, slot.skinned.buffer, model->positions.buffer, model->attributes.buffer}, job);
    SkinningPass::barrier_to_vertex_input(cmd);
  }

  // Shadow pass.
  {
    VkClearValue clear{};
    clear.depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass.renderPass = r.shadow_pass;
    pass.framebuffer = r.shadow_framebuffer;
    pass.renderArea.extent = {r.shadow.width, r.shadow.height};
    pass.clearValueCount = 1;
    pass.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
    if (r.options.shadow_size > 0) {
      VkViewport viewport{0, 0, float(r.shadow.width), float(r.shadow.height), 0, 1};
      VkRect2D scissor{{0, 0}, {r.shadow.width, r.shadow.height}};
      vkCmdSetViewport(cmd, 0, 1, &viewport);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.mesh_layout, 0, 1, &slot.frame_set, 0, nullptr);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.mesh_layout, 1, 1, &r.default_material, 0, nullptr);
      for (const ModelDraw& d : draws) r.record_model(cmd, *d.model, d.transform, *d.joint_model, d.instance_output, slot.skinned.buffer, nullptr, d.flags, true,
                       shadow_budget);
      r.bind_shape_streams(cmd);
      vkCmdBindIndexBuffer(cmd, r.shape_indices.buffer, 0, VK_INDEX_TYPE_UINT32);
      for (const auto& o : scene.objects)
        if (o.visible && o.selectable && o.model < 0) r.record_shape(cmd, o.shape, o.transform, glm::vec4(1.0f), 0, true);
    }
    vkCmdEndRenderPass(cmd);
  }

  // Main pass.
  VkClearValue clears[3]{};
  clears[0].color = {{light.background.x, light.background.y, light.background.z, 1.0f}};
  clears[1].depthStencil = {1.0f, 0};
  clears[2].color = clears[0].color;
  VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  pass.renderPass = r.main_pass;
  pass.framebuffer = r.framebuffer;
  pass.renderArea.extent = {r.width, r.height};
  pass.clearValueCount = r.samples != VK_SAMPLE_COUNT_1_BIT ? 3 : 2;
  pass.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport viewport{0, 0, float(r.width), float(r.height), 0, 1};
  VkRect2D scissor{{0, 0}, {r.width, r.height}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.mesh_layout, 0, 1, &slot.frame_set, 0, nullptr);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.mesh_layout, 1, 1, &r.default_material, 0, nullptr);
  // Roughly front to back, so early depth tests skip shading what is hidden: characters and
  // models, then selectable objects, then scenery (walls, floor), then the ground.
  for (const ModelDraw& d : draws)
    r.record_model(cmd, *d.model, d.transform, *d.joint_model, d.instance_output, slot.skinned.buffer,
                   d.use_tint ? &d.tint : nullptr, d.flags, false, r.lod_budget(scene, *d.model, d.transform));
  r.bind_shape_streams(cmd);
  vkCmdBindIndexBuffer(cmd, r.shape_indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  for (bool scenery : {false, true})
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const ObjectDraw& o = scene.objects[i];
      if (!o.visible || o.model >= 0 || o.selectable == scenery) continue;
      r.record_shape(cmd, o.shape, o.transform, o.color, int(i) == scene.selected ? kVariantSelected : kVariantVertexLit,
                     false);
    }
  if (scene.ground) {
    const glm::mat4 ground = glm::scale(glm::mat4(1.0f), glm::vec3(scene.ground_size, 1.0f, scene.ground_size));
    r.record_shape(cmd, Shape::Plane, ground, glm::vec4(srgb_to_linear(glm::vec3(0.72f, 0.7f, 0.66f)), 1.0f), kVariantGround,
                   false);
  }
  if (!line_vertices.empty()) {
    r.bind(cmd, r.line_pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.mesh_layout, 0, 1, &slot.frame_set, 0, nullptr);
    vkCmdBindVertexBuffers(cmd, 0, 1, &slot.lines.buffer, &zero);
    vkCmdDraw(cmd, uint32_t(line_vertices.size()), 1, 0, 0);
  }
  if (ui_data) ImGui_ImplVulkan_RenderDrawData(ui_data, cmd);
  vkCmdEndRenderPass(cmd);
  if (hooks && hooks->after) hooks->after(cmd);
  vkEndCommandBuffer(cmd);

  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  if (hooks && hooks->wait) {
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &hooks->wait;
    submit.pWaitDstStageMask = &hooks->wait_stage;
  }
  if (hooks && hooks->signal) {
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &hooks->signal;
  }
  if (VkResult result = vkQueueSubmit(r.gpu->queue(), 1, &submit, slot.fence); result != VK_SUCCESS)
    return make_error("vulkan: submit on '{}' failed: {}", r.gpu->device_name(), vk_result_name(result));
  slot.in_flight = true;
  r.next_slot = (r.next_slot + 1) % Impl::kFramesInFlight;
  return {};
}

Result<RgbaImage> Renderer::read_back() {
  Impl& r = *impl_;
  if (Status s = r.wait_all(); !s) return s.error();
  const VkDeviceSize size = VkDeviceSize(r.width) * r.height * 4;
  auto staging = r.gpu->create_buffer(size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (!staging) return staging.error();
  Status status = r.gpu->submit_now([&](VkCommandBuffer cmd) {
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {r.width, r.height, 1};
    vkCmdCopyImageToBuffer(cmd, r.resolve.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging->buffer, 1, &copy);
  });
  RgbaImage image;
  if (status) {
    image.width = r.width;
    image.height = r.height;
    const auto* bytes = static_cast<const uint8_t*>(staging->mapped);
    image.pixels.assign(bytes, bytes + size);
    for (size_t i = 3; i < image.pixels.size(); i += 4) image.pixels[i] = 255;  // opaque PNGs
  }
  r.gpu->destroy(*staging);
  if (!status) return status.error();
  return image;
}

int default_animation(const Model& model) {
  if (model.animations.empty()) return -1;
  for (size_t i = 0; i < model.animations.size(); ++i) {
    std::string name = model.animations[i].name;
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name == "idle" || name.ends_with("|idle") || name.ends_with("_idle")) return int(i);
  }
  return 0;
}

std::vector<glm::mat4> animate(const ModelInfo& info, double time_s) {
  const int index = default_animation(info.model);
  if (index < 0) return info.rest_joint_model;
  const Motion& motion = info.model.animations[size_t(index)];
  if (motion.joint_count != info.model.skeleton.size() || motion.frame_count() == 0) return info.rest_joint_model;
  const double duration = motion.duration();
  const double t = duration > 0.0 ? std::fmod(std::max(time_s, 0.0), duration) : 0.0;
  return model_matrices(info.model.skeleton, sample(motion, t));
}

}  // namespace dx::render

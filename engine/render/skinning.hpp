#pragma once
// Linear blend skinning on the device (shaders/skin.comp), once per frame per skinned mesh
// instance. The shadow and main passes then draw the output like rigid vertices.
#include <vulkan/vulkan.h>

#include "deixis/core/error.hpp"

namespace dx::render {

// One dispatch: vertices [first_vertex, first_vertex + vertex_count) of a model's streams,
// skinned with joint matrices from first_joint, written from first_output on.
struct SkinJob {
  uint32_t first_vertex = 0;
  uint32_t vertex_count = 0;
  uint32_t first_joint = 0;
  uint32_t first_output = 0;
};

// The buffers a dispatch reads and writes (skin.comp's set 0, bindings 0-3).
struct SkinBuffers {
  VkBuffer joints = VK_NULL_HANDLE;      // mat4 joint_model * inverse_bind, per frame
  VkBuffer output = VK_NULL_HANDLE;      // PositionNormal, per frame
  VkBuffer positions = VK_NULL_HANDLE;   // the model's rest PositionNormal stream
  VkBuffer attributes = VK_NULL_HANDLE;  // the model's VertexAttributes stream
};

class SkinningPass {
 public:
  SkinningPass() = default;
  SkinningPass(const SkinningPass&) = delete;
  SkinningPass& operator=(const SkinningPass&) = delete;
  ~SkinningPass();

  // `shader` stays owned by the caller. Needs VK_KHR_push_descriptor (see skinning.cpp).
  Status init(VkDevice device, VkShaderModule shader);
  void bind(VkCommandBuffer cmd) const;
  void dispatch(VkCommandBuffer cmd, const SkinBuffers& buffers, const SkinJob& job) const;
  // Makes the skinned output visible to the vertex input of the draws that follow.
  static void barrier_to_vertex_input(VkCommandBuffer cmd);

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_set_ = nullptr;
};

}  // namespace dx::render

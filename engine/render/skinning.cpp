#include "deixis/render/skinning.hpp"

namespace dx::render {
namespace {

constexpr uint32_t kGroupSize = 64;  // local_size_x of skin.comp
constexpr uint32_t kBindings = 4;

}  // namespace

SkinningPass::~SkinningPass() {
  if (!device_) return;
  if (pipeline_) vkDestroyPipeline(device_, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
}

// The buffers are pushed with each dispatch (VK_KHR_push_descriptor) rather than bound as
// descriptor sets: besides saving a set per model and frame, binding compute descriptor sets
// crashed lavapipe (Mesa 22.3, Debian 12) in its command execution thread.
Status SkinningPass::init(VkDevice device, VkShaderModule shader) {
  device_ = device;
  push_descriptor_set_ =
      reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(vkGetDeviceProcAddr(device, "vkCmdPushDescriptorSetKHR"));
  if (!push_descriptor_set_) return make_error("vulkan: the device lacks VK_KHR_push_descriptor (needed for skinning)");

  VkDescriptorSetLayoutBinding bindings[kBindings]{};
  for (uint32_t i = 0; i < kBindings; ++i)
    bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  set_info.bindingCount = kBindings;
  set_info.pBindings = bindings;
  if (vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout_) != VK_SUCCESS)
    return make_error("vulkan: cannot create the skinning descriptor layout");

  const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(SkinJob)};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout_;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  if (vkCreatePipelineLayout(device, &layout_info, nullptr, &layout_) != VK_SUCCESS)
    return make_error("vulkan: cannot create the skinning pipeline layout");

  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = shader;
  info.stage.pName = "main";
  info.layout = layout_;
  info.basePipelineIndex = -1;
  if (vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_) != VK_SUCCESS)
    return make_error("vulkan: cannot create the skinning pipeline (skin.comp)");
  return {};
}

void SkinningPass::bind(VkCommandBuffer cmd) const { vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_); }

void SkinningPass::dispatch(VkCommandBuffer cmd, const SkinBuffers& buffers, const SkinJob& job) const {
  if (job.vertex_count == 0) return;
  const VkBuffer order[kBindings] = {buffers.joints, buffers.output, buffers.positions, buffers.attributes};
  VkDescriptorBufferInfo infos[kBindings]{};
  VkWriteDescriptorSet writes[kBindings]{};
  for (uint32_t i = 0; i < kBindings; ++i) {
    infos[i] = {order[i], 0, VK_WHOLE_SIZE};
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &infos[i];
  }
  push_descriptor_set_(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, kBindings, writes);
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(job), &job);
  vkCmdDispatch(cmd, (job.vertex_count + kGroupSize - 1) / kGroupSize, 1, 1);
}

void SkinningPass::barrier_to_vertex_input(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 1, &barrier, 0,
                       nullptr, 0, nullptr);
}

}  // namespace dx::render

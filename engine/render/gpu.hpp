#pragma once
// Vulkan instance, device and memory helpers shared by every render target. Vulkan 1.2 core
// plus VK_KHR_swapchain (window targets only); nothing else is required of the driver.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "deixis/core/error.hpp"

namespace dx::render {

struct GpuOptions {
  // Substring (case-insensitive) of the device name to force; empty: env DEIXIS_GPU, else the
  // best device (discrete > integrated > virtual > CPU, so lavapipe is the fallback).
  std::string gpu;
  // VK_LAYER_KHRONOS_validation with a messenger that counts messages. Also on when the
  // environment has DEIXIS_VALIDATION=1.
  bool validation = false;
  // Instance extensions a window system needs (from glfwGetRequiredInstanceExtensions);
  // non-empty also enables VK_KHR_swapchain on the device.
  std::vector<std::string> surface_extensions;
};

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host-visible buffers stay mapped
};

struct GpuImage {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0;
  uint32_t height = 0;
};

struct ValidationCounts {
  int errors = 0;
  int warnings = 0;
};

class Gpu {
 public:
  static Result<std::unique_ptr<Gpu>> create(const GpuOptions& options);
  ~Gpu();
  Gpu(const Gpu&) = delete;
  Gpu& operator=(const Gpu&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  VkCommandPool command_pool() const { return pool_; }
  const std::string& device_name() const { return device_name_; }
  VkSampleCountFlagBits max_msaa(VkSampleCountFlagBits wanted) const;
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
  ValidationCounts validation_counts() const { return {errors_.load(), warnings_.load()}; }
  // Names of all devices the loader sees, for error messages and `--gpu` help.
  static std::vector<std::string> list_devices(VkInstance instance);

  Result<Buffer> create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);
  Result<GpuImage> create_image(uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                             VkSampleCountFlagBits samples, VkImageAspectFlags aspect);
  void destroy(Buffer& buffer);
  void destroy(GpuImage& image);
  // Records `record` into a one-time command buffer, submits it and waits.
  Status submit_now(const std::function<void(VkCommandBuffer)>& record);
  // Copies `size` bytes into a device-local buffer through a staging buffer.
  Result<Buffer> upload_buffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage);
  // Uploads RGBA8 pixels into a sampled image (format R8G8B8A8_SRGB), layout SHADER_READ_ONLY.
  Result<GpuImage> upload_texture(const uint8_t* rgba, uint32_t width, uint32_t height);

 private:
  Gpu() = default;
  Status init(const GpuOptions& options);
  Result<uint32_t> memory_type(uint32_t type_bits, VkMemoryPropertyFlags properties) const;
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::string device_name_;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  std::atomic<int> errors_{0};
  std::atomic<int> warnings_{0};
};

// "VkResult name" for messages.
const char* vk_result_name(VkResult result);

}  // namespace dx::render

#include "deixis/render/gpu.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace dx::render {
namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

bool env_flag(const char* name) {
  const char* value = std::getenv(name);
  return value && *value && std::strcmp(value, "0") != 0;
}

int device_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

bool has_layer(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (const auto& layer : layers)
    if (std::strcmp(layer.layerName, name) == 0) return true;
  return false;
}

std::optional<uint32_t> graphics_family(VkPhysicalDevice device) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  for (uint32_t i = 0; i < count; ++i)
    // Graphics and compute on one queue (skinning runs as a compute pass before the draws).
    if ((families[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) == (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) return i;
  return std::nullopt;
}

bool has_device_extension(VkPhysicalDevice device, const char* name) {
  uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data());
  for (const auto& e : extensions)
    if (std::string_view(e.extensionName) == name) return true;
  return false;
}

std::string driver_hint() {
  const char* files = std::getenv("VK_DRIVER_FILES");
  if (!files) files = std::getenv("VK_ICD_FILENAMES");
  return files ? fmt::format(" (VK_DRIVER_FILES={})", files) : std::string(" (is a Vulkan driver such as mesa-vulkan-drivers installed?)");
}

}  // namespace

const char* vk_result_name(VkResult result) {
  switch (result) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
    case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
    case VK_SUBOPTIMAL_KHR: return "VK_SUBOPTIMAL_KHR";
    default: return "VkResult error";
  }
}

VKAPI_ATTR VkBool32 VKAPI_CALL Gpu::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                               VkDebugUtilsMessageTypeFlagsEXT,
                                               const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* gpu = static_cast<Gpu*>(user);
  const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  (error ? gpu->errors_ : gpu->warnings_).fetch_add(1);
  std::fprintf(stderr, "deixis: vulkan validation %s: %s\n", error ? "error" : "warning",
               data && data->pMessage ? data->pMessage : "");
  return VK_FALSE;
}

Result<std::unique_ptr<Gpu>> Gpu::create(const GpuOptions& options) {
  std::unique_ptr<Gpu> gpu(new Gpu());
  if (Status status = gpu->init(options); !status) return status.error();
  return gpu;
}

std::vector<std::string> Gpu::list_devices(VkInstance instance) {
  uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(instance, &count, devices.data());
  std::vector<std::string> names;
  for (auto device : devices) {
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(device, &properties);
    names.emplace_back(properties.deviceName);
  }
  return names;
}

Status Gpu::init(const GpuOptions& options) {
  const bool validation = (options.validation || env_flag("DEIXIS_VALIDATION")) &&
                          has_layer("VK_LAYER_KHRONOS_validation");
  if ((options.validation || env_flag("DEIXIS_VALIDATION")) && !validation)
    std::fprintf(stderr, "deixis: VK_LAYER_KHRONOS_validation not installed; running without validation\n");

  uint32_t loader_version = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loader_version);
  if (loader_version < VK_API_VERSION_1_2)
    return make_error("vulkan: the loader supports only {}.{}, Vulkan 1.2 is needed",
                      VK_API_VERSION_MAJOR(loader_version), VK_API_VERSION_MINOR(loader_version));

  std::vector<const char*> extensions;
  for (const auto& name : options.surface_extensions) extensions.push_back(name.c_str());
  if (validation) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  const char* layer = "VK_LAYER_KHRONOS_validation";

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "deixis";
  app.pEngineName = "deixis";
  app.apiVersion = VK_API_VERSION_1_2;
  VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = &Gpu::on_message;
  messenger_info.pUserData = this;

  VkInstanceCreateInfo instance_info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  instance_info.pApplicationInfo = &app;
  instance_info.enabledExtensionCount = uint32_t(extensions.size());
  instance_info.ppEnabledExtensionNames = extensions.data();
  if (validation) {
    instance_info.enabledLayerCount = 1;
    instance_info.ppEnabledLayerNames = &layer;
    instance_info.pNext = &messenger_info;  // also reports problems inside vkCreateInstance
  }
  if (VkResult result = vkCreateInstance(&instance_info, nullptr, &instance_); result != VK_SUCCESS) {
    instance_ = VK_NULL_HANDLE;
    return make_error("vulkan: cannot create an instance: {}{}", vk_result_name(result), driver_hint());
  }
  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create) create(instance_, &messenger_info, nullptr, &messenger_);
  }

  // Pick the device: forced by name, else the highest-ranked with a graphics queue and 1.2.
  uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance_, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(instance_, &count, devices.data());
  if (devices.empty()) return make_error("vulkan: no Vulkan device found{}", driver_hint());
  std::string forced = options.gpu;
  if (forced.empty() && std::getenv("DEIXIS_GPU")) forced = std::getenv("DEIXIS_GPU");
  int best_rank = -1;
  std::string available;
  for (auto device : devices) {
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(device, &properties);
    available += (available.empty() ? "" : ", ") + std::string(properties.deviceName);
    if (properties.apiVersion < VK_API_VERSION_1_2 || !graphics_family(device)) continue;
    if (!forced.empty() && lower(properties.deviceName).find(lower(forced)) == std::string::npos) continue;
    const int rank = device_rank(properties.deviceType);
    if (rank > best_rank) {
      best_rank = rank;
      physical_ = device;
      properties_ = properties;
    }
  }
  if (!physical_) {
    if (!forced.empty())
      return make_error("vulkan: no Vulkan 1.2 device matches --gpu/DEIXIS_GPU '{}' (available: {})", forced, available);
    return make_error("vulkan: no device supports Vulkan 1.2 with graphics (available: {})", available);
  }
  device_name_ = properties_.deviceName;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  queue_family_ = *graphics_family(physical_);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = queue_family_;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  std::vector<const char*> device_extensions;
  if (!options.surface_extensions.empty()) device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  // Skinning pushes its buffers per dispatch (skinning.cpp).
  if (has_device_extension(physical_, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME))
    device_extensions.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  VkPhysicalDeviceFeatures available_features{};
  vkGetPhysicalDeviceFeatures(physical_, &available_features);
  VkPhysicalDeviceFeatures features{};
  features.samplerAnisotropy = available_features.samplerAnisotropy;
  VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue_info;
  device_info.enabledExtensionCount = uint32_t(device_extensions.size());
  device_info.ppEnabledExtensionNames = device_extensions.data();
  device_info.pEnabledFeatures = &features;
  if (VkResult result = vkCreateDevice(physical_, &device_info, nullptr, &device_); result != VK_SUCCESS) {
    device_ = VK_NULL_HANDLE;
    return make_error("vulkan: cannot create device '{}': {}", device_name_, vk_result_name(result));
  }
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool_info.queueFamilyIndex = queue_family_;
  if (vkCreateCommandPool(device_, &pool_info, nullptr, &pool_) != VK_SUCCESS)
    return make_error("vulkan: cannot create a command pool on '{}'", device_name_);
  return {};
}

Gpu::~Gpu() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

VkSampleCountFlagBits Gpu::max_msaa(VkSampleCountFlagBits wanted) const {
  const VkSampleCountFlags supported = properties_.limits.framebufferColorSampleCounts &
                                       properties_.limits.framebufferDepthSampleCounts;
  for (int bits = wanted; bits > 1; bits >>= 1)
    if (supported & bits) return VkSampleCountFlagBits(bits);
  return VK_SAMPLE_COUNT_1_BIT;
}

Result<uint32_t> Gpu::memory_type(uint32_t type_bits, VkMemoryPropertyFlags properties) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & properties) == properties) return i;
  return make_error("vulkan: device '{}' has no memory type with flags {:#x}", device_name_, properties);
}

Result<Buffer> Gpu::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) {
  Buffer buffer;
  buffer.size = std::max<VkDeviceSize>(size, 16);
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = buffer.size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (vkCreateBuffer(device_, &info, nullptr, &buffer.buffer) != VK_SUCCESS)
    return make_error("vulkan: cannot create a buffer of {} bytes", size);
  VkMemoryRequirements requirements;
  vkGetBufferMemoryRequirements(device_, buffer.buffer, &requirements);
  const VkMemoryPropertyFlags flags = host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  auto type = memory_type(requirements.memoryTypeBits, flags);
  if (!type) {
    destroy(buffer);
    return type.error();
  }
  VkMemoryAllocateInfo allocate{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  allocate.allocationSize = requirements.size;
  allocate.memoryTypeIndex = *type;
  if (vkAllocateMemory(device_, &allocate, nullptr, &buffer.memory) != VK_SUCCESS) {
    destroy(buffer);
    return make_error("vulkan: out of memory for a buffer of {} bytes", size);
  }
  vkBindBufferMemory(device_, buffer.buffer, buffer.memory, 0);
  if (host_visible) vkMapMemory(device_, buffer.memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped);
  return buffer;
}

Result<GpuImage> Gpu::create_image(uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                                VkSampleCountFlagBits samples, VkImageAspectFlags aspect) {
  GpuImage image;
  image.format = format;
  image.width = width;
  image.height = height;
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = samples;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  if (vkCreateImage(device_, &info, nullptr, &image.image) != VK_SUCCESS)
    return make_error("vulkan: cannot create a {}x{} image", width, height);
  VkMemoryRequirements requirements;
  vkGetImageMemoryRequirements(device_, image.image, &requirements);
  auto type = memory_type(requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (!type) {
    destroy(image);
    return type.error();
  }
  VkMemoryAllocateInfo allocate{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  allocate.allocationSize = requirements.size;
  allocate.memoryTypeIndex = *type;
  if (vkAllocateMemory(device_, &allocate, nullptr, &image.memory) != VK_SUCCESS) {
    destroy(image);
    return make_error("vulkan: out of memory for a {}x{} image", width, height);
  }
  vkBindImageMemory(device_, image.image, image.memory, 0);
  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = image.image;
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = format;
  view.subresourceRange = {aspect, 0, 1, 0, 1};
  if (vkCreateImageView(device_, &view, nullptr, &image.view) != VK_SUCCESS) {
    destroy(image);
    return make_error("vulkan: cannot create an image view");
  }
  return image;
}

void Gpu::destroy(Buffer& buffer) {
  if (buffer.buffer) vkDestroyBuffer(device_, buffer.buffer, nullptr);
  if (buffer.memory) vkFreeMemory(device_, buffer.memory, nullptr);
  buffer = {};
}

void Gpu::destroy(GpuImage& image) {
  if (image.view) vkDestroyImageView(device_, image.view, nullptr);
  if (image.image) vkDestroyImage(device_, image.image, nullptr);
  if (image.memory) vkFreeMemory(device_, image.memory, nullptr);
  image = {};
}

Status Gpu::submit_now(const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo allocate{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  allocate.commandPool = pool_;
  allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocate.commandBufferCount = 1;
  VkCommandBuffer commands;
  if (vkAllocateCommandBuffers(device_, &allocate, &commands) != VK_SUCCESS)
    return make_error("vulkan: cannot allocate a command buffer");
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(commands, &begin);
  record(commands);
  vkEndCommandBuffer(commands);
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commands;
  VkResult result = vkQueueSubmit(queue_, 1, &submit, VK_NULL_HANDLE);
  if (result == VK_SUCCESS) result = vkQueueWaitIdle(queue_);
  vkFreeCommandBuffers(device_, pool_, 1, &commands);
  if (result != VK_SUCCESS) return make_error("vulkan: submit on '{}' failed: {}", device_name_, vk_result_name(result));
  return {};
}

Result<Buffer> Gpu::upload_buffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage) {
  auto staging = create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped, data, size);
  auto buffer = create_buffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  if (!buffer) {
    destroy(*staging);
    return buffer.error();
  }
  Status status = submit_now([&](VkCommandBuffer commands) {
    VkBufferCopy copy{0, 0, size};
    vkCmdCopyBuffer(commands, staging->buffer, buffer->buffer, 1, &copy);
  });
  destroy(*staging);
  if (!status) {
    destroy(*buffer);
    return status.error();
  }
  return buffer;
}

Result<GpuImage> Gpu::upload_texture(const uint8_t* rgba, uint32_t width, uint32_t height) {
  const VkDeviceSize size = VkDeviceSize(width) * height * 4;
  auto staging = create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped, rgba, size);
  auto image = create_image(width, height, VK_FORMAT_R8G8B8A8_SRGB,
                            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, VK_SAMPLE_COUNT_1_BIT,
                            VK_IMAGE_ASPECT_COLOR_BIT);
  if (!image) {
    destroy(*staging);
    return image.error();
  }
  Status status = submit_now([&](VkCommandBuffer commands) {
    VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image->image;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr,
                         0, nullptr, 1, &barrier);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {width, height, 1};
    vkCmdCopyBufferToImage(commands, staging->buffer, image->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    barrier.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0,
                         nullptr, 0, nullptr, 1, &barrier);
  });
  destroy(*staging);
  if (!status) {
    destroy(*image);
    return status.error();
  }
  return image;
}

}  // namespace dx::render

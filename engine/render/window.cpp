#include "deixis/render/window.hpp"

#include <algorithm>
#include <cstdlib>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>

namespace dx::render {
namespace {

std::string glfw_error() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

}  // namespace

bool Window::has_display() {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (wayland && *wayland);
}

Result<std::unique_ptr<Window>> Window::open(const WindowOptions& options) {
  if (!has_display()) return make_error("no display: neither DISPLAY nor WAYLAND_DISPLAY is set");
  if (!glfwInit()) return make_error("no display: GLFW cannot start ({})", glfw_error());
  if (!glfwVulkanSupported()) {
    glfwTerminate();
    return make_error("window: GLFW finds no Vulkan loader with surface support");
  }
  std::unique_ptr<Window> window(new Window());
  window->options_ = options;
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  window->window_ = glfwCreateWindow(int(options.width), int(options.height), options.title.c_str(), nullptr, nullptr);
  if (!window->window_) {
    glfwTerminate();
    return make_error("window: cannot create a {}x{} window ({})", options.width, options.height, glfw_error());
  }
  return window;
}

Window::~Window() {
  detach();
  if (window_) {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
}

std::vector<std::string> Window::instance_extensions() const {
  uint32_t count = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&count);
  std::vector<std::string> out;
  for (uint32_t i = 0; i < count; ++i) out.emplace_back(names[i]);
  return out;
}

Status Window::attach(Renderer& renderer) {
  renderer_ = &renderer;
  Gpu& gpu = renderer.gpu();
  if (VkResult r = glfwCreateWindowSurface(gpu.instance(), window_, nullptr, &surface_); r != VK_SUCCESS)
    return make_error("window: cannot create a Vulkan surface: {}", vk_result_name(r));
  VkBool32 supported = VK_FALSE;
  vkGetPhysicalDeviceSurfaceSupportKHR(gpu.physical_device(), gpu.queue_family(), surface_, &supported);
  if (!supported) return make_error("window: device '{}' cannot present to this window", gpu.device_name());
  VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  vkCreateSemaphore(gpu.device(), &semaphore, nullptr, &acquired_);
  if (Status s = create_swapchain(); !s) return s;
  if (ImGui::GetCurrentContext()) {
    ImGui_ImplGlfw_InitForVulkan(window_, true);
    imgui_glfw_ = true;
    renderer.set_ui_platform(true);
  }
  return {};
}

void Window::detach() {
  if (!renderer_) return;
  Gpu& gpu = renderer_->gpu();
  (void)renderer_->wait();
  vkDeviceWaitIdle(gpu.device());
  if (imgui_glfw_) {
    ImGui_ImplGlfw_Shutdown();
    imgui_glfw_ = false;
    renderer_->set_ui_platform(false);
  }
  destroy_swapchain();
  if (acquired_) vkDestroySemaphore(gpu.device(), acquired_, nullptr);
  acquired_ = VK_NULL_HANDLE;
  if (surface_) vkDestroySurfaceKHR(gpu.instance(), surface_, nullptr);
  surface_ = VK_NULL_HANDLE;
  renderer_ = nullptr;
}

Status Window::create_swapchain() {
  Gpu& gpu = renderer_->gpu();
  VkPhysicalDevice physical = gpu.physical_device();
  VkSurfaceCapabilitiesKHR caps;
  vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface_, &caps);
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    return make_error("window: swapchain images of '{}' cannot be transfer targets", gpu.device_name());
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == 0xFFFFFFFFu) extent = {uint32_t(fb_w), uint32_t(fb_h)};
  extent.width = std::clamp(extent.width, caps.minImageExtent.width, caps.maxImageExtent.width);
  extent.height = std::clamp(extent.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  if (extent.width == 0 || extent.height == 0) return {};  // minimised: try again later

  uint32_t count = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(count);
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, formats.data());
  if (formats.empty()) return make_error("window: the surface offers no formats");
  // UNORM: the shaders write gamma-encoded colour already.
  VkSurfaceFormatKHR chosen = formats[0];
  for (const auto& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
      chosen = f;
      break;
    }
  vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &count, nullptr);
  std::vector<VkPresentModeKHR> modes(count);
  vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &count, modes.data());
  VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
  if (!options_.vsync)
    for (VkPresentModeKHR wanted : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
      if (std::find(modes.begin(), modes.end(), wanted) != modes.end()) {
        mode = wanted;
        break;
      }

  VkSwapchainKHR old = swapchain_;
  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface_;
  info.minImageCount = std::max(caps.minImageCount, 2u);
  if (caps.maxImageCount) info.minImageCount = std::min(info.minImageCount + 1, caps.maxImageCount);
  info.imageFormat = chosen.format;
  info.imageColorSpace = chosen.colorSpace;
  info.imageExtent = extent;
  info.imageArrayLayers = 1;
  info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
  info.presentMode = mode;
  info.clipped = VK_TRUE;
  info.oldSwapchain = old;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  if (VkResult r = vkCreateSwapchainKHR(gpu.device(), &info, nullptr, &created); r != VK_SUCCESS)
    return make_error("window: cannot create a {}x{} swapchain: {}", extent.width, extent.height, vk_result_name(r));
  destroy_swapchain();
  swapchain_ = created;
  format_ = chosen.format;
  extent_w_ = extent.width;
  extent_h_ = extent.height;
  vkGetSwapchainImagesKHR(gpu.device(), swapchain_, &count, nullptr);
  images_.resize(count);
  vkGetSwapchainImagesKHR(gpu.device(), swapchain_, &count, images_.data());
  VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  render_done_.resize(count);
  for (auto& s : render_done_) vkCreateSemaphore(gpu.device(), &semaphore, nullptr, &s);
  stale_ = false;
  ++recreations_;
  return renderer_->resize(extent.width, extent.height);
}

void Window::destroy_swapchain() {
  if (!renderer_) return;
  VkDevice device = renderer_->gpu().device();
  for (auto s : render_done_) vkDestroySemaphore(device, s, nullptr);
  render_done_.clear();
  images_.clear();
  if (swapchain_) vkDestroySwapchainKHR(device, swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::poll() { glfwPollEvents(); }
void Window::set_size(uint32_t width, uint32_t height) { glfwSetWindowSize(window_, int(width), int(height)); }
void Window::minimise() { glfwIconifyWindow(window_); }
void Window::restore() { glfwRestoreWindow(window_); }
bool Window::minimised() const { return glfwGetWindowAttrib(window_, GLFW_ICONIFIED) == GLFW_TRUE; }

Status Window::present(Renderer& renderer, const Scene& scene, const UiCallback* ui, bool* drawn) {
  if (drawn) *drawn = false;
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window_, &fb_w, &fb_h);
  // Minimised: nothing to show (Windows reports a 0x0 framebuffer; X11 keeps the size but an
  // unmapped window has nowhere to present).
  if (fb_w == 0 || fb_h == 0 || minimised()) return {};
  // The previous frame must be done before its semaphores are reused.
  if (Status s = renderer.wait(); !s) return s;
  VkDevice device = renderer.gpu().device();
  if (stale_ || !swapchain_ || uint32_t(fb_w) != extent_w_ || uint32_t(fb_h) != extent_h_) {
    vkDeviceWaitIdle(device);
    if (Status s = create_swapchain(); !s) return s;
    if (!swapchain_) return {};
  }
  uint32_t index = 0;
  VkResult acquired = vkAcquireNextImageKHR(device, swapchain_, 1'000'000'000ull, acquired_, VK_NULL_HANDLE, &index);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    stale_ = true;
    return {};
  }
  if (acquired != VK_SUCCESS && acquired != VK_SUBOPTIMAL_KHR)
    return make_error("window: cannot acquire a swapchain image: {}", vk_result_name(acquired));

  if (ui && imgui_glfw_) ImGui_ImplGlfw_NewFrame();
  FrameHooks hooks;
  hooks.wait = acquired_;
  hooks.wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  hooks.signal = render_done_[index];
  const VkImage target = images_[index];
  const uint32_t w = extent_w_, h = extent_h_;
  const VkImage source = renderer.color_image();
  hooks.after = [&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = target;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1, &barrier);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstSubresource = blit.srcSubresource;
    blit.srcOffsets[1] = {int32_t(renderer.width()), int32_t(renderer.height()), 1};
    blit.dstOffsets[1] = {int32_t(w), int32_t(h), 1};
    vkCmdBlitImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                   &blit, VK_FILTER_NEAREST);
    barrier.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barrier.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = 0;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &barrier);
  };
  if (Status s = renderer.draw(scene, ui, &hooks); !s) return s;

  VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = &render_done_[index];
  present.swapchainCount = 1;
  present.pSwapchains = &swapchain_;
  present.pImageIndices = &index;
  const VkResult presented = vkQueuePresentKHR(renderer.gpu().queue(), &present);
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR) stale_ = true;
  else if (presented != VK_SUCCESS) return make_error("window: present failed: {}", vk_result_name(presented));
  if (drawn) *drawn = true;
  return {};
}

}  // namespace dx::render

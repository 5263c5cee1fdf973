// Instance, device choice, validation messenger and the one-shot submit of
// rg::vk::Context.
#include "vk/context.h"

#include "host/base/trace.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>

#include "host/base/error.h"
#include "host/base/trace.h"

namespace rg::vk {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kNoDevice =
    "no Vulkan device found: install mesa-vulkan-drivers (lavapipe) or a GPU driver";

bool validation_requested(const VkOptions& options) {
#ifdef RASTERGI_DEBUG
  (void)options;
  return true;
#else
  const char* env = std::getenv("RASTERGI_VALIDATION");
  return options.validation || (env != nullptr && std::string_view(env) == "1");
#endif
}

bool layer_installed(const char* name) {
  uint32_t count = 0;
  VK_CHECK(vkEnumerateInstanceLayerProperties(&count, nullptr));
  std::vector<VkLayerProperties> layers(count);
  VK_CHECK(vkEnumerateInstanceLayerProperties(&count, layers.data()));
  return std::any_of(layers.begin(), layers.begin() + count, [&](const VkLayerProperties& l) {
    return std::strcmp(l.layerName, name) == 0;
  });
}

const char* type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other";
  }
}

// Lower is better; the order of the default device choice.
int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Graphics+compute first, because later raster passes share this queue; else any
// compute family. UINT32_MAX if the device has no compute queue at all.
uint32_t pick_queue_family(VkPhysicalDevice pd) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, families.data());
  uint32_t compute_only = UINT32_MAX;
  for (uint32_t i = 0; i < count; ++i) {
    const VkQueueFlags flags = families[i].queueFlags;
    if (families[i].queueCount == 0 || !(flags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (flags & VK_QUEUE_GRAPHICS_BIT) return i;
    if (compute_only == UINT32_MAX) compute_only = i;
  }
  return compute_only;
}

struct Candidate {
  uint32_t index;
  VkPhysicalDevice handle;
  VkPhysicalDeviceProperties props;
  uint32_t queue_family;
  // Empty if the device can run rastergi, else why not.
  std::string unusable;
};

std::string describe(const Candidate& c) {
  std::string s = "  " + std::to_string(c.index) + ": " + c.props.deviceName + " (" +
                  type_name(c.props.deviceType) + ", Vulkan " +
                  std::to_string(VK_API_VERSION_MAJOR(c.props.apiVersion)) + "." +
                  std::to_string(VK_API_VERSION_MINOR(c.props.apiVersion)) + ")";
  if (!c.unusable.empty()) s += " [unusable: " + c.unusable + "]";
  return s;
}

}  // namespace

Context::Context(const VkOptions& options) : Context() {
  validation_ = validation_requested(options);
  create_instance();
  pick_physical_device(options.device);
  create_device();
}

Context::~Context() {
  if (device_ != VK_NULL_HANDLE) {
    // Nothing may be destroyed while the device still uses it. A lost device cannot
    // be waited on, and a destructor must not throw, so the result is ignored.
    (void)vkDeviceWaitIdle(device_);
    if (trace_pool_ != VK_NULL_HANDLE) vkDestroyQueryPool(device_, trace_pool_, nullptr);
    if (fence_ != VK_NULL_HANDLE) vkDestroyFence(device_, fence_, nullptr);
    if (command_pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(device_, command_pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ != VK_NULL_HANDLE) destroy_messenger_(instance_, messenger_, nullptr);
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self) {
  auto* ctx = static_cast<Context*>(self);
  std::string message = data->pMessage != nullptr ? data->pMessage : "(no message)";
  std::lock_guard lock(ctx->messages_mutex_);
  std::fprintf(stderr, "vulkan validation: %s\n", message.c_str());
  ctx->messages_.push_back(std::move(message));
  return VK_FALSE;  // the spec requires VK_FALSE: never abort the call
}

void Context::create_instance() {
  if (validation_ && !layer_installed(kValidationLayer))
    throw Error(
        "Vulkan validation requested but VK_LAYER_KHRONOS_validation is not installed: "
        "apt-get install vulkan-validationlayers");

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "rastergi";
  app.pEngineName = "rastergi";
  app.apiVersion = VK_API_VERSION_1_2;

  VkDebugUtilsMessengerCreateInfoEXT messenger_info{};
  messenger_info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = &Context::on_message;
  messenger_info.pUserData = this;

  const char* layers[] = {kValidationLayer};
  const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pApplicationInfo = &app;
  if (validation_) {
    // Chained as well as created below, so that vkCreateInstance and
    // vkDestroyInstance themselves are validated too.
    info.pNext = &messenger_info;
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = layers;
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = extensions;
  }
  const VkResult result = vkCreateInstance(&info, nullptr, &instance_);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER) throw Error(kNoDevice);
  VK_CHECK(result);

  if (validation_) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    destroy_messenger_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (create == nullptr || destroy_messenger_ == nullptr)
      throw Error("Vulkan validation layer is installed but VK_EXT_debug_utils is missing");
    VK_CHECK(create(instance_, &messenger_info, nullptr, &messenger_));
  }
}

void Context::pick_physical_device(const std::string& wanted) {
  uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance_, &count, nullptr));
  if (count == 0) throw Error(kNoDevice);
  std::vector<VkPhysicalDevice> handles(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance_, &count, handles.data()));

  std::vector<Candidate> all;
  for (uint32_t i = 0; i < count; ++i) {
    Candidate c{i, handles[i], {}, pick_queue_family(handles[i]), {}};
    vkGetPhysicalDeviceProperties(handles[i], &c.props);
    // The shaders are SPIR-V 1.5, which needs Vulkan 1.2.
    if (c.props.apiVersion < VK_API_VERSION_1_2)
      c.unusable = "needs Vulkan 1.2";
    else if (c.queue_family == UINT32_MAX)
      c.unusable = "no compute queue";
    all.push_back(c);
  }

  // All digits: an index; else a name substring. An index too big to parse matches nothing.
  const bool by_index = !wanted.empty() && std::all_of(wanted.begin(), wanted.end(), [](char ch) {
    return ch >= '0' && ch <= '9';
  });
  uint32_t index = UINT32_MAX;
  if (by_index) std::from_chars(wanted.data(), wanted.data() + wanted.size(), index);
  std::vector<const Candidate*> matches;
  for (const Candidate& c : all) {
    bool match = true;
    if (by_index)
      match = index == c.index;
    else if (!wanted.empty())
      match = lower(c.props.deviceName).find(lower(wanted)) != std::string::npos;
    if (match) matches.push_back(&c);
  }

  std::string listing;
  // Appended piecewise: `"\n" + std::string&&` trips GCC 12's false -Wrestrict.
  for (const Candidate& c : all) {
    listing += '\n';
    listing += describe(c);
  }
  if (matches.empty())
    throw Error("--vk-device '" + wanted + "' matches no Vulkan device; devices found:" + listing);

  const Candidate* best = nullptr;
  for (const Candidate* c : matches) {
    if (!c->unusable.empty()) continue;
    if (best == nullptr || type_rank(c->props.deviceType) < type_rank(best->props.deviceType))
      best = c;
  }
  if (best == nullptr) {
    if (wanted.empty()) throw Error("no usable Vulkan device; devices found:" + listing);
    throw Error("--vk-device '" + wanted +
                "' matches no usable Vulkan device; devices found:" + listing);
  }

  physical_device_ = best->handle;
  properties_ = best->props;
  queue_family_ = best->queue_family;
  vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_properties_);
}

void Context::create_device() {
  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(physical_device_, &supported);
  // Only what later passes can use, and only where supported, so the device is still
  // created on hardware that lacks them; passes check enabled_features().
  enabled_features_.fragmentStoresAndAtomics = supported.fragmentStoresAndAtomics;
  enabled_features_.vertexPipelineStoresAndAtomics = supported.vertexPipelineStoresAndAtomics;
  // The final gather also rasterizes triangle edges as lines (host/stages/gather/final_gather.cpp).
  enabled_features_.fillModeNonSolid = supported.fillModeNonSolid;

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{};
  queue_info.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue_info.queueFamilyIndex = queue_family_;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;

  VkDeviceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue_info;
  info.pEnabledFeatures = &enabled_features_;
  VK_CHECK(vkCreateDevice(physical_device_, &info, nullptr, &device_));
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

  VkCommandPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool_info.queueFamilyIndex = queue_family_;
  VK_CHECK(vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_));

  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = command_pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &command_buffer_));

  VkFenceCreateInfo fence_info{};
  fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  VK_CHECK(vkCreateFence(device_, &fence_info, nullptr, &fence_));

  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &count, families.data());
  const uint32_t bits = families.at(queue_family_).timestampValidBits;
  if (bits > 0) {
    timestamp_mask_ = bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1;
    VkQueryPoolCreateInfo qinfo{};
    qinfo.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    qinfo.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qinfo.queryCount = 2;
    VK_CHECK(vkCreateQueryPool(device_, &qinfo, nullptr, &trace_pool_));
  }
}

Unique<VkDeviceMemory> Context::allocate_memory(const VkMemoryRequirements& req,
                                                VkMemoryPropertyFlags flags) const {
  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = find_memory_type(req.memoryTypeBits, flags);
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateMemory(device_, &alloc, nullptr, &memory));
  return Unique<VkDeviceMemory>(device_, memory, vkFreeMemory);
}

uint32_t Context::find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags flags) const {
  for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) &&
        (memory_properties_.memoryTypes[i].propertyFlags & flags) == flags)
      return i;
  throw Error(std::string("Vulkan device ") + properties_.deviceName +
              " has no memory type with property flags " + std::to_string(flags));
}

void Context::submit_and_wait(const std::function<void(VkCommandBuffer)>& record,
                              const char* label) {
  std::lock_guard lock(submit_mutex_);
  const bool timed = trace::enabled() && trace_pool_ != VK_NULL_HANDLE;
  // Resetting the whole pool also recovers a command buffer left recording by a
  // `record` that threw last time.
  VK_CHECK(vkResetCommandPool(device_, command_pool_, 0));
  VK_CHECK(vkResetFences(device_, 1, &fence_));

  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(command_buffer_, &begin));
  if (timed) {
    vkCmdResetQueryPool(command_buffer_, trace_pool_, 0, 2);
    vkCmdWriteTimestamp(command_buffer_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, trace_pool_, 0);
  }
  record(command_buffer_);
  if (timed)
    vkCmdWriteTimestamp(command_buffer_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, trace_pool_, 1);

  // A fence wait alone does not make device writes visible to host reads of mapped
  // memory; this barrier does.
  VkMemoryBarrier to_host{};
  to_host.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  to_host.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(command_buffer_, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                       VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0, nullptr, 0, nullptr);
  VK_CHECK(vkEndCommandBuffer(command_buffer_));

  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &command_buffer_;
  const double submit_us = trace::now_us();
  VK_CHECK(vkQueueSubmit(queue_, 1, &submit, fence_));
  VK_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
  if (timed) {
    const double done_us = trace::now_us();
    uint64_t ticks[2] = {0, 0};
    VK_CHECK(vkGetQueryPoolResults(device_, trace_pool_, 0, 2, sizeof(ticks), ticks,
                                   sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const uint64_t elapsed =
        ((ticks[1] & timestamp_mask_) - (ticks[0] & timestamp_mask_)) & timestamp_mask_;
    trace::device_slice(trace::Kind::vulkan, "Vulkan queue", label, submit_us, done_us,
                        static_cast<double>(elapsed) * properties_.limits.timestampPeriod * 1e-9);
  }
}

std::size_t Context::validation_message_count() const {
  std::lock_guard lock(messages_mutex_);
  return messages_.size();
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard lock(messages_mutex_);
  return messages_;
}

}  // namespace rg::vk

// A Vulkan host written only against an export package and docs/EXPORT.md: no Relief library, no Relief header.
// It reads the manifest, builds the reference scene's mesh, loads the package's textures and baked EXR files,
// draws the SPIR-V target (spirv/*.spv) headlessly through Vulkan 1.0 (no window, no surface) and compares the
// image with `relief render`'s the way tests/export_host/host.cpp does for its GL targets: same scene, same
// composite over the background, same 8-bit rounding, same edge rule and metric.
//
//   relief-export-vk-host PACKAGE -o OUT.png [--compare REF.png] [--flip-y]
//
// Exit status: 0 when the image matches (mean absolute difference at most 0.01/255 away from the mesh's edges), 1 when
// it differs, 2 on a usage or setup error (a missing or unreadable file, a bad manifest, no usable Vulkan device).
// Environment: RELIEF_VK_DEVICE=TEXT takes the first physical device whose name contains TEXT (default: the
// first with a graphics queue); RELIEF_VK_VALIDATION=1 turns on VK_LAYER_KHRONOS_validation where installed.
//
// What a Vulkan host does that the manifest's GL-centred fields leave to it (each where it happens below):
//  - Clip depth. reference.camera.view_proj is OpenGL's (depth [-1, 1]); Vulkan's clip depth is [0, 1], so the
//    host sets u_view_proj = C * view_proj with C taking z to (z + w) / 2, and specialization constant 0
//    (RELIEF_DEPTH_ZERO_TO_ONE, which converts the depth offset's clip depth) is true.
//  - y. Vulkan's framebuffer y points down the image, GL's up. Left as GL's projection has it, the framebuffer
//    holds the image bottom row first, exactly as GL's does (so rasterisation, interpolation and the 2x2 quads
//    behind dFdx/dFdy see the same pixel grid as relief render's): front faces are then clockwise in Vulkan's
//    terms and the rows are flipped when the PNG is written. --flip-y instead negates clip y (the usual Vulkan
//    way, docs/EXPORT.md's advice): the framebuffer is top row first, front faces stay counter-clockwise; on
//    llvmpipe that mirrored grid changes last bits that the iterative stages amplify across the stones' edges
//    (2026-12, lavapipe 22.3.6: up to 0.23/255 from relief render, against at most 0.0006/255 with GL's y).
//  - Formats. The manifest names GL internal formats; they map onto the UNORM/SFLOAT Vulkan formats of the same
//    bits. Three-channel ones (RGB8, RGB16, RGB32F) go up padded to four channels with alpha format.pad_alpha
//    (1, what GL reads from an RGB texture): few Vulkan drivers sample or blit three-channel formats.
//  - Swizzle "rrr1" is the image view's component mapping (R, R, R, ONE).
//  - "mips": "generate" is the full chain, each level blitted from the one above with a linear filter, as Mesa's
//    glGenerateMipmap makes it.
#include <vulkan/vulkan.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "relief-export-vk-host: %s\n", msg.c_str());
  std::exit(2);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) die(p.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------------------------
// The manifest. Every value is read through a Field, which knows the file and the field's path
// ("samplers[1].format.width"), so a missing or mistyped field ends the program with both named.
class Field {
 public:
  Field(const json& j, std::string file, std::string path) : j_(&j), file_(std::move(file)), path_(std::move(path)) {}
  [[noreturn]] void bad(const std::string& what) const { die(file_ + ": field " + path_ + " " + what); }
  const std::string& where() const { return path_; }
  bool has(const std::string& key) const { return j_->is_object() && j_->contains(key); }
  Field operator[](const std::string& key) const {
    if (!j_->is_object()) bad("is not an object");
    auto it = j_->find(key);
    std::string path = path_.empty() ? key : path_ + "." + key;
    if (it == j_->end()) die(file_ + ": field " + path + " is missing");
    return Field(*it, file_, path);
  }
  // A dotted path of keys below this field ("camera.view_proj").
  Field path(const std::string& dotted) const {
    Field f = *this;
    std::stringstream keys(dotted);
    for (std::string k; std::getline(keys, k, '.');) f = f[k];
    return f;
  }
  size_t size() const {
    if (!j_->is_array()) bad("is not an array");
    return j_->size();
  }
  Field at(size_t i) const {
    if (i >= size()) bad("has no element " + std::to_string(i));
    return Field((*j_)[i], file_, path_ + "[" + std::to_string(i) + "]");
  }
  std::string str() const {
    if (!j_->is_string()) bad("is not a string");
    return j_->get<std::string>();
  }
  double number() const {
    if (!j_->is_number()) bad("is not a number");
    return j_->get<double>();
  }
  int integer(int lo, int hi) const {
    if (!j_->is_number_integer()) bad("is not an integer");
    long long v = j_->get<long long>();
    if (v < lo || v > hi) bad("is " + std::to_string(v) + ", outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return int(v);
  }
  bool boolean() const {
    if (!j_->is_boolean()) bad("is not true or false");
    return j_->get<bool>();
  }
  // A uniform's value: a number, a bool (1 or 0) or an array of numbers; n > 0 asks for exactly n of them.
  std::vector<float> floats(size_t n = 0) const {
    std::vector<float> out;
    if (j_->is_boolean()) out.push_back(j_->get<bool>() ? 1.0f : 0.0f);
    else if (j_->is_number()) out.push_back(j_->get<float>());
    else if (j_->is_array())
      for (size_t i = 0; i < size(); ++i) out.push_back(float(at(i).number()));
    else bad("is not a number or an array of numbers");
    if (n && out.size() != n) bad("has " + std::to_string(out.size()) + " numbers, not " + std::to_string(n));
    return out;
  }

 private:
  const json* j_;
  std::string file_, path_;
};

// ---------------------------------------------------------------------------------------------------------------
// Images: float pixels, c channels, rows either as stored (top row first) or flipped into texture order.
struct Image {
  int w = 0, h = 0, c = 0;
  std::vector<float> px;
};

// Every image file of the package is stored top row first; texel row 0 (v = 0) is the file's last row
// (conventions.texture_rows): texture_order flips the rows. Vulkan, like GL, puts texel row 0 first in memory.
Image load_image(const fs::path& p, bool texture_order) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) die(p.string() + ": cannot open: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || double(spec.width) * spec.height * spec.nchannels > 1e9)
    die(p.string() + ": unusable image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height));
  Image img{spec.width, spec.height, spec.nchannels, {}};
  img.px.resize(size_t(img.w) * img.h * img.c);
  if (!in->read_image(0, 0, 0, img.c, OIIO::TypeDesc::FLOAT, img.px.data())) die(p.string() + ": cannot read: " + in->geterror());
  in->close();
  if (texture_order) {
    const size_t row = size_t(img.w) * img.c;
    for (int y = 0; y < img.h / 2; ++y) std::swap_ranges(&img.px[size_t(y) * row], &img.px[size_t(y) * row] + row, &img.px[size_t(img.h - 1 - y) * row]);
  }
  return img;
}

void write_png(const fs::path& p, int w, int h, const std::vector<unsigned char>& rgb_top_first) {
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) die(p.string() + ": cannot write: " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb_top_first.data()) || !out->close())
    die(p.string() + ": cannot write: " + out->geterror());
}

// ---------------------------------------------------------------------------------------------------------------
// Vulkan: one device, one queue, one-shot command buffers; every call's result is checked.
const char* result_name(VkResult r) {
  switch (r) {
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER (no Vulkan driver)";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    default: return "VkResult error";
  }
}

void check(VkResult r, const std::string& what) {
  if (r != VK_SUCCESS) die(what + " failed: " + result_name(r) + " (" + std::to_string(int(r)) + ")");
}

struct Vk {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice phys = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  std::vector<std::function<void()>> cleanup;  // destroys what was made, last first (finish())

  void defer(std::function<void()> f) { cleanup.push_back(std::move(f)); }

  VkDeviceMemory allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags want, const std::string& what) {
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
      if ((req.memoryTypeBits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) {
        VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size, i};
        VkDeviceMemory mem;
        check(vkAllocateMemory(device, &ai, nullptr, &mem), "vkAllocateMemory (" + what + ")");
        defer([this, mem] { vkFreeMemory(device, mem, nullptr); });
        return mem;
      }
    die("no suitable memory type for " + what);
  }

  VkCommandBuffer begin() {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, pool, VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
    VkCommandBuffer cb;
    check(vkAllocateCommandBuffers(device, &ai, &cb), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, nullptr, VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT, nullptr};
    check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
    return cb;
  }

  // Submits, waits (at most 10 minutes: a CPU device draws the heaviest material in seconds) and frees.
  void submit(VkCommandBuffer cb, const std::string& what) {
    check(vkEndCommandBuffer(cb), "vkEndCommandBuffer (" + what + ")");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, nullptr, 0};
    VkFence fence;
    check(vkCreateFence(device, &fi, nullptr, &fence), "vkCreateFence");
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO, nullptr, 0, nullptr, nullptr, 1, &cb, 0, nullptr};
    check(vkQueueSubmit(queue, 1, &si, fence), "vkQueueSubmit (" + what + ")");
    VkResult r = vkWaitForFences(device, 1, &fence, VK_TRUE, 600ull * 1000 * 1000 * 1000);
    if (r == VK_TIMEOUT) die(what + ": the device did not finish within 600 s");
    check(r, "vkWaitForFences (" + what + ")");
    vkDestroyFence(device, fence, nullptr);
    vkFreeCommandBuffers(device, pool, 1, &cb);
  }

  void finish() {
    if (device) vkDeviceWaitIdle(device);
    for (auto it = cleanup.rbegin(); it != cleanup.rend(); ++it) (*it)();
    cleanup.clear();
    if (pool) vkDestroyCommandPool(device, pool, nullptr);
    if (device) vkDestroyDevice(device, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

// Headless: an instance with no extensions (nothing is presented), the first physical device with a graphics
// queue (or the one RELIEF_VK_DEVICE names), one queue, no features beyond Vulkan 1.0's core.
void init_vulkan(Vk& vk) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO, nullptr, "relief-export-vk-host", 1, nullptr, 0, VK_API_VERSION_1_0};
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, nullptr, 0, &app, 0, nullptr, 0, nullptr};
  const char* validation = "VK_LAYER_KHRONOS_validation";
  if (const char* e = std::getenv("RELIEF_VK_VALIDATION"); e && *e && std::string(e) != "0") {
    uint32_t n = 0;
    check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
    std::vector<VkLayerProperties> layers(n);
    check(vkEnumerateInstanceLayerProperties(&n, layers.data()), "vkEnumerateInstanceLayerProperties");
    bool found = false;
    for (const auto& l : layers) found = found || std::string(l.layerName) == validation;
    if (found) {
      ici.enabledLayerCount = 1;
      ici.ppEnabledLayerNames = &validation;
    } else {
      std::fprintf(stderr, "relief-export-vk-host: RELIEF_VK_VALIDATION: %s is not installed\n", validation);
    }
  }
  check(vkCreateInstance(&ici, nullptr, &vk.instance), "vkCreateInstance");

  uint32_t n = 0;
  check(vkEnumeratePhysicalDevices(vk.instance, &n, nullptr), "vkEnumeratePhysicalDevices");
  if (n == 0) die("no Vulkan physical device (is mesa-vulkan-drivers installed?)");
  std::vector<VkPhysicalDevice> devices(n);
  check(vkEnumeratePhysicalDevices(vk.instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
  const char* want = std::getenv("RELIEF_VK_DEVICE");
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    if (want && *want && std::string(p.deviceName).find(want) == std::string::npos) continue;
    uint32_t nf = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nf, nullptr);
    std::vector<VkQueueFamilyProperties> families(nf);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nf, families.data());
    for (uint32_t f = 0; f < nf; ++f)
      if (families[f].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
        vk.phys = d;
        vk.props = p;
        vk.family = f;
        break;
      }
    if (vk.phys) break;
  }
  if (!vk.phys) die(want && *want ? std::string("no Vulkan device named like RELIEF_VK_DEVICE=") + want + " with a graphics queue"
                                  : "no Vulkan device with a graphics queue");
  vkGetPhysicalDeviceMemoryProperties(vk.phys, &vk.memory);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, vk.family, 1, &priority};
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, nullptr, 0, 1, &qci, 0, nullptr, 0, nullptr, nullptr};
  check(vkCreateDevice(vk.phys, &dci, nullptr, &vk.device), "vkCreateDevice");
  vkGetDeviceQueue(vk.device, vk.family, 0, &vk.queue);
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, nullptr, 0, vk.family};
  check(vkCreateCommandPool(vk.device, &pci, nullptr, &vk.pool), "vkCreateCommandPool");
}

// A host-visible, coherent buffer, mapped for its whole life (vertices, indices, uniform blocks, staging, readback).
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  void* data = nullptr;
};
Buffer make_buffer(Vk& vk, VkDeviceSize size, VkBufferUsageFlags usage, const std::string& what) {
  Buffer b;
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, nullptr, 0, size, usage, VK_SHARING_MODE_EXCLUSIVE, 0, nullptr};
  check(vkCreateBuffer(vk.device, &bci, nullptr, &b.buffer), "vkCreateBuffer (" + what + ")");
  VkBuffer buf = b.buffer;
  VkDevice dev = vk.device;
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(vk.device, b.buffer, &req);
  VkDeviceMemory mem = vk.allocate(req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, what);
  vk.defer([dev, buf] { vkDestroyBuffer(dev, buf, nullptr); });  // after the memory in creation order: destroyed first
  check(vkBindBufferMemory(vk.device, b.buffer, mem, 0), "vkBindBufferMemory (" + what + ")");
  check(vkMapMemory(vk.device, mem, 0, VK_WHOLE_SIZE, 0, &b.data), "vkMapMemory (" + what + ")");
  return b;
}

// A device-local image and a view of it.
struct GpuImage {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};
GpuImage make_image(Vk& vk, VkImageType type, VkFormat format, VkExtent3D extent, uint32_t levels, VkSampleCountFlagBits samples,
                    VkImageUsageFlags usage, VkImageAspectFlags aspect, VkComponentMapping swizzle, const std::string& what) {
  VkImageFormatProperties limits;
  check(vkGetPhysicalDeviceImageFormatProperties(vk.phys, format, type, VK_IMAGE_TILING_OPTIMAL, usage, 0, &limits),
        "vkGetPhysicalDeviceImageFormatProperties (" + what + ": format " + std::to_string(int(format)) + ")");
  if (extent.width > limits.maxExtent.width || extent.height > limits.maxExtent.height || extent.depth > limits.maxExtent.depth ||
      levels > limits.maxMipLevels || !(limits.sampleCounts & samples))
    die(what + ": " + std::to_string(extent.width) + "x" + std::to_string(extent.height) + "x" + std::to_string(extent.depth) + ", " +
        std::to_string(levels) + " levels, " + std::to_string(int(samples)) + " samples: beyond what this device allows for its format");
  GpuImage g;
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, nullptr, 0, type, format, extent, levels, 1, samples, VK_IMAGE_TILING_OPTIMAL,
                        usage, VK_SHARING_MODE_EXCLUSIVE, 0, nullptr, VK_IMAGE_LAYOUT_UNDEFINED};
  check(vkCreateImage(vk.device, &ici, nullptr, &g.image), "vkCreateImage (" + what + ")");
  VkDevice dev = vk.device;
  VkImage img = g.image;
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(vk.device, g.image, &req);
  VkDeviceMemory mem = vk.allocate(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, what);
  vk.defer([dev, img] { vkDestroyImage(dev, img, nullptr); });
  check(vkBindImageMemory(vk.device, g.image, mem, 0), "vkBindImageMemory (" + what + ")");
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, nullptr, 0, g.image,
                            type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D : VK_IMAGE_VIEW_TYPE_2D, format, swizzle,
                            {aspect, 0, levels, 0, 1}};
  check(vkCreateImageView(vk.device, &vci, nullptr, &g.view), "vkCreateImageView (" + what + ")");
  VkImageView view = g.view;
  vk.defer([dev, view] { vkDestroyImageView(dev, view, nullptr); });
  return g;
}

void image_barrier(VkCommandBuffer cb, VkImage image, uint32_t level, uint32_t count, VkImageLayout from, VkImageLayout to,
                   VkAccessFlags src_access, VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER, nullptr, src_access, dst_access, from, to,
                         VK_QUEUE_FAMILY_IGNORED, VK_QUEUE_FAMILY_IGNORED, image, {VK_IMAGE_ASPECT_COLOR_BIT, level, count, 0, 1}};
  vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

// ---------------------------------------------------------------------------------------------------------------
// Textures, as each samplers[] entry says: format, filter, mips, wrap, swizzle; baked data as one level of floats.

// The Vulkan format for a manifest format (gl_internal_format): the same bits, UNORM for 8/16 bits (never sRGB:
// conventions.color), SFLOAT for 32; three channels padded to four (alpha: format.pad_alpha).
struct TexFormat {
  VkFormat format;
  int channels;  // in the Vulkan format (after padding)
  int bytes;     // per channel: 1 (UNORM8), 2 (UNORM16), 4 (float)
};
TexFormat tex_format(const Field& f) {
  static const std::map<std::string, TexFormat> k = {
      {"R8", {VK_FORMAT_R8_UNORM, 1, 1}},
      {"RG8", {VK_FORMAT_R8G8_UNORM, 2, 1}},
      {"RGB8", {VK_FORMAT_R8G8B8A8_UNORM, 4, 1}},
      {"RGBA8", {VK_FORMAT_R8G8B8A8_UNORM, 4, 1}},
      {"R16", {VK_FORMAT_R16_UNORM, 1, 2}},
      {"RG16", {VK_FORMAT_R16G16_UNORM, 2, 2}},
      {"RGB16", {VK_FORMAT_R16G16B16A16_UNORM, 4, 2}},
      {"RGBA16", {VK_FORMAT_R16G16B16A16_UNORM, 4, 2}},
      {"R32F", {VK_FORMAT_R32_SFLOAT, 1, 4}},
      {"RG32F", {VK_FORMAT_R32G32_SFLOAT, 2, 4}},
      {"RGB32F", {VK_FORMAT_R32G32B32A32_SFLOAT, 4, 4}},
      {"RGBA32F", {VK_FORMAT_R32G32B32A32_SFLOAT, 4, 4}}};
  auto it = k.find(f.str());
  if (it == k.end()) f.bad("is \"" + f.str() + "\", not a format this host knows (R8 .. RGBA8, R16 .. RGBA16, R32F .. RGBA32F)");
  return it->second;
}

struct Texture {
  std::string name;
  uint32_t set = 0, binding = 0;
  GpuImage image;
  VkSampler sampler = VK_NULL_HANDLE;
};

Texture upload_texture(Vk& vk, const fs::path& root, const Field& s) {
  Texture t;
  t.name = s["name"].str();
  t.set = uint32_t(s["binding"]["spirv_set"].integer(0, 31));
  t.binding = uint32_t(s["binding"]["spirv_binding"].integer(0, 1 << 20));
  const std::string type = s["type"].str();
  if (type != "sampler2D" && type != "sampler3D") s["type"].bad("is \"" + type + "\", not sampler2D or sampler3D");
  const bool is3d = type == "sampler3D";
  const Field f = s["format"];
  TexFormat tf = tex_format(f["gl_internal_format"]);
  const fs::path file = root / s["file"].str();
  Image img = load_image(file, true);

  // The file must be what the manifest says: its channels, and its size (a 3D texture's layers stacked in rows).
  const int layers = is3d ? s["baked"]["layers"].integer(1, 1 << 16) : 1;
  const int width = f["width"].integer(1, 1 << 16), height = f["height"].integer(1, 1 << 16);
  const int channels = f["channels"].integer(1, 4);
  if (img.c != channels) f["channels"].bad("says " + std::to_string(channels) + ", but " + file.string() + " has " + std::to_string(img.c) + " channels");
  if (channels > tf.channels) f["gl_internal_format"].bad("has fewer channels than the file's " + std::to_string(channels));
  if (img.w != width || img.h != height * layers)
    f.bad("(width, height" + std::string(is3d ? ", and " + s.where() + ".baked.layers" : "") + ") says " + std::to_string(width) + "x" +
          std::to_string(height) + (is3d ? " x " + std::to_string(layers) + " layers" : "") + ", but " + file.string() + " is " +
          std::to_string(img.w) + "x" + std::to_string(img.h));

  // Mips: "generate" is the full chain (down to 1x1), "none" a single level.
  const std::string mips = s["mips"].str();
  if (mips != "generate" && mips != "none") s["mips"].bad("is \"" + mips + "\", not generate or none");
  uint32_t levels = 1;
  if (mips == "generate")
    for (int d = std::max({width, height, layers}); d > 1 && levels < 32; d /= 2) ++levels;

  // Filters: GL's names; the min filter's mipmap part is Vulkan's mipmap mode.
  const std::string min = s["filter"]["min"].str(), mag = s["filter"]["mag"].str();
  auto filter = [&](const std::string& name, const Field& where) {
    if (name.rfind("nearest", 0) == 0) return VK_FILTER_NEAREST;
    if (name.rfind("linear", 0) == 0) return VK_FILTER_LINEAR;
    where.bad("is \"" + name + "\", not a GL filter name (nearest, linear, linear_mipmap_linear, ...)");
  };
  const VkFilter min_filter = filter(min, s["filter"]["min"]), mag_filter = filter(mag, s["filter"]["mag"]);
  const bool mipmapped = min.find("_mipmap_") != std::string::npos;
  const VkSamplerMipmapMode mip_mode = min.size() > 6 && min.compare(min.size() - 6, 6, "linear") == 0 && mipmapped
                                           ? VK_SAMPLER_MIPMAP_MODE_LINEAR
                                           : VK_SAMPLER_MIPMAP_MODE_NEAREST;
  const std::string wrap = s["wrap"].str();
  if (wrap != "repeat" && wrap != "clamp" && wrap != "mirror") s["wrap"].bad("is \"" + wrap + "\", not repeat, clamp or mirror");
  const VkSamplerAddressMode address = wrap == "clamp" ? VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE
                                       : wrap == "mirror" ? VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT
                                                          : VK_SAMPLER_ADDRESS_MODE_REPEAT;
  // "rrr1": one-channel images read as grey with alpha 1 (GL_TEXTURE_SWIZZLE_G/_B = GL_RED).
  VkComponentMapping swizzle{VK_COMPONENT_SWIZZLE_IDENTITY, VK_COMPONENT_SWIZZLE_IDENTITY, VK_COMPONENT_SWIZZLE_IDENTITY,
                             VK_COMPONENT_SWIZZLE_IDENTITY};
  if (f.has("swizzle")) {
    if (f["swizzle"].str() != "rrr1") f["swizzle"].bad("is \"" + f["swizzle"].str() + "\", not rrr1");
    swizzle = {VK_COMPONENT_SWIZZLE_R, VK_COMPONENT_SWIZZLE_R, VK_COMPONENT_SWIZZLE_R, VK_COMPONENT_SWIZZLE_ONE};
  }

  // What the format must support here: sampling, linear filtering where asked, blits for the mips.
  // 16-bit UNORM formats are optional in Vulkan: without them, the float format of as many channels
  // (targets.spirv.reference_needs); the mips are then made in float and differ from relief render's slightly.
  VkFormatFeatureFlags need = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
  if (min_filter == VK_FILTER_LINEAR || mag_filter == VK_FILTER_LINEAR || mip_mode == VK_SAMPLER_MIPMAP_MODE_LINEAR)
    need |= VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
  if (levels > 1) need |= VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
  auto supported = [&](VkFormat format) {
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(vk.phys, format, &fp);
    return (fp.optimalTilingFeatures & need) == need;
  };
  if (!supported(tf.format) && tf.bytes == 2) {
    static const VkFormat floats[] = {VK_FORMAT_R32_SFLOAT, VK_FORMAT_R32G32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT};
    std::printf("vulkan: %s: no sampling/filtering/blits of %s on this device: uploaded as 32-bit float\n", t.name.c_str(),
                f["gl_internal_format"].str().c_str());
    tf = {floats[tf.channels - 1], tf.channels, 4};
  }
  if (!supported(tf.format))
    die(t.name + ": this device cannot sample/filter/blit Vulkan format " + std::to_string(int(tf.format)) + " (" + f["gl_internal_format"].str() + ")");

  // Level 0 in the format's own type; a three-channel file's added alpha is format.pad_alpha (1, what GL reads
  // for a missing alpha, where the manifest does not say). Values read from an 8- or 16-bit file round back to
  // the file's own.
  const float pad = f.has("pad_alpha") ? float(f["pad_alpha"].number()) : 1.0f;
  const size_t texels = size_t(width) * height * layers;
  Buffer staging = make_buffer(vk, VkDeviceSize(texels) * tf.channels * tf.bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, t.name + " staging");
  for (size_t i = 0; i < texels; ++i)
    for (int k = 0; k < tf.channels; ++k) {
      float v = k < img.c ? img.px[i * img.c + k] : pad;
      size_t at = i * tf.channels + k;
      if (tf.bytes == 1) static_cast<uint8_t*>(staging.data)[at] = uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
      else if (tf.bytes == 2) static_cast<uint16_t*>(staging.data)[at] = uint16_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
      else static_cast<float*>(staging.data)[at] = v;
    }

  t.image = make_image(vk, is3d ? VK_IMAGE_TYPE_3D : VK_IMAGE_TYPE_2D, tf.format, {uint32_t(width), uint32_t(height), uint32_t(layers)},
                       levels, VK_SAMPLE_COUNT_1_BIT,
                       VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | (levels > 1 ? VkImageUsageFlags(VK_IMAGE_USAGE_TRANSFER_SRC_BIT) : 0u),
                       VK_IMAGE_ASPECT_COLOR_BIT, swizzle, t.name);
  VkCommandBuffer cb = vk.begin();
  const VkPipelineStageFlags shaders = VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  image_barrier(cb, t.image.image, 0, levels, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  VkBufferImageCopy copy{0, 0, 0, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1}, {0, 0, 0}, {uint32_t(width), uint32_t(height), uint32_t(layers)}};
  vkCmdCopyBufferToImage(cb, staging.buffer, t.image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  // The mip chain as glGenerateMipmap makes it in Mesa: level l from level l - 1, a linear blit to half the size
  // (rounded down, at least 1), in the texture's own format (so an 8-bit image's mips are rounded to 8 bits).
  int32_t w = width, h = height, d = layers;
  for (uint32_t l = 1; l < levels; ++l) {
    image_barrier(cb, t.image.image, l - 1, 1, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    const int32_t nw = std::max(1, w / 2), nh = std::max(1, h / 2), nd = std::max(1, d / 2);
    VkImageBlit blit{{VK_IMAGE_ASPECT_COLOR_BIT, l - 1, 0, 1}, {{0, 0, 0}, {w, h, d}}, {VK_IMAGE_ASPECT_COLOR_BIT, l, 0, 1}, {{0, 0, 0}, {nw, nh, nd}}};
    vkCmdBlitImage(cb, t.image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                   VK_FILTER_LINEAR);
    image_barrier(cb, t.image.image, l - 1, 1, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, shaders);
    w = nw, h = nh, d = nd;
  }
  image_barrier(cb, t.image.image, levels - 1, 1, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, shaders);
  vk.submit(cb, t.name + " upload");

  // The sampler. Without a mipmapped min filter, GL reads level 0 only: maxLod 0.25 is Vulkan's equivalent.
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO, nullptr, 0, mag_filter, min_filter, mip_mode, address, address, address,
                          0.0f, VK_FALSE, 1.0f, VK_FALSE, VK_COMPARE_OP_ALWAYS, 0.0f, mipmapped ? VK_LOD_CLAMP_NONE : 0.25f,
                          VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK, VK_FALSE};
  check(vkCreateSampler(vk.device, &sci, nullptr, &t.sampler), "vkCreateSampler (" + t.name + ")");
  VkDevice dev = vk.device;
  VkSampler smp = t.sampler;
  vk.defer([dev, smp] { vkDestroySampler(dev, smp, nullptr); });
  return t;
}

// ---------------------------------------------------------------------------------------------------------------
// Uniform blocks: std140 bytes from the manifest's layout (targets.spirv.blocks): each member at its offset; a
// mat3 is three vec4 columns.
struct Block {
  std::string name;
  uint32_t set = 0, binding = 0;
  Buffer buffer;
  VkDeviceSize size = 0;
};

Block make_block(Vk& vk, const Field& b, const std::map<std::string, std::vector<float>>& values) {
  Block out;
  out.name = b["name"].str();
  out.set = uint32_t(b["set"].integer(0, 31));
  out.binding = uint32_t(b["binding"].integer(0, 1 << 20));
  if (b.has("layout") && b["layout"].str() != "std140") b["layout"].bad("is not std140");
  out.size = VkDeviceSize(b["size"].integer(1, 1 << 16));
  std::vector<unsigned char> data(out.size, 0);
  static const std::map<std::string, size_t> floats_of = {{"float", 1}, {"int", 1}, {"bool", 1}, {"vec2", 2}, {"vec3", 3},
                                                          {"vec4", 4},  {"mat3", 9}, {"mat4", 16}};
  const Field members = b["members"];
  for (size_t i = 0; i < members.size(); ++i) {
    const Field m = members.at(i);
    const std::string name = m["name"].str(), type = m["type"].str();
    auto n = floats_of.find(type);
    if (n == floats_of.end()) m["type"].bad("is \"" + type + "\", a type this host does not know");
    auto it = values.find(name);
    if (it == values.end()) m["name"].bad("(" + name + ") is neither a scene uniform nor one of the manifest's uniforms");
    const std::vector<float>& v = it->second;
    if (v.size() != n->second) m.bad("(" + name + ", " + type + ") has a value of " + std::to_string(v.size()) + " numbers");
    const size_t off = size_t(m["offset"].integer(0, 1 << 16));
    const size_t bytes = type == "mat3" ? 16 * 2 + 12 : 4 * v.size();
    if (off % 4 || off + bytes > data.size()) m["offset"].bad("puts " + name + " outside the block's " + std::to_string(data.size()) + " bytes");
    if (type == "int" || type == "bool") {
      int32_t x = int32_t(std::lround(v[0]));
      std::memcpy(&data[off], &x, 4);
    } else if (type == "mat3") {
      for (int c = 0; c < 3; ++c) std::memcpy(&data[off + 16 * c], &v[3 * c], 12);
    } else {
      std::memcpy(&data[off], v.data(), bytes);
    }
  }
  out.buffer = make_buffer(vk, out.size, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, out.name);
  std::memcpy(out.buffer.data, data.data(), data.size());
  return out;
}

// A SPIR-V module from the package (a whole number of 32-bit words, starting with SPIR-V's magic number).
VkShaderModule load_module(Vk& vk, const fs::path& root, const std::string& rel) {
  std::string bytes = read_file(root / rel);
  uint32_t magic = 0;
  if (bytes.size() >= 4) std::memcpy(&magic, bytes.data(), 4);
  if (bytes.size() < 20 || bytes.size() % 4 || magic != 0x07230203u) die((root / rel).string() + ": not a SPIR-V module");
  std::vector<uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, nullptr, 0, bytes.size(), words.data()};
  VkShaderModule mod;
  check(vkCreateShaderModule(vk.device, &ci, nullptr, &mod), "vkCreateShaderModule (" + rel + ")");
  VkDevice dev = vk.device;
  vk.defer([dev, mod] { vkDestroyShaderModule(dev, mod, nullptr); });
  return mod;
}

// The reference scene's plane (manifest reference.mesh): position 3, normal 3, uv 2, tangent 4 per vertex.
struct Mesh {
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
};
Mesh plane(int cells, float size) {
  Mesh m;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      float u = float(i) / cells, v = float(j) / cells;
      float vx[] = {(u - 0.5f) * size, (v - 0.5f) * size, 0, 0, 0, 1, u, v, 1, 0, 0, 1};
      m.vertices.insert(m.vertices.end(), std::begin(vx), std::end(vx));
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      uint32_t a = uint32_t(j * (cells + 1) + i), b = a + 1, c = a + uint32_t(cells) + 1, d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

}  // namespace

int main(int argc, char** argv) try {
  fs::path root, out, compare;
  bool flip_y = false;  // negate clip y (the framebuffer then holds the image top row first)
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) die(a + " needs a value");
      return argv[++i];
    };
    if (a == "-o") out = next();
    else if (a == "--flip-y") flip_y = true;
    else if (a == "--compare") compare = next();
    else if (!a.empty() && a[0] == '-') die("unknown option " + a);
    else if (root.empty()) root = a;
    else die("unexpected argument " + a);
  }
  if (root.empty() || out.empty()) die("usage: relief-export-vk-host PACKAGE -o OUT.png [--compare REF.png] [--flip-y]");

  // The manifest: the package's one .json file that is not its schema.
  std::error_code ec;
  if (!fs::is_directory(root, ec)) die(root.string() + ": not a folder");
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.path().extension() == ".json" && e.path().string().find(".schema.json") == std::string::npos) found.push_back(e.path());
  if (found.empty()) die(root.string() + ": no manifest (a .json file beside material.schema.json)");
  if (found.size() > 1) die(root.string() + ": more than one manifest (.json file); keep one package per folder");
  const fs::path manifest_path = found[0];
  json doc;
  try {
    doc = json::parse(read_file(manifest_path));
  } catch (const json::exception& e) {
    die(manifest_path.string() + ": not JSON: " + e.what());
  }
  const Field M(doc, manifest_path.string(), "");
  if (M["format"].str() != "relief-export" || M["version"].integer(0, 1 << 20) != 2)
    die(manifest_path.string() + ": not a version 2 Relief export manifest (fields format, version)");
  if (!M["targets"].has("spirv")) die(manifest_path.string() + ": field targets.spirv is missing: the package has no SPIR-V target");
  const Field T = M["targets"]["spirv"];

  // The reference scene (manifest reference).
  const Field R = M["reference"];
  const int W = R["image"]["width"].integer(1, 16384), H = R["image"]["height"].integer(1, 16384);
  const int samples = R["image"]["samples"].integer(1, 64);
  if (samples & (samples - 1)) R["image"]["samples"].bad("is not a power of two");
  const std::vector<float> background = R["image"]["background"].floats(3);
  const std::vector<float> clear = R["image"].has("clear_color") ? R["image"]["clear_color"].floats(4) : std::vector<float>{0, 0, 0, 0};
  const float clear_depth = R["image"].has("clear_depth") ? float(R["image"]["clear_depth"].number()) : 1.0f;
  // Each scene uniform's value from where its `reference` key says the reference scene holds it (manifests
  // without that key: the places docs/EXPORT.md's table names).
  static const std::map<std::string, std::string> documented = {{"u_model", "model"},          {"u_view_proj", "camera.view_proj"},
                                                                 {"u_normal_matrix", "normal_matrix"}, {"u_camera_pos", "camera.eye"},
                                                                 {"u_light_dir", "light.direction"}, {"u_world_per_uv", "world_per_uv"}};
  std::map<std::string, std::vector<float>> values;
  const Field scene_uniforms = M["scene_uniforms"];
  for (size_t i = 0; i < scene_uniforms.size(); ++i) {
    const Field u = scene_uniforms.at(i);
    const std::string name = u["name"].str();
    if (!u.has("reference") && !documented.count(name)) u.bad("(" + name + ") has no reference key saying where its value is");
    values[name] = R.path(u.has("reference") ? u["reference"].str() : documented.at(name)).floats();
  }
  // Vulkan's clip depth from GL's (reference.camera.projection_kind: OpenGL's, depth [-1, 1]): z' = (z + w) / 2;
  // with --flip-y also y' = -y. Column-major: element (row r, column c) at [c * 4 + r]; C * view_proj changes
  // its rows 2 (and 1).
  if (values.count("u_view_proj")) {
    std::vector<float>& vp = values["u_view_proj"];
    if (vp.size() != 16) M["scene_uniforms"].bad("u_view_proj's reference value is not 16 numbers");
    for (int c = 0; c < 4; ++c) {
      if (flip_y) vp[c * 4 + 1] = -vp[c * 4 + 1];
      vp[c * 4 + 2] = 0.5f * (vp[c * 4 + 2] + vp[c * 4 + 3]);
    }
  }
  const Field uniforms = M["uniforms"];
  for (size_t i = 0; i < uniforms.size(); ++i) values[uniforms.at(i)["name"].str()] = uniforms.at(i)["value"].floats();
  const Mesh mesh = plane(R["mesh"]["cells"].integer(1, 4096), float(R["mesh"]["size"].number()));
  // The state (reference.state): depth test, culling, winding; no blending.
  const Field S = R["state"];
  static const std::map<std::string, VkCompareOp> depth_ops = {{"less", VK_COMPARE_OP_LESS}, {"lequal", VK_COMPARE_OP_LESS_OR_EQUAL},
                                                                {"always", VK_COMPARE_OP_ALWAYS}};
  static const std::map<std::string, VkCullModeFlags> culls = {{"back", VK_CULL_MODE_BACK_BIT}, {"front", VK_CULL_MODE_FRONT_BIT},
                                                                {"none", VK_CULL_MODE_NONE}};
  if (!depth_ops.count(S["depth_test"].str())) S["depth_test"].bad("is \"" + S["depth_test"].str() + "\", not less, lequal or always");
  if (!culls.count(S["cull"].str())) S["cull"].bad("is \"" + S["cull"].str() + "\", not back, front or none");
  if (S["front_face"].str() != "ccw" && S["front_face"].str() != "cw") S["front_face"].bad("is not ccw or cw");
  if (S["blend"].str() != "none") S["blend"].bad("is \"" + S["blend"].str() + "\": this host draws without blending only");
  // Vulkan decides the winding in its y-down framebuffer. With GL's y the image lies mirrored there, and GL's
  // counter-clockwise front faces are Vulkan's clockwise ones; --flip-y mirrors it back.
  const bool ccw = S["front_face"].str() == "ccw";
  const VkFrontFace front = ccw == flip_y ? VK_FRONT_FACE_COUNTER_CLOCKWISE : VK_FRONT_FACE_CLOCKWISE;

  Vk vk;
  init_vulkan(vk);
  std::printf("vulkan: %s, Vulkan %u.%u.%u\n", vk.props.deviceName, VK_VERSION_MAJOR(vk.props.apiVersion),
              VK_VERSION_MINOR(vk.props.apiVersion), VK_VERSION_PATCH(vk.props.apiVersion));
  if (uint32_t(W) > vk.props.limits.maxFramebufferWidth || uint32_t(H) > vk.props.limits.maxFramebufferHeight)
    die("the reference image (" + std::to_string(W) + "x" + std::to_string(H) + ") is larger than this device's framebuffers");

  // Textures and uniform blocks; then the descriptor sets that hold them, by (set, binding) as the manifest says.
  std::vector<Texture> textures;
  const Field samplers = M["samplers"];
  for (size_t i = 0; i < samplers.size(); ++i) textures.push_back(upload_texture(vk, root, samplers.at(i)));
  std::vector<Block> blocks;
  const Field block_list = T["blocks"];
  for (size_t i = 0; i < block_list.size(); ++i) blocks.push_back(make_block(vk, block_list.at(i), values));

  std::map<uint32_t, std::map<uint32_t, VkDescriptorType>> sets;  // set -> binding -> type
  auto claim = [&](uint32_t set, uint32_t binding, VkDescriptorType type, const std::string& who) {
    if (sets[set].count(binding)) die(manifest_path.string() + ": " + who + " takes set " + std::to_string(set) + " binding " + std::to_string(binding) + ", already taken");
    sets[set][binding] = type;
  };
  for (const auto& b : blocks) claim(b.set, b.binding, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, "block " + b.name);
  for (const auto& t : textures) claim(t.set, t.binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, "sampler " + t.name);
  const uint32_t set_count = sets.empty() ? 0 : sets.rbegin()->first + 1;
  std::vector<VkDescriptorSetLayout> layouts(set_count);
  for (uint32_t s = 0; s < set_count; ++s) {  // every set up to the highest (an unused one stays empty)
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (const auto& [binding, type] : sets[s])
      bindings.push_back({binding, type, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, nullptr, 0, uint32_t(bindings.size()), bindings.data()};
    check(vkCreateDescriptorSetLayout(vk.device, &ci, nullptr, &layouts[s]), "vkCreateDescriptorSetLayout");
    VkDevice dev = vk.device;
    VkDescriptorSetLayout l = layouts[s];
    vk.defer([dev, l] { vkDestroyDescriptorSetLayout(dev, l, nullptr); });
  }
  VkDescriptorPoolSize pool_sizes[] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, uint32_t(std::max<size_t>(1, blocks.size()))},
                                       {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(std::max<size_t>(1, textures.size()))}};
  VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, nullptr, 0, std::max(1u, set_count), 2, pool_sizes};
  VkDescriptorPool descriptor_pool;
  check(vkCreateDescriptorPool(vk.device, &dpci, nullptr, &descriptor_pool), "vkCreateDescriptorPool");
  vk.defer([&vk, descriptor_pool] { vkDestroyDescriptorPool(vk.device, descriptor_pool, nullptr); });
  std::vector<VkDescriptorSet> descriptor_sets(set_count);
  if (set_count) {
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, nullptr, descriptor_pool, set_count, layouts.data()};
    check(vkAllocateDescriptorSets(vk.device, &ai, descriptor_sets.data()), "vkAllocateDescriptorSets");
  }
  std::vector<VkDescriptorBufferInfo> buffer_infos(blocks.size());
  std::vector<VkDescriptorImageInfo> image_infos(textures.size());
  std::vector<VkWriteDescriptorSet> writes;
  for (size_t i = 0; i < blocks.size(); ++i) {
    buffer_infos[i] = {blocks[i].buffer.buffer, 0, blocks[i].size};
    writes.push_back({VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, descriptor_sets[blocks[i].set], blocks[i].binding, 0, 1,
                      VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, nullptr, &buffer_infos[i], nullptr});
  }
  for (size_t i = 0; i < textures.size(); ++i) {
    image_infos[i] = {textures[i].sampler, textures[i].image.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    writes.push_back({VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, descriptor_sets[textures[i].set], textures[i].binding, 0, 1,
                      VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, &image_infos[i], nullptr, nullptr});
  }
  vkUpdateDescriptorSets(vk.device, uint32_t(writes.size()), writes.data(), 0, nullptr);
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, nullptr, 0, set_count, layouts.data(), 0, nullptr};
  VkPipelineLayout pipeline_layout;
  check(vkCreatePipelineLayout(vk.device, &plci, nullptr, &pipeline_layout), "vkCreatePipelineLayout");
  vk.defer([&vk, pipeline_layout] { vkDestroyPipelineLayout(vk.device, pipeline_layout, nullptr); });

  // Attachments: a multisampled colour target in the reference's float format, its depth, a single-sample
  // resolve target (render-pass resolve: the average of the samples, as GL's blit of a multisampled buffer).
  const std::string color_name = R["image"]["color_format"].str(), depth_name = R["image"]["depth_format"].str();
  static const std::map<std::string, VkFormat> color_formats = {
      {"RGBA32F", VK_FORMAT_R32G32B32A32_SFLOAT}, {"RGBA16F", VK_FORMAT_R16G16B16A16_SFLOAT}, {"RGBA8", VK_FORMAT_R8G8B8A8_UNORM}};
  static const std::map<std::string, std::vector<VkFormat>> depth_formats = {
      {"DEPTH_COMPONENT24", {VK_FORMAT_X8_D24_UNORM_PACK32, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D32_SFLOAT}},
      {"DEPTH_COMPONENT32F", {VK_FORMAT_D32_SFLOAT}},
      {"DEPTH_COMPONENT16", {VK_FORMAT_D16_UNORM}}};
  if (!color_formats.count(color_name)) R["image"]["color_format"].bad("is \"" + color_name + "\", not RGBA32F, RGBA16F or RGBA8");
  if (!depth_formats.count(depth_name)) R["image"]["depth_format"].bad("is \"" + depth_name + "\", not DEPTH_COMPONENT24, 32F or 16");
  const VkFormat color_format = color_formats.at(color_name);
  VkFormat depth_format = VK_FORMAT_UNDEFINED;
  const auto ms = VkSampleCountFlagBits(samples);
  for (VkFormat f : depth_formats.at(depth_name)) {
    VkImageFormatProperties p;
    if (depth_format == VK_FORMAT_UNDEFINED &&
        vkGetPhysicalDeviceImageFormatProperties(vk.phys, f, VK_IMAGE_TYPE_2D, VK_IMAGE_TILING_OPTIMAL,
                                                 VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, 0, &p) == VK_SUCCESS &&
        (p.sampleCounts & ms))
      depth_format = f;
  }
  if (depth_format == VK_FORMAT_UNDEFINED)
    die("this device has no " + depth_name + " depth format with " + std::to_string(samples) + " samples (reference.image.depth_format, samples)");
  const bool resolve = samples > 1;
  const VkComponentMapping identity{VK_COMPONENT_SWIZZLE_IDENTITY, VK_COMPONENT_SWIZZLE_IDENTITY, VK_COMPONENT_SWIZZLE_IDENTITY,
                                    VK_COMPONENT_SWIZZLE_IDENTITY};
  const VkExtent3D extent{uint32_t(W), uint32_t(H), 1};
  GpuImage final_color = make_image(vk, VK_IMAGE_TYPE_2D, color_format, extent, 1, VK_SAMPLE_COUNT_1_BIT,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT, identity,
                                    "the colour target");
  GpuImage ms_color = resolve ? make_image(vk, VK_IMAGE_TYPE_2D, color_format, extent, 1, ms, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                           VK_IMAGE_ASPECT_COLOR_BIT, identity, "the multisampled colour target")
                              : final_color;
  GpuImage depth = make_image(vk, VK_IMAGE_TYPE_2D, depth_format, extent, 1, ms, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                              VK_IMAGE_ASPECT_DEPTH_BIT, identity, "the depth target");

  VkAttachmentDescription attachments[3] = {
      {0, color_format, ms, VK_ATTACHMENT_LOAD_OP_CLEAR, resolve ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
       VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
       resolve ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL},
      {0, depth_format, ms, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
       VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL},
      {0, color_format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_STORE, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
       VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL}};
  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}, depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL},
      resolve_ref{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{0, VK_PIPELINE_BIND_POINT_GRAPHICS, 0, nullptr, 1, &color_ref, resolve ? &resolve_ref : nullptr, &depth_ref, 0, nullptr};
  // The resolved image is then copied out: its writes must be done before the transfer reads it.
  VkSubpassDependency after{0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, 0};
  VkRenderPassCreateInfo rpci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO, nullptr, 0, resolve ? 3u : 2u, attachments, 1, &subpass, 1, &after};
  VkRenderPass render_pass;
  check(vkCreateRenderPass(vk.device, &rpci, nullptr, &render_pass), "vkCreateRenderPass");
  vk.defer([&vk, render_pass] { vkDestroyRenderPass(vk.device, render_pass, nullptr); });
  VkImageView views[3] = {ms_color.view, depth.view, final_color.view};
  VkFramebufferCreateInfo fbci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO, nullptr, 0, render_pass, resolve ? 3u : 2u, views, uint32_t(W), uint32_t(H), 1};
  VkFramebuffer framebuffer;
  check(vkCreateFramebuffer(vk.device, &fbci, nullptr, &framebuffer), "vkCreateFramebuffer");
  vk.defer([&vk, framebuffer] { vkDestroyFramebuffer(vk.device, framebuffer, nullptr); });

  // The shaders. Specialization constant 0 (RELIEF_DEPTH_ZERO_TO_ONE) is set true in the modules that the
  // manifest lists for it: this host's clip depth is [0, 1]. Other constants keep their defaults.
  const std::string vert_rel = T["vertex"].str(), frag_rel = T["fragment"].str();
  VkShaderModule vert = load_module(vk, root, vert_rel), frag = load_module(vk, root, frag_rel);
  struct Spec {
    std::vector<VkSpecializationMapEntry> entries;
    std::vector<VkBool32> data;
    VkSpecializationInfo info{};
  } spec[2];
  if (T.has("specialization_constants")) {
    const Field sc = T["specialization_constants"];
    for (size_t i = 0; i < sc.size(); ++i) {
      const Field c = sc.at(i);
      if (c["name"].str() != "RELIEF_DEPTH_ZERO_TO_ONE") continue;
      if (c["type"].str() != "bool") c["type"].bad("is not bool");
      const uint32_t id = uint32_t(c["id"].integer(0, 1 << 20));
      const Field mods = c["modules"];
      for (size_t k = 0; k < mods.size(); ++k)
        for (int stage = 0; stage < 2; ++stage)
          if (mods.at(k).str() == (stage ? frag_rel : vert_rel)) {
            spec[stage].entries.push_back({id, uint32_t(spec[stage].data.size() * sizeof(VkBool32)), sizeof(VkBool32)});
            spec[stage].data.push_back(VK_TRUE);
          }
    }
  }
  for (auto& s : spec)
    s.info = {uint32_t(s.entries.size()), s.entries.data(), s.data.size() * sizeof(VkBool32), s.data.data()};
  VkPipelineShaderStageCreateInfo stages[2] = {
      {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main", &spec[0].info},
      {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main", &spec[1].info}};

  // Vertex input: one interleaved buffer; each attribute at the manifest's location.
  static const std::map<std::string, std::pair<uint32_t, std::string>> layout = {
      {"a_position", {0, "vec3"}}, {"a_normal", {3, "vec3"}}, {"a_uv", {6, "vec2"}}, {"a_tangent", {8, "vec4"}}};
  static const std::map<std::string, VkFormat> attr_formats = {
      {"vec2", VK_FORMAT_R32G32_SFLOAT}, {"vec3", VK_FORMAT_R32G32B32_SFLOAT}, {"vec4", VK_FORMAT_R32G32B32A32_SFLOAT}};
  std::vector<VkVertexInputAttributeDescription> attrs;
  const Field attributes = M["attributes"];
  for (size_t i = 0; i < attributes.size(); ++i) {
    const Field a = attributes.at(i);
    auto it = layout.find(a["name"].str());
    if (it == layout.end()) a["name"].bad("is \"" + a["name"].str() + "\", not an attribute of the reference mesh");
    if (a["type"].str() != it->second.second) a["type"].bad("is not " + it->second.second);
    attrs.push_back({uint32_t(a["location"].integer(0, 31)), 0, attr_formats.at(it->second.second), it->second.first * uint32_t(sizeof(float))});
  }
  VkVertexInputBindingDescription vbinding{0, 12 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
  VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO, nullptr, 0, 1, &vbinding,
                                                    uint32_t(attrs.size()), attrs.data()};
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO, nullptr, 0,
                                                  VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, VK_FALSE};
  VkViewport viewport{0, 0, float(W), float(H), 0.0f, 1.0f};
  VkRect2D scissor{{0, 0}, {uint32_t(W), uint32_t(H)}};
  VkPipelineViewportStateCreateInfo viewport_state{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO, nullptr, 0, 1, &viewport, 1, &scissor};
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO, nullptr, 0, VK_FALSE, VK_FALSE,
                                                VK_POLYGON_MODE_FILL, culls.at(S["cull"].str()), front, VK_FALSE, 0, 0, 0, 1.0f};
  // No per-sample shading: the fragment shader runs once per pixel, as in `relief render`.
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO, nullptr, 0, ms, VK_FALSE, 0.0f,
                                                   nullptr, VK_FALSE, VK_FALSE};
  VkPipelineDepthStencilStateCreateInfo depth_state{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO, nullptr, 0, VK_TRUE, VK_TRUE,
                                                    depth_ops.at(S["depth_test"].str()), VK_FALSE, VK_FALSE, {}, {}, 0.0f, 1.0f};
  VkPipelineColorBlendAttachmentState blend_attachment{};
  blend_attachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO, nullptr, 0, VK_FALSE, VK_LOGIC_OP_COPY, 1,
                                            &blend_attachment, {0, 0, 0, 0}};
  VkGraphicsPipelineCreateInfo gpci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, nullptr, 0, 2, stages, &vertex_input, &assembly, nullptr,
                                    &viewport_state, &raster, &multisample, &depth_state, &blend, nullptr, pipeline_layout, render_pass, 0,
                                    VK_NULL_HANDLE, -1};
  VkPipeline pipeline;
  check(vkCreateGraphicsPipelines(vk.device, VK_NULL_HANDLE, 1, &gpci, nullptr, &pipeline), "vkCreateGraphicsPipelines");
  vk.defer([&vk, pipeline] { vkDestroyPipeline(vk.device, pipeline, nullptr); });

  // The mesh, and a buffer to read the image back into.
  Buffer vbuf = make_buffer(vk, mesh.vertices.size() * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, "vertices");
  std::memcpy(vbuf.data, mesh.vertices.data(), mesh.vertices.size() * sizeof(float));
  Buffer ibuf = make_buffer(vk, mesh.indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, "indices");
  std::memcpy(ibuf.data, mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t));
  Buffer readback = make_buffer(vk, VkDeviceSize(W) * H * 4 * sizeof(float), VK_BUFFER_USAGE_TRANSFER_DST_BIT, "readback");

  // Draw, resolve (end of the render pass), copy out.
  VkCommandBuffer cb = vk.begin();
  VkClearValue clears[3];
  clears[0].color = {{clear[0], clear[1], clear[2], clear[3]}};
  clears[1].depthStencil = {clear_depth, 0};
  clears[2].color = clears[0].color;
  VkRenderPassBeginInfo rpbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, nullptr, render_pass, framebuffer, scissor, resolve ? 3u : 2u, clears};
  vkCmdBeginRenderPass(cb, &rpbi, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  if (set_count) vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_layout, 0, set_count, descriptor_sets.data(), 0, nullptr);
  VkDeviceSize zero = 0;
  vkCmdBindVertexBuffers(cb, 0, 1, &vbuf.buffer, &zero);
  vkCmdBindIndexBuffer(cb, ibuf.buffer, 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cb, uint32_t(mesh.indices.size()), 1, 0, 0, 0);
  vkCmdEndRenderPass(cb);
  VkBufferImageCopy copy{0, 0, 0, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1}, {0, 0, 0}, extent};
  vkCmdCopyImageToBuffer(cb, final_color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &copy);
  VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT,
                                VK_QUEUE_FAMILY_IGNORED, VK_QUEUE_FAMILY_IGNORED, readback.buffer, 0, VK_WHOLE_SIZE};
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &to_host, 0, nullptr);
  vk.submit(cb, "the draw");

  // Composite over the background (reference.image.composite) and round to 8 bits, top row first as the PNG is
  // stored: framebuffer row H - 1 - y (GL's y: the framebuffer is bottom row first), or row y with --flip-y.
  const float* pixels = static_cast<const float*>(readback.data);
  std::vector<unsigned char> rgb(size_t(W) * H * 3);
  std::vector<float> alpha(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const float* rgba = pixels + (size_t(flip_y ? y : H - 1 - y) * W + x) * 4;
      float a = std::clamp(rgba[3], 0.0f, 1.0f);
      alpha[i] = a;
      for (int c = 0; c < 3; ++c)
        rgb[i * 3 + c] = static_cast<unsigned char>(std::lround(std::clamp(rgba[c] + (1.0f - a) * background[c], 0.0f, 1.0f) * 255.0f));
    }
  vk.finish();
  write_png(out, W, H, rgb);
  int status = 0;

  if (!compare.empty()) {
    Image ref = load_image(compare, false);  // as stored, top row first, like rgb
    if (ref.w != W || ref.h != H || ref.c < 3) die(compare.string() + ": not a " + std::to_string(W) + "x" + std::to_string(H) + " RGB image");
    // Edge pixels (partial coverage, or next to a change of coverage) are left out: MSAA resolves may differ there.
    double sum = 0, worst = 0;
    long counted = 0, edge = 0, over = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        size_t i = size_t(y) * W + x;
        bool inside = alpha[i] > 0.5f, is_edge = alpha[i] > 0.0f && alpha[i] < 1.0f;
        for (int dy = -1; dy <= 1 && !is_edge; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            int xx = std::clamp(x + dx, 0, W - 1), yy = std::clamp(y + dy, 0, H - 1);
            if ((alpha[size_t(yy) * W + xx] > 0.5f) != inside) is_edge = true;
          }
        if (is_edge) {
          ++edge;
          continue;
        }
        double d = 0;
        for (int c = 0; c < 3; ++c) d += std::fabs(rgb[i * 3 + c] / 255.0 - ref.px[i * ref.c + c]);
        d /= 3;
        sum += d;
        worst = std::max(worst, d);
        over += d > 8.0 / 255.0;
        ++counted;
      }
    double mean = sum / double(std::max(1L, counted));
    bool ok = mean <= 0.01 / 255.0;  // as host.cpp: relief render samples the formats the manifest states
    std::printf("vulkan%s: mean |difference| %.4f/255 over %ld pixels (%ld edge pixels left out), max %.1f/255, %ld over 8/255: %s\n",
                flip_y ? " (--flip-y)" : "", mean * 255.0, counted, edge, worst * 255.0, over, ok ? "matches" : "DIFFERS");
    if (!ok) status = 1;
  }
  return status;
} catch (const std::exception& e) {  // a manifest value of an unexpected kind, out of memory: a setup error
  die(std::string("error: ") + e.what());
}

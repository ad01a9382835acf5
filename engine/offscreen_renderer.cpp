#include "engine/offscreen_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/command_buffer.h"
#include "shaders/spirv.h"

namespace handrig::engine {

namespace {

// Mirrors FrameUniforms in shaders/render_common.glsl (std140).
struct FrameUniforms {
  glm::mat4 view;
  glm::mat4 projection;
  glm::vec4 viewport;   // width, height, 1 / width, 1 / height
  glm::vec4 fill_dir;   // xyz towards the fill light, w: 1 perspective
  glm::vec4 light;      // ambient, headlight, fill, specular
  glm::vec4 material;   // shininess
};
static_assert(sizeof(FrameUniforms) == 192);

// One marker instance, as the marker vertex shader reads it.
struct MarkerInstance {
  float centre_radius[4];
  float colour[4];
  float outline[4];
  uint32_t world_size;
};
static_assert(sizeof(MarkerInstance) == 52);

constexpr uint64_t kWaitTimeoutNs = 60'000'000'000ull;

VkShaderModule CreateModule(VkDevice dev, std::span<const uint32_t> spirv) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = spirv.size_bytes();
  ci.pCode = spirv.data();
  VkShaderModule m = VK_NULL_HANDLE;
  Check(vkCreateShaderModule(dev, &ci, nullptr, &m), "vkCreateShaderModule");
  return m;
}

bool HasStencil(VkFormat f) { return f == VK_FORMAT_D24_UNORM_S8_UINT || f == VK_FORMAT_D32_SFLOAT_S8_UINT; }

std::string Size(size_t n) { return std::to_string(n); }

}  // namespace

// ------------------------------------------------------------------------------------------
// Cameras

glm::mat4 LookAt(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up) {
  return glm::lookAtRH(eye, target, up);
}

glm::mat4 OrthographicProjection(float half_height, float aspect, float near_plane, float far_plane) {
  glm::mat4 m(0.0f);
  m[0][0] = 1.0f / (half_height * aspect);
  m[1][1] = -1.0f / half_height;  // Vulkan's clip y points down
  m[2][2] = -1.0f / (far_plane - near_plane);
  m[3][2] = -near_plane / (far_plane - near_plane);
  m[3][3] = 1.0f;
  return m;
}

glm::mat4 PerspectiveProjection(float fov_y_radians, float aspect, float near_plane, float far_plane) {
  const float g = 1.0f / std::tan(0.5f * fov_y_radians);
  glm::mat4 m(0.0f);
  m[0][0] = g / aspect;
  m[1][1] = -g;
  m[2][2] = far_plane / (near_plane - far_plane);
  m[2][3] = -1.0f;
  m[3][2] = near_plane * far_plane / (near_plane - far_plane);
  return m;
}

Camera FrameBox(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& forward_in, const glm::vec3& up_in,
                uint32_t width, uint32_t height, Projection kind, float margin, float fov_y_radians) {
  if (width == 0 || height == 0) throw RenderError("FrameBox: the image has no pixels");
  if (!(glm::length(forward_in) > 0.0f)) throw RenderError("FrameBox: the view direction is zero");
  const glm::vec3 forward = glm::normalize(forward_in);
  glm::vec3 right = glm::cross(forward, up_in);
  if (glm::length(right) < 1e-6f * std::max(1.0f, glm::length(up_in))) {
    // `up` along the view direction: any perpendicular will do.
    right = glm::cross(forward, std::abs(forward.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0));
  }
  right = glm::normalize(right);
  const glm::vec3 up = glm::cross(right, forward);
  const glm::vec3 centre = 0.5f * (lo + hi);
  float ex = 0, ey = 0, ez = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    const glm::vec3 d = p - centre;
    ex = std::max(ex, std::abs(glm::dot(d, right)));
    ey = std::max(ey, std::abs(glm::dot(d, up)));
    ez = std::max(ez, std::abs(glm::dot(d, forward)));
  }
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float usable = std::max(0.05f, 1.0f - 2.0f * margin);
  const float size = std::max({ex, ey, ez, 1e-6f * (1.0f + glm::length(centre))});
  Camera cam;
  cam.kind = kind;
  if (kind == Projection::Orthographic) {
    float half_h = std::max(ey, ex / aspect) / usable;
    if (!(half_h > 0.0f)) half_h = size;
    const float pad = 0.1f * size;
    const float dist = ez + 2.0f * pad;
    cam.view = LookAt(centre - forward * dist, centre, up);
    cam.projection = OrthographicProjection(half_h, aspect, pad, dist + ez + pad);
    cam.pixels_per_unit = static_cast<float>(height) / (2.0f * half_h);
  } else {
    // The nearest eye distance at which every corner is inside the (margin-reduced) frustum.
    const float ty = std::tan(0.5f * fov_y_radians) * usable, tx = ty * aspect;
    float dist = 1.05f * ez + 0.05f * size;
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
      const glm::vec3 d = p - centre;
      const float dz = glm::dot(d, forward);
      dist = std::max({dist, std::abs(glm::dot(d, right)) / tx - dz, std::abs(glm::dot(d, up)) / ty - dz});
    }
    const float near_plane = std::max(0.9f * (dist - ez), 1e-4f * dist);
    cam.view = LookAt(centre - forward * dist, centre, up);
    cam.projection = PerspectiveProjection(fov_y_radians, aspect, near_plane, dist + 1.1f * ez + 0.01f * size);
  }
  return cam;
}

glm::vec3 ProjectToPixel(const Camera& camera, const glm::vec3& world, uint32_t width, uint32_t height) {
  const glm::vec4 clip = camera.projection * camera.view * glm::vec4(world, 1.0f);
  if (!(clip.w > 0.0f)) return glm::vec3(std::numeric_limits<float>::quiet_NaN());
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return {(ndc.x + 1.0f) * 0.5f * static_cast<float>(width), (ndc.y + 1.0f) * 0.5f * static_cast<float>(height),
          ndc.z};
}

// ------------------------------------------------------------------------------------------
// Inputs

JobCheck RenderMesh::Validate() const {
  if (positions.size() % 3 != 0) return {"positions hold " + Size(positions.size()) + " floats, not a multiple of 3 (xyz)"};
  const size_t n = positions.size() / 3;
  if (n > std::numeric_limits<uint32_t>::max()) return {"more than 2^32 vertices"};
  if (!normals.empty() && normals.size() != positions.size()) {
    return {Size(normals.size() / 3) + " normals for " + Size(n) + " vertices"};
  }
  if (!colours.empty() && colours.size() != 4 * n) {
    return {Size(colours.size()) + " colour bytes for " + Size(n) + " vertices (RGBA8: 4 per vertex)"};
  }
  if (indices.size() % 3 != 0) return {Size(indices.size()) + " indices, not whole triangles"};
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= n) return {"triangle " + Size(i / 3) + " uses vertex " + Size(indices[i]) + " of " + Size(n)};
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!std::isfinite(positions[i])) return {"vertex " + Size(i / 3) + " has a non-finite coordinate"};
  }
  return {};
}

JobCheck RenderFrame::Validate(uint32_t width, uint32_t height) const {
  const size_t want = static_cast<size_t>(width) * height * 4;
  if (rgba.size() != want) {
    return {"the output holds " + Size(rgba.size()) + " bytes, the " + Size(width) + " x " + Size(height) +
            " RGBA8 image needs " + Size(want)};
  }
  for (size_t i = 0; i < markers.size(); ++i) {
    const Marker& m = markers[i];
    if (!std::isfinite(m.position.x) || !std::isfinite(m.position.y) || !std::isfinite(m.position.z) ||
        !std::isfinite(m.radius) || m.radius < 0.0f) {
      return {"marker " + Size(i) + " has a non-finite position or a bad radius"};
    }
  }
  return {};
}

void RenderMesh::Check() const {
  if (const JobCheck c = Validate(); !c) throw RenderError("render mesh: " + c.why);
}

void RenderFrame::Check(uint32_t width, uint32_t height) const {
  if (const JobCheck c = Validate(width, height); !c) throw RenderError("render frame: " + c.why);
}

// ------------------------------------------------------------------------------------------
// Renderer

OffscreenRenderer::OffscreenRenderer(Context& ctx, const OffscreenRendererDesc& desc)
    : ctx_(ctx), width_(desc.width), height_(desc.height), force_staging_(desc.force_staging) {
  if (!ctx.info().has_graphics) {
    throw VulkanError("offscreen rendering needs a queue with graphics; device '" + ctx.info().name +
                      "' offers compute only");
  }
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(ctx.physical_device(), &props);
  const auto& limits = props.limits;
  if (width_ == 0 || height_ == 0 || width_ > limits.maxFramebufferWidth || height_ > limits.maxFramebufferHeight ||
      width_ > limits.maxImageDimension2D || height_ > limits.maxImageDimension2D) {
    throw RenderError("offscreen renderer: image size " + Size(width_) + " x " + Size(height_) +
                      " is outside the device's framebuffer limits (1.." + Size(limits.maxFramebufferWidth) + " x 1.." +
                      Size(limits.maxFramebufferHeight) + ")");
  }
  try {
    // Depth: the first format the device can attach (D16 or one of the others is guaranteed).
    for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D16_UNORM}) {
      VkFormatProperties fp;
      vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), f, &fp);
      if (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) {
        depth_format_ = f;
        break;
      }
    }
    if (depth_format_ == VK_FORMAT_UNDEFINED) throw VulkanError("the device offers no depth attachment format");

    // MSAA: the largest power of two up to max_samples that colour and depth both support.
    VkImageFormatProperties ifp{};
    Check(vkGetPhysicalDeviceImageFormatProperties(ctx.physical_device(), colour_format_, VK_IMAGE_TYPE_2D,
                                                   VK_IMAGE_TILING_OPTIMAL, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, 0, &ifp),
          "vkGetPhysicalDeviceImageFormatProperties");
    const VkSampleCountFlags supported =
        limits.framebufferColorSampleCounts & limits.framebufferDepthSampleCounts & ifp.sampleCounts;
    for (uint32_t s = 64; s > 1; s /= 2) {
      if (s <= desc.max_samples && (supported & s)) {
        samples_ = static_cast<VkSampleCountFlagBits>(s);
        break;
      }
    }

    const VkImageUsageFlags transient = VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT;
    if (samples_ != VK_SAMPLE_COUNT_1_BIT) {
      colour_ = CreateImage(colour_format_, samples_, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | transient,
                            VK_IMAGE_ASPECT_COLOR_BIT);
    }
    depth_ = CreateImage(depth_format_, samples_, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | transient,
                         VK_IMAGE_ASPECT_DEPTH_BIT | (HasStencil(depth_format_) ? VK_IMAGE_ASPECT_STENCIL_BIT : 0));
    resolved_ = CreateImage(colour_format_, VK_SAMPLE_COUNT_1_BIT,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            VK_IMAGE_ASPECT_COLOR_BIT);
    CreateRenderPass();
    CreatePipelines();

    VkDevice dev = ctx.device();
    uniforms_ = Buffer(ctx, sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostUpload);
    readback_ = Buffer(ctx, static_cast<VkDeviceSize>(width_) * height_ * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                       MemoryKind::HostReadback);
    markers_ = Buffer(ctx, 64 * sizeof(MarkerInstance), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryKind::HostUpload);

    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.maxSets = 1;
    dpi.poolSizeCount = 1;
    dpi.pPoolSizes = &pool_size;
    Check(vkCreateDescriptorPool(dev, &dpi, nullptr, &descriptor_pool_), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dai.descriptorPool = descriptor_pool_;
    dai.descriptorSetCount = 1;
    dai.pSetLayouts = &set_layout_;
    Check(vkAllocateDescriptorSets(dev, &dai, &descriptor_set_), "vkAllocateDescriptorSets");
    VkDescriptorBufferInfo dbi{uniforms_.handle(), 0, sizeof(FrameUniforms)};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = descriptor_set_;
    w.dstBinding = 0;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w.pBufferInfo = &dbi;
    vkUpdateDescriptorSets(dev, 1, &w, 0, nullptr);

    CreateCommandBuffer(ctx, &command_pool_, &cmd_);
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    Check(vkCreateFence(dev, &fci, nullptr, &fence_), "vkCreateFence");
    if (ctx.info().timestamp_period_ns > 0) {
      VkQueryPoolCreateInfo qpi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      qpi.queryType = VK_QUERY_TYPE_TIMESTAMP;
      qpi.queryCount = 2;
      Check(vkCreateQueryPool(dev, &qpi, nullptr, &queries_), "vkCreateQueryPool");
    }
  } catch (...) {
    Release();
    throw;
  }
}

OffscreenRenderer::~OffscreenRenderer() { Release(); }

void OffscreenRenderer::Release() {
  VkDevice dev = ctx_.device();
  // Render waits for its work, but one that threw (a timeout) may have left some running.
  if (in_flight_) vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX);
  if (queries_) vkDestroyQueryPool(dev, queries_, nullptr);
  if (fence_) vkDestroyFence(dev, fence_, nullptr);
  if (command_pool_) vkDestroyCommandPool(dev, command_pool_, nullptr);
  if (descriptor_pool_) vkDestroyDescriptorPool(dev, descriptor_pool_, nullptr);
  if (mesh_pipeline_) vkDestroyPipeline(dev, mesh_pipeline_, nullptr);
  if (marker_pipeline_) vkDestroyPipeline(dev, marker_pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
  if (framebuffer_) vkDestroyFramebuffer(dev, framebuffer_, nullptr);
  if (render_pass_) vkDestroyRenderPass(dev, render_pass_, nullptr);
  DestroyImage(colour_);
  DestroyImage(depth_);
  DestroyImage(resolved_);
  queries_ = VK_NULL_HANDLE;
  fence_ = VK_NULL_HANDLE;
  command_pool_ = VK_NULL_HANDLE;
  descriptor_pool_ = VK_NULL_HANDLE;
  mesh_pipeline_ = marker_pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
  framebuffer_ = VK_NULL_HANDLE;
  render_pass_ = VK_NULL_HANDLE;
}

OffscreenRenderer::Image OffscreenRenderer::CreateImage(VkFormat format, VkSampleCountFlagBits samples,
                                                        VkImageUsageFlags usage, VkImageAspectFlags aspect) {
  VkDevice dev = ctx_.device();
  Image img;
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = format;
  ici.extent = {width_, height_, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = samples;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  Check(vkCreateImage(dev, &ici, nullptr, &img.image), "vkCreateImage");
  try {
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, img.image, &req);
    // Attachments that never leave the render pass may live in lazily allocated (tile) memory.
    const VkMemoryPropertyFlags preferred =
        (usage & VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT) ? VK_MEMORY_PROPERTY_LAZILY_ALLOCATED_BIT : 0;
    uint32_t type = ctx_.FindMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, preferred);
    if (type == UINT32_MAX) type = ctx_.FindMemoryType(req.memoryTypeBits, 0);
    if (type == UINT32_MAX) throw VulkanError("no Vulkan memory type for a " + Size(width_) + " x " + Size(height_) + " image");
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = type;
    Check(vkAllocateMemory(dev, &mai, nullptr, &img.memory), "vkAllocateMemory(image)");
    Check(vkBindImageMemory(dev, img.image, img.memory, 0), "vkBindImageMemory");
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = img.image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format;
    vci.subresourceRange = {aspect, 0, 1, 0, 1};
    Check(vkCreateImageView(dev, &vci, nullptr, &img.view), "vkCreateImageView");
  } catch (...) {
    DestroyImage(img);
    throw;
  }
  return img;
}

void OffscreenRenderer::DestroyImage(Image& img) {
  VkDevice dev = ctx_.device();
  if (img.view) vkDestroyImageView(dev, img.view, nullptr);
  if (img.image) vkDestroyImage(dev, img.image, nullptr);
  if (img.memory) vkFreeMemory(dev, img.memory, nullptr);
  img = Image{};
}

void OffscreenRenderer::CreateRenderPass() {
  const bool msaa = samples_ != VK_SAMPLE_COUNT_1_BIT;
  std::vector<VkAttachmentDescription> attachments;
  VkAttachmentDescription colour{};
  colour.format = colour_format_;
  colour.samples = samples_;
  colour.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  colour.storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
  colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  colour.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  colour.finalLayout = msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  attachments.push_back(colour);
  VkAttachmentDescription depth{};
  depth.format = depth_format_;
  depth.samples = samples_;
  depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  depth.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  depth.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  attachments.push_back(depth);
  if (msaa) {
    VkAttachmentDescription resolve = colour;
    resolve.samples = VK_SAMPLE_COUNT_1_BIT;
    resolve.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    resolve.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    resolve.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    attachments.push_back(resolve);
  }
  VkAttachmentReference colour_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkAttachmentReference resolve_ref{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &colour_ref;
  subpass.pResolveAttachments = msaa ? &resolve_ref : nullptr;
  subpass.pDepthStencilAttachment = &depth_ref;

  constexpr VkPipelineStageFlags kAttachmentStages = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                                     VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                                     VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  VkSubpassDependency deps[2]{};
  // The previous frame's attachment writes and its readback copy come before this frame's
  // clears (and the layout transitions out of UNDEFINED).
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = kAttachmentStages | VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[0].dstStageMask = kAttachmentStages;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  // The colour (resolve) writes come before the readback copy.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;

  VkRenderPassCreateInfo rpi{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rpi.attachmentCount = static_cast<uint32_t>(attachments.size());
  rpi.pAttachments = attachments.data();
  rpi.subpassCount = 1;
  rpi.pSubpasses = &subpass;
  rpi.dependencyCount = 2;
  rpi.pDependencies = deps;
  Check(vkCreateRenderPass(ctx_.device(), &rpi, nullptr, &render_pass_), "vkCreateRenderPass");

  std::vector<VkImageView> views;
  if (msaa) {
    views = {colour_.view, depth_.view, resolved_.view};
  } else {
    views = {resolved_.view, depth_.view};
  }
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = render_pass_;
  fci.attachmentCount = static_cast<uint32_t>(views.size());
  fci.pAttachments = views.data();
  fci.width = width_;
  fci.height = height_;
  fci.layers = 1;
  Check(vkCreateFramebuffer(ctx_.device(), &fci, nullptr, &framebuffer_), "vkCreateFramebuffer");
}

void OffscreenRenderer::CreatePipelines() {
  VkDevice dev = ctx_.device();
  VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo dsl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dsl.bindingCount = 1;
  dsl.pBindings = &binding;
  Check(vkCreateDescriptorSetLayout(dev, &dsl, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 1;
  pli.pSetLayouts = &set_layout_;
  Check(vkCreatePipelineLayout(dev, &pli, nullptr, &layout_), "vkCreatePipelineLayout");

  // State both pipelines share.
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkViewport viewport{0.0f, 0.0f, static_cast<float>(width_), static_cast<float>(height_), 0.0f, 1.0f};
  VkRect2D scissor{{0, 0}, {width_, height_}};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.pViewports = &viewport;
  vp.scissorCount = 1;
  vp.pScissors = &scissor;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;  // two-sided: scans' winding is not trusted
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = samples_;

  auto build = [&](std::span<const uint32_t> vert, std::span<const uint32_t> frag,
                   const VkPipelineVertexInputStateCreateInfo& vi, bool depth_test, bool blend) {
    VkShaderModule vm = CreateModule(dev, vert);
    VkShaderModule fm = VK_NULL_HANDLE;
    try {
      fm = CreateModule(dev, frag);
    } catch (...) {
      vkDestroyShaderModule(dev, vm, nullptr);
      throw;
    }
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0].sType = stages[1].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vm;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fm;
    stages[1].pName = "main";
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = depth_test ? VK_TRUE : VK_FALSE;
    ds.depthWriteEnable = depth_test ? VK_TRUE : VK_FALSE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState att{};
    att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                         VK_COLOR_COMPONENT_A_BIT;
    if (blend) {
      att.blendEnable = VK_TRUE;
      att.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      att.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      att.colorBlendOp = VK_BLEND_OP_ADD;
      att.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      att.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      att.alphaBlendOp = VK_BLEND_OP_ADD;
    }
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &att;
    VkGraphicsPipelineCreateInfo gpi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    gpi.stageCount = 2;
    gpi.pStages = stages;
    gpi.pVertexInputState = &vi;
    gpi.pInputAssemblyState = &ia;
    gpi.pViewportState = &vp;
    gpi.pRasterizationState = &rs;
    gpi.pMultisampleState = &ms;
    gpi.pDepthStencilState = &ds;
    gpi.pColorBlendState = &cb;
    gpi.layout = layout_;
    gpi.renderPass = render_pass_;
    gpi.subpass = 0;
    VkPipeline pipeline = VK_NULL_HANDLE;
    const VkResult r = vkCreateGraphicsPipelines(dev, ctx_.pipeline_cache(), 1, &gpi, nullptr, &pipeline);
    vkDestroyShaderModule(dev, vm, nullptr);
    vkDestroyShaderModule(dev, fm, nullptr);
    Check(r, "vkCreateGraphicsPipelines");
    return pipeline;
  };

  // Mesh: one tightly packed array per attribute, so animation updates positions/normals alone.
  const VkVertexInputBindingDescription mesh_bindings[3] = {
      {0, 12, VK_VERTEX_INPUT_RATE_VERTEX}, {1, 12, VK_VERTEX_INPUT_RATE_VERTEX}, {2, 4, VK_VERTEX_INPUT_RATE_VERTEX}};
  const VkVertexInputAttributeDescription mesh_attributes[3] = {
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 1, VK_FORMAT_R32G32B32_SFLOAT, 0}, {2, 2, VK_FORMAT_R8G8B8A8_UNORM, 0}};
  VkPipelineVertexInputStateCreateInfo mesh_vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  mesh_vi.vertexBindingDescriptionCount = 3;
  mesh_vi.pVertexBindingDescriptions = mesh_bindings;
  mesh_vi.vertexAttributeDescriptionCount = 3;
  mesh_vi.pVertexAttributeDescriptions = mesh_attributes;
  mesh_pipeline_ = build(shaders::render_mesh_vert(), shaders::render_mesh_frag(), mesh_vi, true, false);

  const VkVertexInputBindingDescription marker_binding{0, sizeof(MarkerInstance), VK_VERTEX_INPUT_RATE_INSTANCE};
  const VkVertexInputAttributeDescription marker_attributes[4] = {
      {0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(MarkerInstance, centre_radius)},
      {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(MarkerInstance, colour)},
      {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(MarkerInstance, outline)},
      {3, 0, VK_FORMAT_R32_UINT, offsetof(MarkerInstance, world_size)}};
  VkPipelineVertexInputStateCreateInfo marker_vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  marker_vi.vertexBindingDescriptionCount = 1;
  marker_vi.pVertexBindingDescriptions = &marker_binding;
  marker_vi.vertexAttributeDescriptionCount = 4;
  marker_vi.pVertexAttributeDescriptions = marker_attributes;
  marker_pipeline_ = build(shaders::render_marker_vert(), shaders::render_marker_frag(), marker_vi, false, true);
}

void OffscreenRenderer::Write(DeviceArray& array, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes) {
  array.bytes = bytes;
  array.dirty = false;
  if (bytes == 0) return;
  if (array.device.size() < bytes) {
    array.device = Buffer(ctx_, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::Device);
    array.staging = Buffer();
    if (force_staging_ || !array.device.mapped()) {
      array.staging = Buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::HostUpload);
    }
  }
  // The device is done with the buffers: every caller waited for the last frame.
  const Buffer& host = array.staging.handle() ? array.staging : array.device;
  std::memcpy(host.mapped(), data, bytes);
  host.FlushHostWrites(0, bytes);
  array.dirty = array.staging.handle() != VK_NULL_HANDLE;
}

void OffscreenRenderer::SetMesh(const RenderMesh& mesh) {
  mesh.Check();
  WaitForFrame(kWaitTimeoutNs);
  const size_t n = mesh.positions.size() / 3;
  vertex_count_ = static_cast<uint32_t>(n);
  index_count_ = static_cast<uint32_t>(mesh.indices.size());
  has_normals_ = !mesh.normals.empty();
  Write(positions_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, mesh.positions.data(), mesh.positions.size_bytes());
  std::vector<float> zeros;
  if (!has_normals_) zeros.assign(3 * n, 0.0f);  // zero normals: the shader shades each triangle flat
  Write(normals_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, has_normals_ ? mesh.normals.data() : zeros.data(),
        3 * n * sizeof(float));
  std::vector<uint8_t> fill;
  if (mesh.colours.empty()) {
    const glm::vec4 c = glm::clamp(mesh.base_colour, glm::vec4(0.0f), glm::vec4(1.0f));
    const uint8_t rgba[4] = {static_cast<uint8_t>(std::lround(c.r * 255)), static_cast<uint8_t>(std::lround(c.g * 255)),
                             static_cast<uint8_t>(std::lround(c.b * 255)), static_cast<uint8_t>(std::lround(c.a * 255))};
    fill.resize(4 * n);
    for (size_t i = 0; i < n; ++i) std::memcpy(&fill[4 * i], rgba, 4);
  }
  Write(colours_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, mesh.colours.empty() ? fill.data() : mesh.colours.data(), 4 * n);
  Write(indices_, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, mesh.indices.data(), mesh.indices.size_bytes());
}

void OffscreenRenderer::UpdateVertices(std::span<const float> positions, std::span<const float> normals) {
  if (positions.size() != 3 * static_cast<size_t>(vertex_count_)) {
    throw RenderError("UpdateVertices: " + Size(positions.size() / 3) + " positions for a mesh of " +
                      Size(vertex_count_) + " vertices");
  }
  if (!normals.empty() && normals.size() != positions.size()) {
    throw RenderError("UpdateVertices: " + Size(normals.size() / 3) + " normals for " + Size(vertex_count_) + " vertices");
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!std::isfinite(positions[i])) throw RenderError("UpdateVertices: vertex " + Size(i / 3) + " is not finite");
  }
  WaitForFrame(kWaitTimeoutNs);
  Write(positions_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, positions.data(), positions.size_bytes());
  if (!normals.empty()) {
    Write(normals_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, normals.data(), normals.size_bytes());
  } else if (has_normals_) {
    const std::vector<float> zeros(positions.size(), 0.0f);
    Write(normals_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, zeros.data(), zeros.size() * sizeof(float));
  }
  has_normals_ = !normals.empty();
}

void OffscreenRenderer::RecordUploads(VkCommandBuffer cmd) {
  DeviceArray* arrays[4] = {&positions_, &normals_, &colours_, &indices_};
  bool any = false;
  for (DeviceArray* a : arrays) any |= a->dirty && a->bytes > 0;
  if (!any) return;
  // The previous frame's vertex reads finished before its fence; the execution dependency keeps
  // the copies after any reads in this queue all the same.
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                       nullptr, 0, nullptr);
  for (DeviceArray* a : arrays) {
    if (!a->dirty || a->bytes == 0) continue;
    VkBufferCopy region{0, 0, a->bytes};
    vkCmdCopyBuffer(cmd, a->staging.handle(), a->device.handle(), 1, &region);
    a->dirty = false;
  }
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_INDEX_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 1, &b, 0, nullptr,
                       0, nullptr);
}

void OffscreenRenderer::WaitForFrame(uint64_t timeout_ns) {
  if (!in_flight_) return;
  const VkResult r = vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, timeout_ns);
  if (r == VK_TIMEOUT) throw VulkanError("offscreen render did not finish within 60 s");
  Check(r, "vkWaitForFences(render)");
  in_flight_ = false;
}

void OffscreenRenderer::Render(const RenderFrame& frame) {
  frame.Check(width_, height_);
  WaitForFrame(kWaitTimeoutNs);
  VkDevice dev = ctx_.device();

  // Per-frame data in host-visible memory: the device is idle (the last frame was waited for).
  FrameUniforms u{};
  u.view = frame.camera.view;
  u.projection = frame.camera.projection;
  u.viewport = {static_cast<float>(width_), static_cast<float>(height_), 1.0f / width_, 1.0f / height_};
  const Lighting& l = frame.lighting;
  const glm::vec3 fill = glm::length(l.fill_direction) > 0 ? glm::normalize(l.fill_direction) : glm::vec3(0, 0, 1);
  u.fill_dir = glm::vec4(fill, frame.camera.kind == Projection::Perspective ? 1.0f : 0.0f);
  u.light = {l.ambient, l.headlight, l.fill, l.specular};
  u.material = {std::max(l.shininess, 1.0f), 0, 0, 0};
  std::memcpy(uniforms_.mapped(), &u, sizeof u);
  uniforms_.FlushHostWrites();

  const size_t marker_count = frame.markers.size();
  if (marker_count * sizeof(MarkerInstance) > markers_.size()) {
    size_t capacity = markers_.size() / sizeof(MarkerInstance);
    while (capacity < marker_count) capacity *= 2;
    markers_ = Buffer(ctx_, capacity * sizeof(MarkerInstance), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, MemoryKind::HostUpload);
  }
  if (marker_count > 0) {
    auto* out = reinterpret_cast<MarkerInstance*>(markers_.mapped());
    for (size_t i = 0; i < marker_count; ++i) {
      const Marker& m = frame.markers[i];
      out[i] = {{m.position.x, m.position.y, m.position.z, m.radius},
                {m.colour.r, m.colour.g, m.colour.b, m.colour.a},
                {m.outline.r, m.outline.g, m.outline.b, m.outline.a},
                m.world_size ? 1u : 0u};
    }
    markers_.FlushHostWrites(0, marker_count * sizeof(MarkerInstance));
  }

  Check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  Check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  if (queries_) {
    vkCmdResetQueryPool(cmd_, queries_, 0, 2);
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  }
  RecordUploads(cmd_);

  VkClearValue clears[3]{};
  clears[0].color = {{l.background.r, l.background.g, l.background.b, l.background.a}};
  clears[1].depthStencil = {1.0f, 0};
  clears[2].color = clears[0].color;
  VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rbi.renderPass = render_pass_;
  rbi.framebuffer = framebuffer_;
  rbi.renderArea = {{0, 0}, {width_, height_}};
  rbi.clearValueCount = samples_ != VK_SAMPLE_COUNT_1_BIT ? 3 : 2;
  rbi.pClearValues = clears;
  vkCmdBeginRenderPass(cmd_, &rbi, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &descriptor_set_, 0, nullptr);
  if (index_count_ > 0) {
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, mesh_pipeline_);
    const VkBuffer vbs[3] = {positions_.device.handle(), normals_.device.handle(), colours_.device.handle()};
    const VkDeviceSize offsets[3] = {0, 0, 0};
    vkCmdBindVertexBuffers(cmd_, 0, 3, vbs, offsets);
    vkCmdBindIndexBuffer(cmd_, indices_.device.handle(), 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd_, index_count_, 1, 0, 0, 0);
  }
  if (marker_count > 0) {
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, marker_pipeline_);
    const VkBuffer mb = markers_.handle();
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd_, 0, 1, &mb, &offset);
    vkCmdDraw(cmd_, 6, static_cast<uint32_t>(marker_count), 0, 0);
  }
  vkCmdEndRenderPass(cmd_);

  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {width_, height_, 1};
  vkCmdCopyImageToBuffer(cmd_, resolved_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &copy);
  VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0, nullptr, 0,
                       nullptr);
  if (queries_) vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
  Check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");

  SubmitCommandBuffer(ctx_, cmd_, fence_, "vkQueueSubmit(render)");
  in_flight_ = true;
  WaitForFrame(kWaitTimeoutNs);

  last_device_ms_ = std::numeric_limits<double>::quiet_NaN();
  if (queries_) {
    uint64_t ticks[2] = {0, 0};
    if (vkGetQueryPoolResults(dev, queries_, 0, 2, sizeof ticks, ticks, sizeof(uint64_t), VK_QUERY_RESULT_64_BIT) ==
        VK_SUCCESS) {
      last_device_ms_ = static_cast<double>(ticks[1] - ticks[0]) * ctx_.info().timestamp_period_ns * 1e-6;
    }
  }
  readback_.InvalidateForHostReads();
  std::memcpy(frame.rgba.data(), readback_.mapped(), frame.rgba.size());
}

}  // namespace handrig::engine

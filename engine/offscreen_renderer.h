// Headless rendering: a triangle mesh with simple two-sided lighting, point markers drawn on top,
// into an RGBA8 image read back to host memory. No window and no swapchain, so it runs on
// lavapipe as on any GPU whose queue does graphics. Made for many frames: create the renderer
// once, SetMesh once, then UpdateVertices + Render per frame (uploads go through staging
// buffers where the device memory is not host-visible).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/buffer.h"
#include "engine/context.h"
#include "core/job_check.h"

namespace handrig::engine {

// Bad input to the renderer (sizes, spans, indices); Vulkan failures stay VulkanError.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Projection { Orthographic, Perspective };

// World -> view (right-handed, the camera looks down -z with +y up) -> Vulkan clip space
// (y down, depth 0 at the near plane, 1 at the far plane).
struct Camera {
  glm::mat4 view{1.0f};                        // world -> view; rigid (rotation + translation)
  glm::mat4 projection{1.0f};                  // view -> clip
  Projection kind = Projection::Orthographic;  // decides the headlight's direction per pixel
  float pixels_per_unit = 0.0f;                // orthographic only: image pixels per world unit (scale bars)
};

// View matrix of a camera at `eye` looking at `target`, `up` roughly up on screen.
glm::mat4 LookAt(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up);
// Projections for Vulkan's clip space. half_height: half the visible height in world units.
glm::mat4 OrthographicProjection(float half_height, float aspect, float near_plane, float far_plane);
glm::mat4 PerspectiveProjection(float fov_y_radians, float aspect, float near_plane, float far_plane);

// A camera looking along `forward` (screen up close to `up`) that shows the whole box [lo, hi]
// in a width x height image, leaving `margin` (a fraction of the image) free on every side.
Camera FrameBox(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& forward, const glm::vec3& up,
                uint32_t width, uint32_t height, Projection kind, float margin = 0.05f,
                float fov_y_radians = 0.5f);

// Pixel position of a world point: x right, y down from the image's top-left corner (pixel
// centres at +0.5), z the depth in [0, 1] (outside: clipped). w <= 0 (behind the eye) gives NaN.
glm::vec3 ProjectToPixel(const Camera& camera, const glm::vec3& world, uint32_t width, uint32_t height);

// A point marker: a flat disc of a pixel radius, or a shaded sphere of a world radius, always
// drawn on top of the mesh (landmarks inside the surface must stay visible).
struct Marker {
  glm::vec3 position{0.0f};           // centre, world
  glm::vec4 colour{1, 0, 0, 1};       // RGBA in 0..1 (alpha blends over the image)
  float radius = 4.0f;                // pixels, or world units when world_size
  bool world_size = false;            // true: a sphere of `radius` world units
  glm::vec4 outline{0, 0, 0, 0.85f};  // 1.25-pixel rim colour (alpha 0: none), keeps markers readable on any mesh colour
};

// How a frame is lit and cleared. Directions are in view space (x right, y up, z to the eye).
struct Lighting {
  glm::vec4 background{1, 1, 1, 1};                   // clear colour, RGBA 0..1
  glm::vec3 fill_direction{-0.55f, 0.65f, 0.52f};     // towards the fill light (normalised on use)
  float ambient = 0.16f;                              // light everywhere
  float headlight = 0.68f;                            // diffuse light from the eye
  float fill = 0.28f;                                 // diffuse light from fill_direction
  float specular = 0.10f;                             // headlight highlight strength
  float shininess = 36.0f;                            // highlight exponent
};

struct OffscreenRendererDesc {
  uint32_t width = 1024;          // image width in pixels
  uint32_t height = 1024;         // image height in pixels
  uint32_t max_samples = 8;       // MSAA samples wanted; the largest the device supports up to this is used (1: off)
  bool force_staging = false;     // upload through staging buffers even on host-visible device memory (tests that path)
};

// The mesh to draw, as flat arrays with explicit counts.
struct RenderMesh {
  std::span<const float> positions;       // xyz per vertex, world units
  std::span<const float> normals;         // xyz per vertex (any length); empty: flat shading from the triangles
  std::span<const uint8_t> colours;       // RGBA8 per vertex; empty: base_colour everywhere
  std::span<const uint32_t> indices;      // three vertex indices per triangle
  glm::vec4 base_colour{0.8f, 0.8f, 0.8f, 1.0f};  // the colour when `colours` is empty

  // Which array is malformed (sizes, an index out of range), if any; Check() throws it as a RenderError.
  JobCheck Validate() const;
  void Check() const;
};

// One frame: what to look through and what to draw on top; the image lands in `rgba`.
struct RenderFrame {
  Camera camera;                          // the view
  Lighting lighting;                      // lights and background
  std::span<const Marker> markers;        // drawn after the mesh, without depth test, in order
  std::span<uint8_t> rgba;                // out: width * height * 4 bytes, rows from the top, RGBA8

  // Whether rgba fits the renderer's image and the markers are finite; Check() throws the reason as a RenderError.
  JobCheck Validate(uint32_t width, uint32_t height) const;
  void Check(uint32_t width, uint32_t height) const;
};

class OffscreenRenderer {
 public:
  // Throws VulkanError when the context's queue cannot do graphics.
  OffscreenRenderer(Context& ctx, const OffscreenRendererDesc& desc);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Replaces the mesh (buffers grow as needed). The arrays are copied: they need not outlive the call.
  void SetMesh(const RenderMesh& mesh);
  // New positions (and normals, when the mesh has them) for the current topology: the animation
  // path. Counts must match SetMesh's; normals may be empty when SetMesh had none.
  void UpdateVertices(std::span<const float> positions, std::span<const float> normals);
  // Draws the mesh and markers, waits for the device and copies the image into frame.rgba.
  void Render(const RenderFrame& frame);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t samples() const { return static_cast<uint32_t>(samples_); }
  uint32_t vertex_count() const { return vertex_count_; }
  uint32_t triangle_count() const { return index_count_ / 3; }
  // Device time of the last Render's commands (upload, draw, readback); NaN without timestamps.
  double last_device_ms() const { return last_device_ms_; }

 private:
  struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
  };
  // A vertex/index array on the device with its staging copy (when staged) and a pending-upload flag.
  struct DeviceArray {
    Buffer device;
    Buffer staging;
    VkDeviceSize bytes = 0;  // bytes in use
    bool dirty = false;      // host data not yet copied to the device
  };

  Image CreateImage(VkFormat format, VkSampleCountFlagBits samples, VkImageUsageFlags usage, VkImageAspectFlags aspect);
  void DestroyImage(Image& image);
  void CreateRenderPass();
  void CreatePipelines();
  void Write(DeviceArray& array, VkBufferUsageFlags usage, const void* data, VkDeviceSize bytes);
  void RecordUploads(VkCommandBuffer cmd);
  void WaitForFrame(uint64_t timeout_ns);
  void Release();

  Context& ctx_;
  uint32_t width_ = 0, height_ = 0;
  bool force_staging_ = false;
  VkSampleCountFlagBits samples_ = VK_SAMPLE_COUNT_1_BIT;
  VkFormat colour_format_ = VK_FORMAT_R8G8B8A8_UNORM;
  VkFormat depth_format_ = VK_FORMAT_UNDEFINED;
  Image colour_;    // multisampled colour (only when samples_ > 1)
  Image depth_;     // depth, samples_ samples
  Image resolved_;  // single-sample colour the readback copies from
  VkRenderPass render_pass_ = VK_NULL_HANDLE;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline mesh_pipeline_ = VK_NULL_HANDLE;
  VkPipeline marker_pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool descriptor_pool_ = VK_NULL_HANDLE;
  VkDescriptorSet descriptor_set_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  Buffer uniforms_;   // per-frame camera and lighting (host-visible)
  Buffer markers_;    // marker instances (host-visible), grows
  Buffer readback_;   // the image, copied for the host
  DeviceArray positions_, normals_, colours_, indices_;
  uint32_t vertex_count_ = 0;
  uint32_t index_count_ = 0;
  bool has_normals_ = false;
  bool in_flight_ = false;  // a submission not yet waited for (a Render that threw)
  double last_device_ms_ = 0.0;
};

}  // namespace handrig::engine

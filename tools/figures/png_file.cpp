#include "tools/figures/png_file.h"

#include <string>

#include "core/atomic_file.h"

namespace handrig::figures {

void WritePngAtomic(cairo_surface_t* surface, const std::filesystem::path& path) {
  // Encoded in memory, then written by the one atomic writer (temp file, fsync, rename).
  std::string png;
  auto append = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  cairo_surface_flush(surface);
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, append, &png);
  if (status != CAIRO_STATUS_SUCCESS)
    throw FigureError(path.string() + ": cannot write the PNG (" + cairo_status_to_string(status) + ")");
  try {
    util::WriteFileAtomically(path.string(), png);
  } catch (const util::AtomicWriteError& e) {
    throw FigureError(e.what());
  }
}

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw FigureError("figure size " + std::to_string(width) + " x " + std::to_string(height) +
                      " is outside 1..16384 pixels");
  }
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    throw FigureError("cannot create a " + std::to_string(width) + " x " + std::to_string(height) + " image: " + why);
  }
  cr_ = cairo_create(surface_);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::Blit(const unsigned char* rgba, int w, int h, int x0, int y0) {
  cairo_surface_flush(surface_);
  unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  for (int y = 0; y < h; ++y) {
    const int ty = y0 + y;
    if (ty < 0 || ty >= height_) continue;
    for (int x = 0; x < w; ++x) {
      const int tx = x0 + x;
      if (tx < 0 || tx >= width_) continue;
      const unsigned char* s = rgba + (static_cast<size_t>(y) * w + x) * 4;
      unsigned char* d = data + static_cast<size_t>(ty) * stride + 4 * tx;  // B, G, R, A (premultiplied, opaque)
      const unsigned a = s[3];
      // Over white: keeps the canvas opaque whatever the source's alpha.
      d[0] = static_cast<unsigned char>((s[2] * a + 255 * (255 - a) + 127) / 255);
      d[1] = static_cast<unsigned char>((s[1] * a + 255 * (255 - a) + 127) / 255);
      d[2] = static_cast<unsigned char>((s[0] * a + 255 * (255 - a) + 127) / 255);
      d[3] = 255;
    }
  }
  cairo_surface_mark_dirty(surface_);
}

}  // namespace handrig::figures

#include "headless/osmesa_context.hpp"

#ifdef AUTORVO_HAVE_RENDERER
#include <GL/osmesa.h>
#endif

#include <cstdlib>
#include <cstring>

namespace arvo::cli {

#ifdef AUTORVO_HAVE_RENDERER

std::unique_ptr<OsmesaContext> OsmesaContext::create(int width, int height, std::string* error) {
  auto fail = [error](const std::string& why) {
    if (error) *error = why;
    return std::unique_ptr<OsmesaContext>();
  };
  if (const char* no_gl = std::getenv("AUTORVO_NO_GL"); no_gl && std::strcmp(no_gl, "1") == 0)
    return fail("OpenGL disabled by AUTORVO_NO_GL=1");
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    return fail("image size out of range (1..16384 pixels per side)");
  // Core 3.3 is what the renderer needs; llvmpipe returns its highest core version (4.5).
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx)
    return fail("OSMesaCreateContextAttribs failed to create an OpenGL 3.3 core context "
                "(is libosmesa6 installed and Mesa new enough?)");
  std::unique_ptr<OsmesaContext> c(new OsmesaContext());
  c->ctx_ = ctx;
  c->width_ = width;
  c->height_ = height;
  c->buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
  if (!c->makeCurrent()) return fail("OSMesaMakeCurrent failed");
  return c;
}

OsmesaContext::~OsmesaContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

bool OsmesaContext::makeCurrent() {
  return OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE,
                           width_, height_) == GL_TRUE;
}

#else  // built without the renderer

std::unique_ptr<OsmesaContext> OsmesaContext::create(int, int, std::string* error) {
  if (error) *error = "this autorvo was built without the renderer (AUTORVO_BUILD_RENDERER=OFF)";
  return nullptr;
}
OsmesaContext::~OsmesaContext() = default;
bool OsmesaContext::makeCurrent() { return false; }

#endif

}  // namespace arvo::cli
